#pragma once
// Design studies across options (`stplace sweep`): a base problem, axes of key paths and
// their values (a full factorial, or a seeded Latin hypercube over ranges), and what to
// run on every case (evaluate or optimize). Cases are journalled as they finish
// (DIR/cases.jsonl), so an interrupted sweep resumes without doing a case twice, and the
// files written at the end are sorted by case: the same bytes whatever order the cases
// finished in, on one process or on many (docs/sweeps.md).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stplace/app/commands.hpp"
#include "stplace/problem/problem.hpp"

namespace stplace {

/// One axis: one name, the keys it sets (all to the same value), and its values: listed
/// (factorial) or a range (Latin hypercube; `integer` rounds the value).
struct SweepAxis {
  std::string name;
  std::vector<std::string> keys;
  std::vector<nlohmann::json> values;
  bool has_range = false;
  double lo = 0, hi = 0;
  bool integer = false;
};

struct SweepSpec {
  std::string name;
  std::string problem_path;  ///< the base problem as resolved (the sweep file's folder)
  std::string problem_text;
  std::vector<std::string> fixed_overrides;  ///< `set`: applied to every case first
  std::vector<SweepAxis> axes;
  bool latin_hypercube = false;
  std::size_t samples = 0;  ///< Latin hypercube: the number of cases
  std::uint64_t seed = 1;   ///< Latin hypercube: its random numbers
  bool optimize = false;    ///< run: optimize (else evaluate)
  OptimizeSettings settings;
  InputLimits limits;
  /// SHA-256 of what every case shares: the base problem's text, `set`, `run` and the
  /// optimize settings. Each record carries it (study_sha256), and a resume reuses only
  /// the records made under the same one.
  std::string fingerprint;
};

/// Reads and validates a sweep file (docs/sweeps.md); `sweep_directory` anchors the
/// problem's path. Throws InputError naming the key path.
SweepSpec load_sweep(const nlohmann::json& document, const std::string& sweep_directory,
                     const InputLimits& limits = {});

struct SweepCase {
  std::size_t index = 0;
  std::vector<nlohmann::json> values;  ///< one per axis
  std::vector<std::string> overrides;  ///< --set assignments: the fixed ones, then the axes'
};

/// Every case, in order: the factorial's last axis varies fastest.
std::vector<SweepCase> sweep_cases(const SweepSpec& spec);

/// Runs one case on `threads` threads: its record, one JSON object (case, values,
/// overrides, study_sha256, problem_sha256 (problem_fingerprint), input_files (the
/// SHA-256 of each file the case read, by path; only when it read one), measures,
/// placement), or {case, values, overrides, study_sha256, error} when the case's problem
/// is invalid. Never throws for a case's own input.
nlohmann::json run_sweep_case(const SweepSpec& spec, const SweepCase& c, int threads);

/// Hands pending cases to whoever runs them and reports each record as it finishes (in
/// any order): the default runs them one after the other here; the MPI runner spreads them
/// over ranks. `finished` must be called on one thread at a time.
using SweepExecutor =
    std::function<void(const std::vector<SweepCase>& pending,
                       const std::function<void(const nlohmann::json& record)>& finished)>;

struct SweepOutcome {
  std::vector<nlohmann::json> records;  ///< every finished case, sorted by case
  std::size_t planned = 0, reused = 0, run_now = 0;
  bool interrupted = false;
};

/// Runs what DIR's journal does not hold yet (each record appended and flushed as it
/// finishes; a line cut by a kill is run again) and returns every record. DIR is locked
/// for the run (FolderLock: a second sweep into it is an InputError). A journal of
/// another study (a record whose study_sha256, overrides or values differ from its
/// case's, or a file it read that has changed since) is an InputError saying which; a
/// record that cannot be written (a full disk) stops the run with std::runtime_error.
SweepOutcome run_sweep(const SweepSpec& spec, const std::string& dir, int threads,
                       const std::atomic<bool>* stop, const SweepExecutor& executor = {});

/// DIR/cases.jsonl (sorted), cases.csv, summary.json, plots/*.svg and index.html, under
/// the folder's lock as run_sweep; returns the summary.json document.
nlohmann::json write_sweep_outputs(const SweepSpec& spec, const SweepOutcome& outcome,
                                   const std::string& dir);

}  // namespace stplace
