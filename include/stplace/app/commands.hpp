#pragma once
// Each command's work and its JSON result, in one place for the two front ends: the
// command line (src/cli) prints these documents with --json, the Python module
// (python/) returns them as dicts, so both give the same names and numbers, bit for bit.
// Front ends add only their own plumbing: files, stderr, progress display, signals.
#include <atomic>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "stplace/app/requirements.hpp"
#include "stplace/optimizer/optimizer.hpp"
#include "stplace/output/report.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/metrics.hpp"
#include "stplace/simulation/skymap.hpp"

namespace stplace {

/// A problem as a command runs it: loaded from the user's text after the overrides.
struct LoadedProblem {
  Problem problem;
  Provenance provenance;
  nlohmann::json document;     ///< the user's document with the overrides, not resolved
  std::string text;            ///< the text it was read from (to reload with more overrides)
  std::string base_directory;  ///< where relative paths in it (spacecraft.mesh) start
};

/// Parses `text` (named `source` in messages and in the provenance), applies the
/// `--set key.path=VALUE` assignments in order and loads the problem. Throws InputError.
LoadedProblem load_problem_text(const std::string& text, const std::string& source,
                                const std::vector<std::string>& overrides,
                                const std::string& base_directory, const InputLimits& limits);

/// Throws InputError for the first of the problem's warnings (--strict, strict=True):
/// "key.path: what (a warning, refused by --strict)".
void refuse_warnings(const Problem& problem);

/// Appends the problem's warnings to j["warnings"] (created if missing) and its notes.
void add_problem_warnings(nlohmann::json& j, const Problem& problem);

/// Where the Sun lies in body axes over the flight (sun_in_body), and each tracker's and
/// radiator's region centre (or fixed axis; with `at_placement`, its axis as placed: a
/// result's) against it; on `threads` threads.
SunSides sun_sides(const Problem& problem, int threads, bool at_placement = false);
/// A warning for each mounting of `sides` on the Sun side, with its key path and the
/// cold side named.
std::vector<std::string> sun_side_warnings(const SunSides& sides);

/// `check --json`: the derived orbit, slews, trackers, provenance, warnings; with
/// `resolved` the problem with every default filled in.
nlohmann::json check_result_json(const LoadedProblem& loaded, bool resolved,
                                 const SunSides* sides = nullptr);

struct EvaluateOutcome {
  Evaluation evaluation;
  std::vector<std::string> warnings;  ///< what the evaluation shows (evaluation_warnings)
  bool reference = false;             ///< the plain reference path, not the fast one
};
/// `evaluate`: the file's placement on the problem's replications (threads: 0 every core).
EvaluateOutcome evaluate_loaded(const LoadedProblem& loaded, bool reference, int threads);
nlohmann::json evaluate_result_json(const LoadedProblem& loaded, const EvaluateOutcome& outcome);

/// Throws InputError (under simulation.duration_s) when the timeline asked for would
/// hold more than limits.max_memory_bytes before it is written: steps x columns x about
/// 16 bytes for the CSV (its text, copied once), 48 for the JSON (its tree and its text),
/// with the estimate and the option that raises the limit.
void check_timeline_memory(const Problem& problem, bool json, const InputLimits& limits);

/// `timeline`: the CSV of replication 0 (write_timeline_csv) into `out`.
void timeline_csv(std::ostream& out, const Problem& problem);
/// `timeline --oem` / `--aem`: replication 0's orbit and attitude as CCSDS files.
std::string replay_oem(const Problem& problem);
std::string replay_aem(const Problem& problem);

/// `timeline --json`: {"columns": [...], "rows": [[...], ...]} of the first replication
/// (timeline_json: the CSV's values), plus provenance and warnings.
nlohmann::json timeline_result_json(const LoadedProblem& loaded);
/// The same timeline by column (Python's timeline(): NumPy arrays without text).
TimelineTable timeline_result_table(const LoadedProblem& loaded);

/// What `map` is asked: the tracker by name ("" the first), the layer drawn, the gain
/// term ("" the objective's at_least term, else at_least_2), grid and ranges in deg.
struct MapOptions {
  std::string tracker, what = "t_rel", gain_term;
  /// A device to map instead of a tracker (`map --device`): `what` is then one of its
  /// fields (default its first: sun_free, linked, power_factor).
  std::string device;
  double grid_deg = 5;
  std::optional<std::pair<double, double>> az_deg, el_deg;
};
struct MapOutcome {
  SkyMapRequest request;
  SkyMap map;
  bool moon = false;  ///< the tracker has a Moon test (the map has a moon_blinded layer)
  /// `map --device`: the device's map instead (`map` then holds nothing).
  std::optional<DeviceSkyMap> device_map;
  std::size_t device = 0;  ///< its index in the problem's devices
  std::string what;        ///< the layer the SVG draws, as resolved
};
/// Validates the options (InputError naming --what, --tracker, --gain-term) and computes
/// the map with the structure's obstructed cells applied.
MapOutcome map_loaded(const LoadedProblem& loaded, const MapOptions& options, int threads);
/// The map as CSV (sky_map_csv, or the device's az_deg,el_deg,<fields>).
std::string map_csv(const MapOutcome& outcome);
/// The SVG of layer outcome.what with these contour levels (a tracker's or a device's).
std::string map_svg(const LoadedProblem& loaded, const MapOutcome& outcome,
                    const std::vector<double>& levels);
nlohmann::json map_result_json(const LoadedProblem& loaded, const MapOutcome& outcome);

/// The command line's optimizer settings, which are overrides of the file's optimizer
/// block (validated and recorded like --set). Unset: 0 / -1 / "".
struct OptimizeSettings {
  std::string algorithm;
  long long max_evals = 0, seed = -1, starts = 0;
};
std::vector<std::string> optimizer_overrides(const OptimizeSettings& settings);

/// `optimize --json`: the study (study_json) with provenance and warnings.
nlohmann::json optimize_result_json(const LoadedProblem& loaded, const StudyResult& study);

/// The user's own document with only the optimised angles changed (each free tracker's
/// az_deg and el_deg as the search left them; a boresight_body becomes az/el): every
/// other key stays as written, so "sso", ltan_h and the user's numbers survive and the
/// file can be edited and overridden again. `check --resolved` gives the resolved form.
nlohmann::json with_placement(nlohmann::json document, const StudyResult& study);
/// `optimize --save-problem FILE`: the user's text with the overrides and the best placement
/// applied (with_placement), its keys in the user's order, and each relative path of a file
/// the problem reads (mesh, OEM, AEM) rewritten relative to FILE's folder, so that the
/// saved problem finds them from there; absolute paths stay as written.
std::string saved_problem_text(const LoadedProblem& loaded, const StudyResult& study,
                               const std::string& save_path);

}  // namespace stplace
