// The optimiser benchmark's runs: the suite, f* by long searches, and every
// (problem, setting, seed) run, journalled. What it writes is output/bench_report.
#include "stplace/search/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/problem/json_reader.hpp"
#include "stplace/search/placement.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/parallel.hpp"

namespace fs = std::filesystem;

namespace stplace {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string key_of(const std::string& problem, const std::string& setting, int seed) {
  return problem + "\x1f" + setting + "\x1f" + std::to_string(seed);
}

nlohmann::json run_to_json(const BenchRun& r) {
  nlohmann::json imp = nlohmann::json::array();
  for (const auto& [e, v] : r.improvements) imp.push_back({e, v});
  return {{"problem", r.problem},
          {"setting", r.setting},
          {"seed", r.seed},
          {"evaluations", r.evaluations},
          {"final_objective", r.final_objective},
          {"wall_s", r.wall_s},
          {"result_code", r.result_code},
          {"improvements", imp}};
}

BenchRun run_from_json(const nlohmann::json& j) {
  BenchRun r;
  r.problem = j.at("problem");
  r.setting = j.at("setting");
  r.seed = j.at("seed");
  r.evaluations = j.at("evaluations");
  r.final_objective = j.at("final_objective");
  r.wall_s = j.at("wall_s");
  r.result_code = j.at("result_code");
  for (const auto& p : j.at("improvements"))
    r.improvements.push_back({p[0].get<int>(), p[1].get<double>()});
  return r;
}

}  // namespace

int evaluations_to(const BenchRun& run, double target) {
  for (const auto& [evaluation, value] : run.improvements)
    if (value >= target) return evaluation;
  return -1;
}

double expected_running_time(const std::vector<BenchRun>& runs, double target) {
  double spent = 0;
  int successes = 0;
  for (const BenchRun& r : runs) {
    const int e = evaluations_to(r, target);
    spent += e > 0 ? e : r.evaluations;
    successes += e > 0;
  }
  return successes ? spent / successes : kInf;
}

BenchSuite load_bench_suite(const nlohmann::json& document, const std::string& suite_dir,
                            const InputLimits& limits) {
  const ObjectReader root(document, "",
                          {"problems", "settings", "seeds", "max_evals", "targets", "f_star_evals",
                           "comment", "description"});
  BenchSuite s;
  s.limits = limits;
  const nlohmann::json& problems = root.require("problems");
  if (!problems.is_array() || problems.empty())
    throw InputError("problems", "expected a non-empty list of problem files");
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const std::string path = as_string(problems[i], join_path("problems", i));
    fs::path p(path);
    if (p.is_relative() && !fs::exists(p) && fs::exists(fs::path(suite_dir) / p))
      p = fs::path(suite_dir) / p;
    if (!fs::exists(p))
      throw InputError(join_path("problems", i), "no such file " + show(nlohmann::json(path)));
    s.problems.push_back(p.string());
  }
  s.seeds = static_cast<int>(root.integer("seeds", 15, 1, 100000));
  s.max_evals = static_cast<int>(root.integer("max_evals", 2000, 1, 100'000'000));
  s.f_star_evals = static_cast<int>(root.integer("f_star_evals", 0, 0, 1'000'000'000));
  if (const nlohmann::json* t = root.find("targets")) {
    if (!t->is_array() || t->empty())
      throw InputError("targets", "expected a non-empty list of tau values");
    for (std::size_t i = 0; i < t->size(); ++i)
      s.targets.push_back(as_number((*t)[i], join_path("targets", i), Range::above(0, "")));
  }
  const nlohmann::json& settings = root.require("settings");
  if (!settings.is_array() || settings.empty())
    throw InputError("settings", "expected a non-empty list of optimizer settings");
  std::set<std::string> names;
  for (std::size_t i = 0; i < settings.size(); ++i) {
    std::vector<std::string> keys = optimizer_keys();
    keys.push_back("name");
    const ObjectReader r(settings[i], join_path("settings", i), keys);
    BenchSetting b;
    read_optimizer_fields(r, b.optimizer);
    b.name = r.string("name", b.optimizer.algorithm);
    if (!names.insert(b.name).second)
      throw InputError(r.path_of("name"), "duplicate setting name " + show(nlohmann::json(b.name)));
    b.optimizer.max_evals = s.max_evals;
    s.settings.push_back(b);
  }
  return s;
}

namespace {

// The suite's problems, each with one cache of histories shared by every run on it.
struct SuiteProblems {
  std::vector<Problem> problems;
  std::vector<std::string> hashes;  ///< SHA-256 of each file
  std::vector<std::unique_ptr<PlacementProblem>> placements;
};

SuiteProblems load_suite_problems(const BenchSuite& suite) {
  SuiteProblems out;
  for (const std::string& path : suite.problems) {
    const std::string text = read_text_file(path, suite.limits.max_file_bytes);
    out.problems.push_back(load_problem(parse_json_text(text, path, suite.limits), suite.limits,
                                        std::filesystem::path(path).parent_path().string()));
    out.hashes.push_back(sha256_hex(text));
    out.placements.push_back(std::make_unique<PlacementProblem>(out.problems.back(), 1));
  }
  return out;
}

struct LongSearch {
  double best = -kInf, objective_se = 0;
  std::vector<double> x;
  std::string how;
};

// A global search (CRS2 inside AUGLAG, then a COBYLA polish) and a long multi-start
// COBYLA; the better of the two is f*.
LongSearch long_search(const Problem& problem, int evaluations, int threads,
                       const std::atomic<bool>* stop) {
  LongSearch out;
  for (int pass = 0; pass < 2; ++pass) {
    Problem p = problem;
    p.optimizer = SearchSettings{};
    p.optimizer.max_evals = evaluations / 2;
    p.optimizer.seed = 1000003 + static_cast<std::uint64_t>(pass);
    if (pass == 0) {
      p.optimizer.algorithm = "GN_CRS2_LM";
      p.optimizer.polish_fraction = 0.3;
    } else {
      p.optimizer.starts = 32;
    }
    const StudyResult st = optimize_placement(p, ExecutionContext(threads).with_stop(stop));
    if (st.best.objective > out.best) {
      out.best = st.best.objective;
      out.x = st.search.best_x;
      out.objective_se = st.best.objective_se;
      out.how = st.search.method;
    }
  }
  return out;
}

// f*: a long, thorough search per problem, cached in f_star.json by the file's
// hash and the budget. Fills outcome.f_star and outcome.objective_se.
void reference_values(const BenchSuite& suite, const SuiteProblems& sp, const fs::path& dir,
                      int threads, const std::atomic<bool>* stop, bool show_progress,
                      BenchOutcome& outcome) {
  using nlohmann::json;
  const fs::path cache_path = dir / "f_star.json";
  json cache = fs::exists(cache_path)
                   ? json::parse(read_text_file(cache_path.string(), suite.limits.max_file_bytes))
                   : json::object();
  const int f_star_evals = suite.f_star_evals > 0 ? suite.f_star_evals : 10 * suite.max_evals;
  outcome.f_star.assign(sp.problems.size(), 0);
  outcome.objective_se.assign(sp.problems.size(), 0);
  for (std::size_t i = 0; i < sp.problems.size(); ++i) {
    const std::string& path = suite.problems[i];
    if (cache.contains(path) && cache[path].value("sha256", "") == sp.hashes[i] &&
        cache[path].value("evaluations", 0) >= f_star_evals) {
      outcome.f_star[i] = cache[path]["f_star"];
      const json& se = cache[path]["objective_se"];  // null: one replication, no spread to measure
      outcome.objective_se[i] =
          se.is_number() ? se.get<double>() : std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (show_progress)
      std::fprintf(stderr, "f* of %s: %d evaluations...\n", path.c_str(), f_star_evals);
    const LongSearch found = long_search(sp.problems[i], f_star_evals, threads, stop);
    outcome.f_star[i] = found.best;
    outcome.objective_se[i] = found.objective_se;
    cache[path] = {{"sha256", sp.hashes[i]},
                   {"f_star", found.best},
                   {"objective_se", found.objective_se},
                   {"evaluations", f_star_evals},
                   {"x", found.x},
                   {"method", "the better of two searches of " + std::to_string(f_star_evals / 2) +
                                  " evaluations: AUGLAG(GN_CRS2_LM) then LN_COBYLA, and LN_COBYLA "
                                  "from 32 starts; best: " +
                                  found.how}};
    write_file_atomically(cache_path.string(), cache.dump(2) + "\n");
  }
}

// The runs already journalled (a line cut by a kill is simply run again), and
// whether the journal ends in a newline.
std::vector<BenchRun> read_journal(const fs::path& journal, std::set<std::string>& done,
                                   bool& ends_in_newline) {
  std::vector<BenchRun> finished;
  ends_in_newline = true;
  if (!fs::exists(journal)) return finished;
  std::ifstream in(journal);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      BenchRun r = run_from_json(nlohmann::json::parse(line));
      if (done.insert(key_of(r.problem, r.setting, r.seed)).second) finished.push_back(r);
    } catch (const nlohmann::json::exception&) {
    }
  }
  if (fs::file_size(journal) > 0) {
    std::ifstream tail(journal, std::ios::binary);
    tail.seekg(-1, std::ios::end);
    ends_in_newline = tail.get() == '\n';
  }
  return finished;
}

struct PendingRun {
  std::size_t problem, setting;
  int seed;
};

// One run of a setting on a problem; nothing when it was interrupted (an
// unfinished run is not journalled: resume repeats it).
std::optional<BenchRun> run_one(const BenchSuite& suite, const SuiteProblems& sp,
                                const PendingRun& job, const std::atomic<bool>* stop) {
  PlacementBlackBox box(*sp.placements[job.problem]);
  SearchSettings settings = suite.settings[job.setting].optimizer;
  settings.seed = static_cast<std::uint64_t>(job.seed);
  const auto t0 = std::chrono::steady_clock::now();
  SearchResult result;
  try {
    result = maximise(box, settings, stop);
  } catch (const std::exception& e) {
    result.result_code = std::string("ERROR: ") + e.what();
  }
  if (result.interrupted) return std::nullopt;
  BenchRun r;
  r.problem = suite.problems[job.problem];
  r.setting = suite.settings[job.setting].name;
  r.seed = job.seed;
  r.evaluations = result.evaluations;
  r.final_objective = result.found_feasible ? result.best_objective : -kInf;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.result_code = result.result_code;
  double best = -kInf;
  for (std::size_t e = 0; e < result.best_so_far.size(); ++e)
    if (std::isfinite(result.best_so_far[e]) && result.best_so_far[e] > best) {
      best = result.best_so_far[e];
      r.improvements.push_back({static_cast<int>(e + 1), best});
    }
  return r;
}

// Every (problem, setting, seed) not yet in the journal, run in parallel and
// journalled as each finishes (finished runs survive a kill).
void run_pending(const BenchSuite& suite, const SuiteProblems& sp, const fs::path& journal,
                 int threads, const std::atomic<bool>* stop, bool show_progress,
                 std::vector<BenchRun>& finished) {
  std::set<std::string> done;
  bool ends_in_newline = true;
  finished = read_journal(journal, done, ends_in_newline);
  std::vector<PendingRun> pending;
  for (std::size_t i = 0; i < sp.problems.size(); ++i)
    for (std::size_t s = 0; s < suite.settings.size(); ++s)
      for (int seed = 1; seed <= suite.seeds; ++seed)
        if (!done.count(key_of(suite.problems[i], suite.settings[s].name, seed)))
          pending.push_back({i, s, seed});
  std::ofstream out(journal, std::ios::app);
  if (!ends_in_newline) out << "\n";  // a line cut by a kill: the next record on its own line
  std::size_t completed = 0;
  const auto start = std::chrono::steady_clock::now();
  std::mutex journal_mutex;
  parallel_for(pending.size(), threads, [&](std::size_t k, std::size_t) {
    if (stop && stop->load()) return;
    const std::optional<BenchRun> r = run_one(suite, sp, pending[k], stop);
    if (!r) return;
    const std::lock_guard<std::mutex> lock(journal_mutex);
    out << run_to_json(*r).dump() << "\n";
    out.flush();
    finished.push_back(*r);
    ++completed;
    if (show_progress) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\r  %zu / %zu runs, %.0f s elapsed, ~%.0f s left   ", completed,
                   pending.size(), elapsed,
                   elapsed / static_cast<double>(completed) *
                       static_cast<double>(pending.size() - completed));
    }
  });
  if (show_progress && !pending.empty()) std::fprintf(stderr, "\n");
}

}  // namespace

BenchOutcome run_bench_suite(const BenchSuite& suite, const std::string& dir, int threads,
                             const std::atomic<bool>* stop, bool show_progress) {
  fs::create_directories(dir);
  const int n_threads = resolve_threads(threads);
  const SuiteProblems sp = load_suite_problems(suite);
  BenchOutcome outcome;
  outcome.suite = suite;
  reference_values(suite, sp, dir, n_threads, stop, show_progress, outcome);
  run_pending(suite, sp, fs::path(dir) / "runs.jsonl", n_threads, stop, show_progress,
              outcome.runs);
  // f* is the best known value: a benchmark run that beat the long search raises it.
  outcome.f_star_source.assign(sp.problems.size(), "long search (f_star.json)");
  for (std::size_t i = 0; i < sp.problems.size(); ++i)
    for (const BenchRun& r : outcome.runs)
      if (r.problem == suite.problems[i] && r.final_objective > outcome.f_star[i]) {
        outcome.f_star[i] = r.final_objective;
        outcome.f_star_source[i] = "benchmark run " + r.setting + " seed " + std::to_string(r.seed);
      }
  std::sort(outcome.runs.begin(), outcome.runs.end(), [](const BenchRun& a, const BenchRun& b) {
    return std::tie(a.problem, a.setting, a.seed) < std::tie(b.problem, b.setting, b.seed);
  });
  outcome.interrupted = stop && stop->load();
  outcome.runs_planned =
      sp.problems.size() * suite.settings.size() * static_cast<std::size_t>(suite.seeds);
  return outcome;
}

}  // namespace stplace
