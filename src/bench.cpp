#include "stplace/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <mutex>

#include <nlohmann/json.hpp>
#include "stplace/parallel.hpp"

#include "json_reader.hpp"
#include "stplace/error.hpp"
#include "stplace/files.hpp"
#include "stplace/placement.hpp"
#include "stplace/plot.hpp"
#include "stplace/report.hpp"
#include "stplace/study.hpp"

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

// A round number at or above x with two significant digits (targets, axis ends).
double round_up(double x) {
  if (!(x > 0)) return 1e-4;
  const double p = std::pow(10.0, std::floor(std::log10(x)) - 1);
  return std::ceil(x / p - 1e-9) * p;
}

std::string tau_name(double tau) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", tau);
  return b;
}

double quantile_of(std::vector<double> v, double q) {  // v may hold +inf (failed runs)
  if (v.empty()) return kInf;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos)),
             hi = static_cast<std::size_t>(std::ceil(pos));
  if (!std::isfinite(v[hi])) return kInf;
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

// Best-so-far of a run at every evaluation 1..n (NaN before the first feasible point).
std::vector<double> trace_of(const BenchRun& r, int n) {
  std::vector<double> t(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
  std::size_t next = 0;
  double best = std::numeric_limits<double>::quiet_NaN();
  for (int e = 1; e <= n; ++e) {
    while (next < r.improvements.size() && r.improvements[next].first <= e)
      best = r.improvements[next++].second;
    t[static_cast<std::size_t>(e - 1)] = best;
  }
  return t;
}

const char* kColours[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948",
                          "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac", "#1f77b4", "#8c564b"};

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

BenchSuite load_bench_suite(const nlohmann::json& document, const std::string& suite_dir) {
  const ObjectReader root(document, "",
                          {"problems", "settings", "seeds", "max_evals", "targets", "f_star_evals",
                           "comment", "description"});
  BenchSuite s;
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

nlohmann::json run_bench(const BenchSuite& suite, const std::string& dir, int threads,
                         const std::atomic<bool>* stop, bool show_progress) {
  using nlohmann::json;
  fs::create_directories(dir);
  const fs::path journal = fs::path(dir) / "runs.jsonl";
  const fs::path cache_path = fs::path(dir) / "f_star.json";
  const int n_threads = resolve_threads(threads);

  // The problems, each with one shared cache of histories (built on every core).
  std::vector<Problem> problems;
  std::vector<std::string> hashes;
  std::vector<std::unique_ptr<PlacementProblem>> placements;
  for (const std::string& path : suite.problems) {
    const std::string text = read_text_file(path, InputLimits{}.max_file_bytes);
    problems.push_back(load_problem(parse_json_text(text, path)));
    hashes.push_back(sha256_hex(text));
    placements.push_back(std::make_unique<PlacementProblem>(problems.back(), 1));
  }

  // f*: a long, thorough search per problem (cached by the file's hash and the budget).
  json cache = fs::exists(cache_path)
                   ? json::parse(read_text_file(cache_path.string(), InputLimits{}.max_file_bytes))
                   : json::object();
  const int f_star_evals = suite.f_star_evals > 0 ? suite.f_star_evals : 10 * suite.max_evals;
  std::vector<double> f_star(problems.size()), objective_se(problems.size());
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const std::string& path = suite.problems[i];
    if (cache.contains(path) && cache[path].value("sha256", "") == hashes[i] &&
        cache[path].value("evaluations", 0) >= f_star_evals) {
      f_star[i] = cache[path]["f_star"];
      const json& se = cache[path]["objective_se"];  // null: one replication, no spread to measure
      objective_se[i] =
          se.is_number() ? se.get<double>() : std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (show_progress)
      std::fprintf(stderr, "f* of %s: %d evaluations...\n", path.c_str(), f_star_evals);
    // A global search (CRS2 inside AUGLAG, then a COBYLA polish) and a long multi-start
    // COBYLA; the better of the two is f*.
    double best = -kInf;
    std::vector<double> best_x;
    std::string how;
    for (int pass = 0; pass < 2; ++pass) {
      Problem p = problems[i];
      p.optimizer = OptimizerSettings{};
      p.optimizer.max_evals = f_star_evals / 2;
      p.optimizer.seed = 1000003 + static_cast<std::uint64_t>(pass);
      if (pass == 0) {
        p.optimizer.algorithm = "GN_CRS2_LM";
        p.optimizer.polish_fraction = 0.3;
      } else {
        p.optimizer.starts = 32;
      }
      const StudyResult st = optimise_placement(p, n_threads, stop);
      if (st.best.objective > best) {
        best = st.best.objective;
        best_x = st.search.best_x;
        objective_se[i] = st.best.objective_se;
        how = st.search.method;
      }
    }
    f_star[i] = best;
    cache[path] = {{"sha256", hashes[i]},
                   {"f_star", best},
                   {"objective_se", objective_se[i]},
                   {"evaluations", f_star_evals},
                   {"x", best_x},
                   {"method", "the better of two searches of " + std::to_string(f_star_evals / 2) +
                                  " evaluations: AUGLAG(GN_CRS2_LM) then LN_COBYLA, and LN_COBYLA "
                                  "from 32 starts; best: " +
                                  how}};
    write_file_atomically(cache_path.string(), cache.dump(2) + "\n");
  }

  // The runs: every (problem, setting, seed) not yet in the journal.
  std::vector<BenchRun> finished;
  std::set<std::string> done;
  if (fs::exists(journal)) {
    std::ifstream in(journal);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      try {
        BenchRun r = run_from_json(json::parse(line));
        if (done.insert(key_of(r.problem, r.setting, r.seed)).second) finished.push_back(r);
      } catch (const json::exception&) {
        // A line cut by a kill: that run is simply done again.
      }
    }
  }
  struct Pending {
    std::size_t problem, setting;
    int seed;
  };
  std::vector<Pending> pending;
  for (std::size_t i = 0; i < problems.size(); ++i)
    for (std::size_t s = 0; s < suite.settings.size(); ++s)
      for (int seed = 1; seed <= suite.seeds; ++seed)
        if (!done.count(key_of(suite.problems[i], suite.settings[s].name, seed)))
          pending.push_back({i, s, seed});
  // A line cut by a kill has no newline: start the next record on a line of its own.
  bool ends_in_newline = true;
  if (fs::exists(journal) && fs::file_size(journal) > 0) {
    std::ifstream tail(journal, std::ios::binary);
    tail.seekg(-1, std::ios::end);
    ends_in_newline = tail.get() == '\n';
  }
  std::ofstream out(journal, std::ios::app);
  if (!ends_in_newline) out << "\n";
  std::size_t completed = 0;
  const auto start = std::chrono::steady_clock::now();
  std::mutex journal_mutex;
  parallel_for(pending.size(), n_threads, [&](std::size_t k, std::size_t) {
    if (stop && stop->load()) return;
    const Pending& job = pending[k];
    PlacementBlackBox box(*placements[job.problem]);
    SearchSettings settings = search_settings(suite.settings[job.setting].optimizer);
    settings.seed = static_cast<std::uint64_t>(job.seed);
    const auto t0 = std::chrono::steady_clock::now();
    SearchResult result;
    try {
      result = maximise(box, settings, stop);
    } catch (const std::exception& e) {
      result.result_code = std::string("ERROR: ") + e.what();
    }
    if (result.interrupted) return;  // an unfinished run is not journalled: resume repeats it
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
    {
      const std::lock_guard<std::mutex> lock(journal_mutex);
      out << run_to_json(r).dump() << "\n";
      out.flush();  // finished runs survive a kill
      finished.push_back(r);
      ++completed;
      if (show_progress) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "\r  %zu / %zu runs, %.0f s elapsed, ~%.0f s left   ", completed,
                     pending.size(), elapsed,
                     elapsed / static_cast<double>(completed) *
                         static_cast<double>(pending.size() - completed));
      }
    }
  });
  if (show_progress && !pending.empty()) std::fprintf(stderr, "\n");

  // f* is the best known value: a benchmark run that beat the long search raises it.
  json f_star_json = json::object(), f_star_source = json::object();
  for (std::size_t i = 0; i < problems.size(); ++i) {
    std::string source = "long search (f_star.json)";
    for (const BenchRun& r : finished)
      if (r.problem == suite.problems[i] && r.final_objective > f_star[i]) {
        f_star[i] = r.final_objective;
        source = "benchmark run " + r.setting + " seed " + std::to_string(r.seed);
      }
    f_star_json[suite.problems[i]] = f_star[i];
    f_star_source[suite.problems[i]] = {{"source", source}, {"objective_se", objective_se[i]}};
  }
  // Targets: tau no smaller than about two standard errors of the objective. Given in the
  // suite they are absolute and shared; by default each problem gets 5 and 2 of its own
  // standard errors (a problem whose estimate has no spread gets 1e-3 and 1e-4 of |f*|).
  struct Target {
    std::string name;         ///< column suffix: "0.01", or "5se"
    std::vector<double> tau;  ///< per problem
  };
  std::vector<Target> targets;
  double se_max = 0;
  for (double se : objective_se) se_max = std::max(se_max, std::isfinite(se) ? se : 0.0);
  if (!suite.targets.empty()) {
    std::vector<double> given = suite.targets;
    std::sort(given.begin(), given.end(), std::greater<>());
    for (double tau : given)
      targets.push_back({tau_name(tau), std::vector<double>(problems.size(), tau)});
  } else {
    for (double k : {5.0, 2.0}) {
      Target t{tau_name(k) + "se", {}};
      for (std::size_t i = 0; i < problems.size(); ++i) {
        const double se = objective_se[i];
        t.tau.push_back(std::isfinite(se) && se > 0
                            ? round_up(k * se)
                            : (k > 3 ? 1e-3 : 1e-4) * std::max(1.0, std::abs(f_star[i])));
      }
      targets.push_back(t);
    }
  }

  std::sort(finished.begin(), finished.end(), [](const BenchRun& a, const BenchRun& b) {
    return std::tie(a.problem, a.setting, a.seed) < std::tie(b.problem, b.setting, b.seed);
  });
  auto index_of = [&](const std::string& problem) {
    return static_cast<std::size_t>(
        std::find(suite.problems.begin(), suite.problems.end(), problem) - suite.problems.begin());
  };

  // runs.csv
  std::ostringstream csv;
  csv << "problem,setting,seed,evaluations,final_objective,wall_s,result_code";
  for (const Target& t : targets) csv << ",evals_to_" << t.name;
  csv << "\n";
  for (const BenchRun& r : finished) {
    const std::size_t i = index_of(r.problem);
    if (i >= problems.size()) continue;
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, ",%d,%d,%.10g,%.3f,", r.seed, r.evaluations,
                  r.final_objective, r.wall_s);
    csv << r.problem << "," << r.setting << buffer << r.result_code;
    for (const Target& t : targets) {
      const int e = evaluations_to(r, f_star[i] - t.tau[i]);
      csv << ",";
      if (e > 0) csv << e;
    }
    csv << "\n";
  }
  write_file_atomically((fs::path(dir) / "runs.csv").string(), csv.str());

  // summary.json and summary.md
  json rows = json::array();
  std::ostringstream md;
  md << "# Optimiser benchmark\n\n"
     << finished.size() << " runs; " << suite.seeds << " seeds per setting, " << suite.max_evals
     << " evaluations per run. A run reaches a target when its best feasible objective is "
     << "at least f* - tau; "
     << (suite.targets.empty()
             ? "tau is 5 and 2 standard errors of each problem's objective (differences below "
               "about two standard errors are Monte Carlo noise).\n\n"
             : "the suite gives tau; rows marked below_noise in summary.json have tau under two "
               "standard errors of the objective.\n\n")
     << "| problem | f* | objective se | tau |\n| --- | --- | --- | --- |\n";
  for (std::size_t i = 0; i < problems.size(); ++i) {
    md << "| " << fs::path(suite.problems[i]).filename().string() << " | " << f_star[i] << " | "
       << objective_se[i] << " | ";
    for (std::size_t t = 0; t < targets.size(); ++t)
      md << (t ? ", " : "") << tau_name(targets[t].tau[i]);
    md << " |\n";
  }
  md << "\n| setting | problem | tau | runs | successes | success rate | median evals | p90 evals "
        "| ERT |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const BenchSetting& setting : suite.settings)
    for (std::size_t i = 0; i < problems.size(); ++i)
      for (const Target& target : targets) {
        const double tau = target.tau[i];
        std::vector<BenchRun> runs;
        for (const BenchRun& r : finished)
          if (r.setting == setting.name && r.problem == suite.problems[i]) runs.push_back(r);
        std::vector<double> evals;
        int successes = 0;
        for (const BenchRun& r : runs) {
          const int e = evaluations_to(r, f_star[i] - tau);
          evals.push_back(e > 0 ? e : kInf);
          successes += e > 0;
        }
        const double median = quantile_of(evals, 0.5), p90 = quantile_of(evals, 0.9);
        const double ert = expected_running_time(runs, f_star[i] - tau);
        const double rate =
            runs.empty() ? 0.0 : static_cast<double>(successes) / static_cast<double>(runs.size());
        rows.push_back({{"setting", setting.name},
                        {"problem", suite.problems[i]},
                        {"target", tau},
                        {"target_name", target.name},
                        {"runs", runs.size()},
                        {"successes", successes},
                        {"success_rate", rate},
                        {"median_evals", finite_or_null(median)},
                        {"p90_evals", finite_or_null(p90)},
                        {"ert", finite_or_null(ert)},
                        {"below_noise", tau < 2 * objective_se[i]}});
        auto cell = [](double v) {
          return std::isfinite(v) ? std::to_string(static_cast<long long>(std::llround(v)))
                                  : std::string("-");
        };
        char rate_text[16];
        std::snprintf(rate_text, sizeof rate_text, "%.0f %%", 100 * rate);
        md << "| " << setting.name << " | " << fs::path(suite.problems[i]).filename().string()
           << " | " << target.name << " = " << tau_name(tau) << " | " << runs.size() << " | "
           << successes << " | " << rate_text << " | " << cell(median) << " | " << cell(p90)
           << " | " << cell(ert) << " |\n";
      }
  md << "\nMedian and 90th percentile of the evaluations to the target count runs that never "
        "reached it "
        "as infinite ('-' when more than half, or more than a tenth, of the runs failed). ERT "
        "(COCO): the "
        "evaluations every run spent until it reached the target, or all its evaluations when it "
        "never did, "
        "summed and divided by the number of successful runs.\n";
  json target_json = json::array();
  for (const Target& t : targets) {
    json per = json::object();
    for (std::size_t i = 0; i < problems.size(); ++i) per[suite.problems[i]] = t.tau[i];
    target_json.push_back({{"name", t.name}, {"tau", per}});
  }
  json summary = {{"f_star", f_star_json},
                  {"f_star_source", f_star_source},
                  {"targets", target_json},
                  {"max_objective_se", se_max},
                  {"seeds", suite.seeds},
                  {"max_evals", suite.max_evals},
                  {"rows", rows}};
  write_file_atomically((fs::path(dir) / "summary.json").string(), summary.dump(2) + "\n");
  write_file_atomically((fs::path(dir) / "summary.md").string(), md.str());

  // Data profiles: fraction of (problem, seed) pairs solved within k evaluations, per setting.
  std::vector<std::string> panels;
  for (const Target& target : targets) {
    plot::LineChart c;
    c.title =
        "Data profile, tau = " + target.name + ": share of (problem, seed) pairs within f* - tau";
    c.x_label = "objective evaluations (log scale)";
    c.y_label = "share of pairs solved";
    c.log_x = true;
    for (std::size_t s = 0; s < suite.settings.size(); ++s) {
      plot::Series series;
      series.label = suite.settings[s].name;
      series.color = kColours[s % 12];
      std::vector<int> needed;
      std::size_t pairs = 0;
      for (const BenchRun& r : finished) {
        if (r.setting != suite.settings[s].name) continue;
        ++pairs;
        const std::size_t i = index_of(r.problem);
        const int e = evaluations_to(r, f_star[i] - target.tau[i]);
        if (e > 0) needed.push_back(e);
      }
      std::sort(needed.begin(), needed.end());
      if (!pairs) continue;
      series.points.push_back({1, 0});
      for (std::size_t j = 0; j < needed.size(); ++j)
        series.points.push_back({static_cast<double>(needed[j]),
                                 static_cast<double>(j + 1) / static_cast<double>(pairs)});
      series.points.push_back({static_cast<double>(suite.max_evals),
                               static_cast<double>(needed.size()) / static_cast<double>(pairs)});
      c.series.push_back(series);
    }
    panels.push_back(plot::line_chart_svg(c));
  }
  write_file_atomically((fs::path(dir) / "profiles.svg").string(), plot::stack_vertically(panels));

  // Convergence: median and quartiles of f* - best so far, per setting, one panel per problem.
  std::vector<std::string> curves;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    plot::LineChart c;
    c.title = "Convergence on " + fs::path(suite.problems[i]).filename().string() +
              ": median and quartiles of the best feasible objective";
    c.x_label = "objective evaluations (log scale)";
    c.y_label = "best feasible objective";
    c.log_x = true;
    for (std::size_t s = 0; s < suite.settings.size(); ++s) {
      std::vector<std::vector<double>> traces;
      for (const BenchRun& r : finished)
        if (r.setting == suite.settings[s].name && r.problem == suite.problems[i])
          traces.push_back(trace_of(r, suite.max_evals));
      if (traces.empty()) continue;
      plot::Series series;
      series.label = suite.settings[s].name;
      series.color = kColours[s % 12];
      for (int e = 1; e <= suite.max_evals; e = std::max(e + 1, static_cast<int>(e * 1.05))) {
        std::vector<double> at;
        for (const auto& t : traces)
          if (std::isfinite(t[static_cast<std::size_t>(e - 1)]))
            at.push_back(t[static_cast<std::size_t>(e - 1)]);
        if (at.size() * 2 < traces.size()) continue;  // a median needs half the runs feasible
        const double x = e;
        series.points.push_back({x, quantile_of(at, 0.5)});
        series.band_low.push_back({x, quantile_of(at, 0.25)});
        series.band_high.push_back({x, quantile_of(at, 0.75)});
      }
      c.series.push_back(series);
    }
    curves.push_back(plot::line_chart_svg(c));
  }
  write_file_atomically((fs::path(dir) / "convergence.svg").string(),
                        plot::stack_vertically(curves));
  summary["interrupted"] = stop && stop->load();
  summary["runs_done"] = finished.size();
  summary["runs_planned"] =
      problems.size() * suite.settings.size() * static_cast<std::size_t>(suite.seeds);
  return summary;
}

}  // namespace stplace
