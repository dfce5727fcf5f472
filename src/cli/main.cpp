// stplace: the command line, a thin layer over the library.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/mpi_sweep.hpp"
#include "stplace/app/commands.hpp"
#include "stplace/app/figures.hpp"
#include "stplace/app/sweep.hpp"
#include "stplace/core/error.hpp"
#include "stplace/core/version.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/output/bench_report.hpp"
#include "stplace/output/drawing.hpp"
#include "stplace/output/figures.hpp"
#include "stplace/output/map_report.hpp"
#include "stplace/output/report.hpp"
#include "stplace/output/study_report.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/problem/overrides.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/simulation/simulation.hpp"
#include "stplace/simulation/skymap.hpp"

namespace {

using nlohmann::json;
using namespace stplace;

constexpr int kExitInput = 2;
constexpr int kExitFailure = 1;

// Ctrl-C asks a search to stop and still write its best result; a second Ctrl-C
// ends the process at once.
std::atomic<bool> g_interrupted{false};  // lock-free, so safe to set from a signal handler

InputLimits g_limits;         // set once from the command line, before any file is read
int g_rank = 0, g_ranks = 1;  // MPI: this process's rank and the number of ranks

std::string shortest(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", x);
  return text;
}

// Range checks that say what was expected in plain words, with the value as typed:
// "--max-evals: must be at least 1, got -5".
CLI::Validator within(double lo, double hi, const std::string& note = "") {
  return CLI::Validator(
      [lo, hi, note](std::string& in) -> std::string {
        double v = 0;
        try {
          std::size_t used = 0;
          v = std::stod(in, &used);
          if (used != in.size()) throw std::invalid_argument(in);
        } catch (const std::exception&) {
          return "expected a number, got " + in;
        }
        if (v >= lo && v <= hi) return "";
        const std::string range = hi >= 1e300 ? "at least " + shortest(lo)
                                              : "in [" + shortest(lo) + ", " + shortest(hi) + "]";
        return "must be " + range + note + ", got " + in;
      },
      hi >= 1e300 ? ">= " + shortest(lo) : "[" + shortest(lo) + ", " + shortest(hi) + "]");
}
CLI::Validator at_least(double lo) {
  return within(lo, 1e308);
}

// A file or folder to write: given, it must name something ("" is not "standard output").
const CLI::Validator kPathToWrite(
    [](std::string& in) -> std::string {
      return in.empty() ? "the path is empty; give a file or folder, or leave the option out" : "";
    },
    "PATH");

// The subcommands, and the spellings taken for them.
const std::vector<std::string> kCommands = {"check", "evaluate", "timeline", "intervals",
                                            "map",   "draw",     "view",     "optimize",
                                            "bench", "report",   "sweep"};

struct CommonOptions {
  std::string problem_path;
  bool json_output = false;
  std::string out_path;
  std::vector<std::string> overrides;
  int threads = 0;
  bool strict = false;  ///< --strict: the problem's warnings are errors
};

// The input limits (docs/reliability.md), on every command that reads a file.
void add_limit_options(CLI::App* command) {
  command
      ->add_option_function<double>(
          "--max-steps", [](double v) { g_limits.max_steps = v; },
          "refuse problems of more steps x replications (default 4e9, a guard on run time)")
      ->check(within(1, 1e308));
  command
      ->add_option_function<double>(
          "--max-input-mib",
          [](double v) { g_limits.max_file_bytes = static_cast<std::size_t>(v * 1048576.0); },
          "refuse larger input files (default 16)")
      ->check(within(0.001, 4096));
  command
      ->add_option_function<int>(
          "--max-json-depth", [](int v) { g_limits.max_nesting = v; },
          "refuse JSON nested deeper (default 64)")
      ->check(within(2, 100000));
  command
      ->add_option_function<double>(
          "--max-memory-gib",
          [](double v) { g_limits.max_memory_bytes = v * 1024.0 * 1024.0 * 1024.0; },
          "refuse outputs estimated to need more memory (default 8)")
      ->check(within(0.001, 1e6));
}

void add_common(CLI::App* command, CommonOptions& o) {
  command->add_option("problem", o.problem_path, "problem file (JSON)")->required();
  command->add_flag("--json", o.json_output, "machine-readable result on standard output");
  command->add_option("--out", o.out_path, "write the result to this file instead")
      ->check(kPathToWrite);
  command
      ->add_option("--set", o.overrides,
                   "override one key: key.path=VALUE (VALUE is JSON; repeatable)")
      ->take_all()
      ->allow_extra_args(false);
  command
      ->add_option("--threads", o.threads,
                   "threads (0, the default: every core; same result for any N)")
      ->check(within(0, 1024, " (0: every core)"));
  command->add_flag("--strict", o.strict,
                    "refuse a problem with warnings (inputs valid but almost surely not meant)");
  add_limit_options(command);
}

std::string read_file(const std::string& path) {
  return read_text_file(path, g_limits.max_file_bytes);
}

// Reads the file, applies --set, loads; says the warnings (or refuses them, --strict).
LoadedProblem load(const CommonOptions& o) {
  LoadedProblem l =
      load_problem_text(read_file(o.problem_path), o.problem_path, o.overrides,
                        std::filesystem::path(o.problem_path).parent_path().string(), g_limits);
  // Valid but almost surely not meant: said on stderr by every command, refused by --strict.
  if (o.strict) refuse_warnings(l.problem);
  if (g_rank > 0) return l;  // --mpi-replications: rank 0 speaks for every rank
  for (const std::string& w : l.problem.warnings) std::cerr << "stplace: warning: " << w << "\n";
  for (const std::string& n : l.problem.notes) std::cerr << "stplace: note: " << n << "\n";
  return l;
}

// Writes to --out atomically (a temporary file renamed into place), else to stdout.
void emit(const CommonOptions& o, const std::string& text) {
  if (o.out_path.empty()) {
    std::cout << text;
    std::cout.flush();
    return;
  }
  write_file_atomically(o.out_path, text);
}

int run_check(const CommonOptions& o, bool resolved) {
  const LoadedProblem l = load(o);
  const SunSides sides = sun_sides(l.problem, o.threads);
  for (const std::string& w : sun_side_warnings(sides)) {
    if (o.strict) throw InputError("", w + " (--strict refuses warnings)");
    std::cerr << "stplace: warning: " << w << "\n";
  }
  if (o.json_output) {
    emit(o, check_result_json(l, resolved, &sides).dump(2) + "\n");
  } else {
    std::string text = "valid problem file: " + o.problem_path + "\n\n" +
                       orbit_summary_text(l.problem, summarize_orbit(l.problem.flight)) +
                       sun_sides_text(sides);
    if (resolved) text += "\nresolved problem:\n" + resolved_json(l.problem).dump(2) + "\n";
    emit(o, text);
  }
  return 0;
}

// --mpi-replications: the team of every rank, or null on one process; refused where it
// cannot work.
std::unique_ptr<ReplicationTeam> replication_team(bool mpi_replications) {
  if (!mpi_replications) return nullptr;
  if (!cli::mpi_built())
    throw InputError("--mpi-replications",
                     "this stplace was built without MPI (install "
                     "libopenmpi-dev and rebuild)");
  return g_ranks > 1 ? cli::mpi_team() : nullptr;
}

int run_evaluate(const CommonOptions& o, bool reference, bool mpi_replications) {
  if (mpi_replications && reference)
    throw InputError("--mpi-replications", "not with --reference (the plain path runs alone)");
  const std::unique_ptr<ReplicationTeam> team = replication_team(mpi_replications);
  if (!team && g_rank > 0) return 0;  // rank 0 alone evaluates
  const LoadedProblem l = load(o);
  EvaluateOutcome outcome;
  if (team) {
    // Every rank counts its block of replications; rank 0 finishes and prints.
    outcome.evaluation = evaluate_placement(
        l.problem.flight, l.problem.tracker_list(), l.problem.objective,
        ExecutionContext(o.threads).with_team(team.get()), l.problem.device_list());
    if (!team->root()) return 0;
    outcome.warnings = evaluation_warnings(l.problem, outcome.evaluation);
  } else {
    outcome = evaluate_loaded(l, reference, o.threads);
  }
  for (const std::string& w : outcome.warnings) std::cerr << "stplace: warning: " << w << "\n";
  if (o.json_output)
    emit(o, evaluate_result_json(l, outcome).dump(2) + "\n");
  else
    emit(o, evaluation_text(l.problem, outcome.evaluation));
  return 0;
}

int run_timeline(const CommonOptions& o, const std::string& svg_path, double orbits,
                 const std::string& oem_path, const std::string& aem_path) {
  const LoadedProblem l = load(o);
  check_timeline_memory(l.problem, o.json_output, g_limits);
  if (!oem_path.empty()) write_file_atomically(oem_path, replay_oem(l.problem));
  if (!aem_path.empty()) write_file_atomically(aem_path, replay_aem(l.problem));
  const bool files_only = !oem_path.empty() || !aem_path.empty();
  if (!svg_path.empty()) {
    CommonOptions to_file = o;
    to_file.out_path = svg_path;
    const double period = summarize_orbit(l.problem.flight).keplerian_period_s;
    emit(to_file, timeline_strip(l.problem, orbits * period));
    // The picture alone was asked for unless --out, --json or a redirected stdout asks
    // for the rows too (`timeline f --svg s.svg > t.csv` writes both).
    if (o.out_path.empty() && !o.json_output && isatty(STDOUT_FILENO)) return 0;
  }
  // So do the OEM and AEM files.
  if (files_only && o.out_path.empty() && !o.json_output && isatty(STDOUT_FILENO)) return 0;
  if (o.json_output) {
    emit(o, timeline_result_json(l).dump() + "\n");
    return 0;
  }
  // Straight to the file or stdout: 864 000 rows are 200 MB.
  if (o.out_path.empty()) {
    timeline_csv(std::cout, l.problem);
    std::cout.flush();
  } else {
    write_file_atomically(o.out_path, [&](std::ostream& out) { timeline_csv(out, l.problem); });
  }
  return 0;
}

struct MapCommandOptions {
  MapOptions map;
  std::string csv_path, svg_path, az_range, el_range, levels;
};

// "a,b" -> {a, b}; throws InputError naming the option.
std::pair<double, double> parse_range(const std::string& text, const std::string& option) {
  const auto comma = text.find(',');
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    std::size_t used = 0;
    const double a = std::stod(text.substr(0, comma), &used);
    const double b = std::stod(text.substr(comma + 1), &used);
    return {a, b};
  } catch (const std::exception&) {
    throw InputError(option, "expected MIN,MAX in degrees, got \"" + text + "\"");
  }
}

std::vector<double> parse_levels(const std::string& text) {
  std::vector<double> levels;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      throw InputError("--levels", "expected numbers separated by commas, got \"" + text + "\"");
    levels.push_back(v);
  }
  return levels;
}

int run_map(const CommonOptions& o, MapCommandOptions m) {
  const LoadedProblem l = load(o);
  if (!m.az_range.empty()) m.map.az_deg = parse_range(m.az_range, "--az");
  if (!m.el_range.empty()) m.map.el_deg = parse_range(m.el_range, "--el");
  const MapOutcome out = map_loaded(l, m.map, o.threads);
  const std::vector<double> levels =
      m.levels.empty() ? default_map_levels(out.what) : parse_levels(m.levels);
  const std::string csv = map_csv(out);
  if (!m.svg_path.empty()) {
    CommonOptions to_file = o;
    to_file.out_path = m.svg_path;
    emit(to_file, map_svg(l, out, levels));
  }
  if (!m.csv_path.empty()) {
    CommonOptions to_file = o;
    to_file.out_path = m.csv_path;
    emit(to_file, csv);
  }
  if (o.json_output)
    emit(o, map_result_json(l, out).dump() + "\n");
  else if ((m.svg_path.empty() && m.csv_path.empty()) || !o.out_path.empty())
    emit(o, csv);
  return 0;
}

void install_interrupt_handler();

int run_bench_command(const std::string& suite_path, const std::string& dir, int threads,
                      bool json_output) {
  const std::string text = read_file(suite_path);
  const BenchSuite suite =
      load_bench_suite(parse_json_text(text, suite_path, g_limits),
                       std::filesystem::path(suite_path).parent_path().string(), g_limits);
  install_interrupt_handler();
  const json summary = run_bench(suite, dir, threads, &g_interrupted, isatty(STDERR_FILENO));
  if (json_output) {
    std::cout << summary.dump(2) << "\n";
  } else {
    std::cout << "wrote " << dir
              << "/runs.csv, summary.json, summary.md, profiles.svg, convergence.svg ("
              << summary["runs_done"].get<std::size_t>() << " of "
              << summary["runs_planned"].get<std::size_t>() << " runs)\n";
  }
  return summary["interrupted"].get<bool>() ? 130 : 0;
}

int run_report(const std::string& result_path, const std::string& out_path, int threads) {
  const std::string text = read_file(result_path);
  const json result = parse_json_text(text, result_path, g_limits);
  CommonOptions o;
  o.out_path = out_path;
  // An HTML page of a megabyte is no use on a terminal: ask where to write it.
  if (out_path.empty() && isatty(STDOUT_FILENO))
    throw InputError("--out",
                     "the report is an HTML page: give --out report.html (or redirect "
                     "standard output to a file)");
  try {
    emit(o, study_report(result, threads));
  } catch (const json::exception& e) {
    throw InputError(result_path, std::string("not an `optimize --json` result: ") + e.what());
  } catch (const InputError& e) {
    throw InputError(result_path, e.what());  // "RESULT.json: problem...: what is wrong"
  }
  return 0;
}

extern "C" void on_interrupt(int) {
  if (g_interrupted.exchange(true)) _exit(130);
}

void install_interrupt_handler() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
}

struct OptimizeOptions {
  OptimizeSettings settings;
  std::string history_path, save_problem_path, report_path, checkpoint_path, resume_path;
  double cache_mib = static_cast<double>(kDefaultHistoryCacheBytes >> 20);
  bool mpi_replications = false;
  bool requirement_costs = false;
};

// The problem the search runs on: a requirement that cannot be met even alone is said
// before the search, which goes on without it (--strict refuses it); every rank drops the
// same ones. `dropped` gets them.
Problem problem_to_search(const Problem& problem, const CommonOptions& o,
                          std::vector<RequirementBound>& dropped) {
  const std::vector<RequirementBound> bounds = bound_requirements(problem, o.threads);
  for (const RequirementBound& b : bounds) {
    if (b.reachable) continue;
    const std::string text = unreachable_text(problem, b);
    if (o.strict)
      throw InputError(b.key, text.substr(b.key.size() + 2) +
                                  " (--strict refuses to search "
                                  "without it)");
    if (g_rank == 0)
      std::cerr << "stplace: warning: " << text << "; the search goes on without it\n";
    dropped.push_back(b);
  }
  return dropped.empty() ? problem : without_unreachable(problem, bounds);
}

// After the search: the requirements dropped before it and, when asked, what each kept one
// cost (one more search each); into the result `j`, and as the text's closing tables.
std::string requirements_after_search(const Problem& problem, const Problem& searched,
                                      const StudyResult& study,
                                      const std::vector<RequirementBound>& dropped,
                                      const OptimizeOptions& opt, const ExecutionContext& run,
                                      json& j) {
  std::string text;
  if (!dropped.empty()) {
    j["requirements_dropped"] = dropped_requirements_json(problem, dropped, study.validation);
    for (const RequirementBound& b : dropped)
      j["warnings"].push_back(unreachable_text(problem, b) + "; the search went on without it");
    text = dropped_requirements_text(problem, dropped, study.validation);
  }
  if (!searched.requirements.empty()) {
    std::vector<RequirementCost> costs;
    if (opt.requirement_costs && !study.search.interrupted)
      costs = requirement_costs(searched, run.with_stop(&g_interrupted));
    if (!costs.empty()) j["requirement_costs"] = requirement_table_json(searched, study, costs);
    text += requirement_table_text(searched, study, costs);
  }
  return text;
}

int run_optimize(CommonOptions o, const OptimizeOptions& opt) {
  const std::unique_ptr<ReplicationTeam> team = replication_team(opt.mpi_replications);
  if (!team && g_rank > 0) return 0;  // rank 0 alone optimises
  // The command-line settings are overrides of the file's optimizer block, validated and recorded.
  for (const std::string& assignment : optimizer_overrides(opt.settings))
    o.overrides.push_back(assignment);
  const LoadedProblem l = load(o);
  std::vector<RequirementBound> dropped;
  const Problem searched = problem_to_search(l.problem, o, dropped);
  const ExecutionContext run =
      ExecutionContext(o.threads)
          .with_cache_bytes(static_cast<std::size_t>(opt.cache_mib * 1024.0 * 1024.0))
          .with_team(team.get());
  if (team && !team->root()) {  // take part in rank 0's evaluations; it alone writes
    optimize_placement(searched, run);
    if (opt.requirement_costs) requirement_costs(searched, run);
    return 0;
  }

  install_interrupt_handler();
  const bool show_progress = isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  ProgressFunction progress;
  if (show_progress) {
    progress = [&](const SearchResult& r, int max_evals) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last < std::chrono::milliseconds(250) && r.evaluations < max_evals) return;
      last = now;
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const double remaining = elapsed / r.evaluations * (max_evals - r.evaluations);
      std::fprintf(stderr, "\r  %d / %d evaluations, best %.6f, %.1f s elapsed, ~%.0f s left   ",
                   r.evaluations, max_evals, r.found_feasible ? r.best_objective : NAN, elapsed,
                   remaining);
    };
  }
  std::optional<EvaluationJournal> journal;
  if (!opt.checkpoint_path.empty() && !opt.resume_path.empty())
    throw InputError("--resume",
                     "give either --checkpoint FILE (a new journal) or --resume FILE, not both");
  if (!opt.checkpoint_path.empty())
    journal = EvaluationJournal::create(opt.checkpoint_path, problem_fingerprint(searched));
  if (!opt.resume_path.empty())
    journal = EvaluationJournal::resume(opt.resume_path, problem_fingerprint(searched));
  const StudyResult study = optimize_placement(searched, run.with_stop(&g_interrupted), progress,
                                               journal ? &*journal : nullptr);
  if (show_progress) std::fprintf(stderr, "\n");

  if (!opt.history_path.empty()) {
    std::ostringstream csv;
    write_history_csv(csv, study);
    CommonOptions to_file = o;
    to_file.out_path = opt.history_path;
    emit(to_file, csv.str());
  }
  if (!opt.save_problem_path.empty()) {
    CommonOptions to_file = o;
    to_file.out_path = opt.save_problem_path;
    emit(to_file, saved_problem_text(l, study, opt.save_problem_path));
  }
  json j = optimize_result_json(l, study);
  const std::string requirements_text =
      requirements_after_search(l.problem, searched, study, dropped, opt, run, j);
  if (!opt.report_path.empty()) {
    CommonOptions to_file = o;
    to_file.out_path = opt.report_path;
    emit(to_file, study_report(j, o.threads));
  }
  emit(o, o.json_output ? j.dump(2) + "\n" : study_text(study) + requirements_text);
  return study.search.interrupted ? 130 : 0;
}

// Each subcommand: its options, registered on `app`, and what runs when it is chosen.
// The options live in shared state that the runner keeps.
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

Command add_check(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto resolved = std::make_shared<bool>(false);
  CLI::App* c = app.add_subcommand("check", "validate a problem file and print the derived orbit");
  add_common(c, *o);
  c->add_flag("--resolved", *resolved, "also print the problem with every default filled in");
  return {c, [o, resolved] { return run_check(*o, *resolved); }};
}

Command add_evaluate(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto reference = std::make_shared<bool>(false);
  auto mpi_replications = std::make_shared<bool>(false);
  CLI::App* c = app.add_subcommand("evaluate",
                                   "T_rel and joint measures of the placement written in the file");
  add_common(c, *o);
  c->add_flag("--reference", *reference,
              "the plain model instead of the fast paths: direct trigonometry every step, "
              "double precision, angle tests, one tracker at a time (slower; for checking)");
  c->add_flag("--mpi-replications", *mpi_replications,
              "under mpirun: spread the replications over the ranks (rank 0 prints; the same "
              "result as one process)");
  return {c, [o, reference, mpi_replications] {
            return run_evaluate(*o, *reference, *mpi_replications);
          }};
}

Command add_draw(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string svg_path;
    bool sky = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = app.add_subcommand(
      "draw", "the spacecraft from its mesh with each tracker's cones and the Sun (SVG)");
  add_common(c, o->common);
  c->add_option("--svg", o->svg_path, "the SVG file to write (default: stdout, or --out)")
      ->check(kPathToWrite);
  c->add_flag("--sky", o->sky,
              "the sky instead: the star catalogue in right ascension and declination with "
              "each head's boresight over the first orbit (docs/model.md 21)");
  return {c, [o] {
            const LoadedProblem l = load(o->common);
            CommonOptions to = o->common;
            if (!o->svg_path.empty()) to.out_path = o->svg_path;
            emit(to, o->sky ? sky_chart_svg(sky_chart(l.problem)) : draw_spacecraft(l.problem));
            return 0;
          }};
}

Command add_view(CLI::App& app) {
  struct Options {
    CommonOptions common;
    double orbits = 1;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = app.add_subcommand(
      "view",
      "an interactive 3-D view of the flight: the spacecraft, each head's cones by its "
      "state, the Sun, the Earth and the Moon in body axes (one HTML file)");
  add_common(c, o->common);
  c->add_option("--orbits", o->orbits, "the Keplerian periods of replication 0 it plays")
      ->check(CLI::Range(0.01, 30.0))
      ->default_val(1);
  return {c, [o] {
            const LoadedProblem l = load(o->common);
            const double period = summarize_orbit(l.problem.flight).keplerian_period_s;
            emit(o->common, view_page(l.problem, o->orbits * period));
            return 0;
          }};
}

// `intervals` (and `timeline --intervals`): replication 0's intervals, as text, CSV or
// JSON.
int run_intervals(const CommonOptions& o, bool csv) {
  const LoadedProblem l = load(o);
  const std::vector<TimelineInterval> intervals = timeline_intervals(l.problem);
  if (o.json_output) {
    json j = intervals_json(l.problem, intervals);
    j["provenance"] = provenance_json(l.provenance, l.problem);
    emit(o, j.dump(2) + "\n");
  } else {
    emit(o, csv ? intervals_csv(l.problem, intervals) : intervals_text(l.problem, intervals));
  }
  return 0;
}

Command add_intervals(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto csv = std::make_shared<bool>(false);
  CLI::App* c = app.add_subcommand(
      "intervals",
      "every blinded and outage interval of the first replication, per head and device, with "
      "a summary per cause (an access report)");
  add_common(c, *o);
  c->add_flag("--csv", *csv, "one CSV row per interval instead of the text report");
  return {c, [o, csv] { return run_intervals(*o, *csv); }};
}

Command add_timeline(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string svg_path, oem_path, aem_path;
    double orbits = 3;
    bool intervals = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = app.add_subcommand("timeline", "one CSV row per step of the first replication");
  add_common(c, o->common);
  c->add_flag("--intervals", o->intervals,
              "the intervals instead of the steps: `intervals --csv` (with --json, its JSON)");
  c->add_option("--svg", o->svg_path,
                "write the timeline strip as an SVG image; the CSV still goes to --out, or to "
                "stdout when it is not a terminal")
      ->check(kPathToWrite);
  c->add_option("--orbits", o->orbits, "orbits shown in the SVG strip (default 3)")
      ->check(within(0.01, 1000));
  c->add_option("--oem", o->oem_path,
                "write the orbit as a CCSDS OEM (EME2000, UTC; orbit.oem_file reads it back)")
      ->check(kPathToWrite);
  c->add_option("--aem", o->aem_path,
                "write the attitude as a CCSDS AEM (EME2000 to SC_BODY_1, quaternions; "
                "attitude.aem_file reads it back)")
      ->check(kPathToWrite);
  return {c, [o] {
            if (o->intervals) return run_intervals(o->common, true);
            return run_timeline(o->common, o->svg_path, o->orbits, o->oem_path, o->aem_path);
          }};
}

Command add_optimize(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto x = std::make_shared<OptimizeOptions>();
  CLI::App* c = app.add_subcommand("optimize",
                                   "search the free trackers' az/el and print the best placement");
  c->alias("optimise");
  add_common(c, *o);
  c->add_option("--algorithm", x->settings.algorithm, "NLopt algorithm (overrides the file)");
  c->add_option("--max-evals", x->settings.max_evals, "evaluation budget (overrides the file)")
      ->check(at_least(1));
  c->add_option("--starts", x->settings.starts, "local runs (overrides the file)")
      ->check(at_least(1));
  c->add_option("--cache-mib", x->cache_mib,
                "memory for cached attitude histories, MiB (default 4096); replications "
                "beyond it are flown again at every evaluation, same result, slower")
      ->check(within(0, 1e7));
  c->add_option("--seed", x->settings.seed, "optimiser seed (overrides the file)")
      ->check(at_least(0));
  c->add_option("--history", x->history_path,
                "write every evaluation (x, objective, feasible) as CSV");
  c->add_option("--save-problem", x->save_problem_path,
                "write the problem file with the best placement: your file (and --set) in your key "
                "order, only the free trackers' az_deg/el_deg changed and relative file paths "
                "made relative to its folder, ready for evaluate");
  c->add_option("--checkpoint", x->checkpoint_path,
                "journal every evaluation to FILE (flushed as it goes) for --resume")
      ->check(kPathToWrite);
  c->add_option("--resume", x->resume_path,
                "replay the journal FILE of a killed run and continue it to the same result")
      ->check(kPathToWrite);
  c->add_option("--report", x->report_path,
                "write a self-contained HTML study report (maps, timeline, convergence)")
      ->check(kPathToWrite);
  c->add_flag("--mpi-replications", x->mpi_replications,
              "under mpirun: every rank flies and counts its block of the replications at each "
              "evaluation, rank 0 searches and writes (the same result as one process)");
  c->add_flag("--requirement-costs", x->requirement_costs,
              "after the search, run it again once per requirement with that one relaxed, and "
              "report what each cost the objective");
  return {c, [o, x] { return run_optimize(*o, *x); }};
}

Command add_map(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto m = std::make_shared<MapCommandOptions>();
  CLI::App* c = app.add_subcommand("map", "T_rel of one tracker over an az/el grid (CSV, SVG)");
  add_common(c, *o);
  c->add_option("--tracker", m->map.tracker,
                "the tracker whose exclusion angles are mapped (default: the first)");
  c->add_option("--grid-deg", m->map.grid_deg, "grid step, deg (default 5)");
  c->add_option("--az", m->az_range, "azimuth range MIN,MAX, deg (default -180,180)");
  c->add_option("--el", m->el_range, "elevation range MIN,MAX, deg (default -90,90)");
  c->add_option("--device", m->map.device,
                "map a device's measures over its mounting directions instead (docs/model.md 17)");
  c->add_option("--what", m->map.what,
                "t_rel (default), sun, earth, moon, or gain; with --device: sun_free, "
                "earth_view_factor, linked, contacts_per_orbit, longest_gap_s or power_factor");
  c->add_option("--gain-term", m->map.gain_term,
                "the redundancy term of a gain map (default: the objective's, else at_least_2)");
  c->add_option("--levels", m->levels, "contour levels, e.g. 0.5,0.8,0.9");
  c->add_option("--csv", m->csv_path, "write the grid as CSV")->check(kPathToWrite);
  c->add_option("--svg", m->svg_path, "write the map as an SVG image")->check(kPathToWrite);
  return {c, [o, m] { return run_map(*o, *m); }};
}

Command add_bench(CLI::App& app) {
  struct Options {
    std::string suite, dir = "bench-results";
    int threads = 0;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c =
      app.add_subcommand("bench", "benchmark optimiser settings on a suite (data profiles, ERT)");
  c->add_option("suite", o->suite, "the suite file (JSON)")->required();
  c->add_option("--out", o->dir, "the results folder (default bench-results); rerun to resume")
      ->check(kPathToWrite);
  c->add_option("--threads", o->threads, "parallel runs (0, the default: every core)")
      ->check(within(0, 1024, " (0: every core)"));
  c->add_flag("--json", o->json, "print summary.json on standard output");
  add_limit_options(c);
  return {c, [o] { return run_bench_command(o->suite, o->dir, o->threads, o->json); }};
}

int run_sweep_command(const std::string& sweep_path, const std::string& dir, int threads,
                      bool json_output) {
  const std::string text = read_file(sweep_path);
  const SweepSpec spec =
      load_sweep(parse_json_text(text, sweep_path, g_limits),
                 std::filesystem::path(sweep_path).parent_path().string(), g_limits);
  install_interrupt_handler();
  if (g_ranks > 1 && g_rank > 0) {  // a worker: run what rank 0 hands out
    cli::mpi_sweep_worker(spec, threads);
    return 0;
  }
  const bool show_progress = isatty(STDERR_FILENO);
  std::size_t shown = 0;
  SweepExecutor here = [&](const std::vector<SweepCase>& pending,
                           const std::function<void(const json&)>& finished) {
    for (const SweepCase& c : pending) {
      if (g_interrupted) break;
      finished(run_sweep_case(spec, c, threads));
      if (show_progress)
        std::fprintf(stderr, "\r  case %zu of %zu done   ", ++shown, pending.size());
    }
    if (show_progress && shown) std::fprintf(stderr, "\n");
  };
  bool handed_out = false;  // under MPI: whether the workers were given work (or a stop)
  if (g_ranks > 1) {
    here = [&handed_out, inner = cli::mpi_sweep_executor(&g_interrupted, g_ranks)](
               const std::vector<SweepCase>& pending,
               const std::function<void(const json&)>& finished) {
      handed_out = true;
      inner(pending, finished);
    };
  }
  std::optional<SweepOutcome> ran;
  try {
    ran.emplace(run_sweep(spec, dir, threads, &g_interrupted, here));
  } catch (...) {
    if (g_ranks > 1 && !handed_out) cli::mpi_sweep_release(g_ranks);
    throw;
  }
  const SweepOutcome& outcome = *ran;
  const json summary = write_sweep_outputs(spec, outcome, dir);
  std::size_t failed = 0;
  for (const json& r : outcome.records) failed += r.contains("error");
  if (json_output) {
    std::cout << summary.dump(2) << "\n";
  } else {
    std::cout << "wrote " << dir << "/cases.jsonl, cases.csv, summary.json, index.html, plots/ ("
              << outcome.records.size() << " of " << outcome.planned << " cases; " << outcome.reused
              << " from an earlier run, " << outcome.run_now << " now"
              << (failed ? "; " + std::to_string(failed) + " with an input error, see cases.csv"
                         : std::string())
              << ")\n";
  }
  return outcome.interrupted ? 130 : 0;
}

Command add_sweep(CLI::App& app) {
  struct Options {
    std::string sweep, dir = "sweep-results";
    int threads = 0;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = app.add_subcommand(
      "sweep", "a design study: evaluate or optimize every case of a base problem's axes");
  c->add_option("sweep", o->sweep, "the sweep file (JSON)")->required();
  c->add_option("--out", o->dir, "the results folder (default sweep-results); rerun to resume")
      ->check(kPathToWrite);
  c->add_option("--threads", o->threads, "threads per case (0, the default: every core)")
      ->check(within(0, 1024, " (0: every core)"));
  c->add_flag("--json", o->json, "print summary.json on standard output");
  add_limit_options(c);
  return {c, [o] { return run_sweep_command(o->sweep, o->dir, o->threads, o->json); }};
}

Command add_report(CLI::App& app) {
  struct Options {
    std::string input, out;
    int threads = 0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c =
      app.add_subcommand("report", "an HTML study report from a saved `optimize --json` result");
  c->add_option("result", o->input, "the result file (JSON)")->required();
  c->add_option("--out", o->out, "the HTML file (default: standard output)")->check(kPathToWrite);
  c->add_option("--threads", o->threads, "threads (0, the default: every core)")
      ->check(within(0, 1024, " (0: every core)"));
  add_limit_options(c);
  return {c, [o] { return run_report(o->input, o->out, o->threads); }};
}

}  // namespace

// "; --treads: did you mean --threads?" for each option of `args` that the command
// (app's first subcommand) does not know but has one near it.
std::string option_hints(const CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> known;
  const CLI::App* command = app.get_subcommands().empty() ? &app : app.get_subcommands()[0];
  for (const CLI::Option* option : command->get_options())
    for (const std::string& n : option->get_lnames()) known.push_back("--" + n);
  std::string hint;
  for (const std::string& a : args) {
    const std::string flag = a.substr(0, a.find('='));
    if (flag.rfind("--", 0) != 0 || std::find(known.begin(), known.end(), flag) != known.end())
      continue;
    const std::string near = closest_name(flag, known);
    if (!near.empty()) hint += "; " + flag + ": did you mean " + near + "?";
  }
  return hint;
}

int run(int argc, char** argv);

int main(int argc, char** argv) {
  stplace::cli::mpi_start(argc, argv, g_rank, g_ranks);
  const int status = run(argc, argv);
  stplace::cli::mpi_stop();
  return status;
}

int run(int argc, char** argv) {
  CLI::App app{"stplace: where to point the star trackers of an Earth-observation satellite"};
  app.set_version_flag("--version", std::string("stplace ") + stplace::version());
  app.require_subcommand(1);
  const std::vector<Command> commands = {add_check(app),    add_evaluate(app), add_timeline(app),
                                         add_map(app),      add_draw(app),     add_view(app),
                                         add_optimize(app), add_bench(app),    add_report(app),
                                         add_sweep(app),    add_intervals(app)};
  // Options given before the subcommand (`stplace --threads 1 evaluate f`) are its
  // options: the subcommand moves to the front. A misspelt subcommand gets a suggestion.
  std::vector<std::string> args(argv + 1, argv + argc);
  std::vector<std::string> names = kCommands;
  names.push_back("optimise");
  const auto sub = std::find_if(args.begin(), args.end(), [&](const std::string& a) {
    return std::find(names.begin(), names.end(), a) != names.end();
  });
  if (sub != args.end()) {
    std::rotate(args.begin(), sub, sub + 1);
  } else {
    for (const std::string& a : args) {
      if (a.empty() || a[0] == '-' || std::isdigit(static_cast<unsigned char>(a[0]))) continue;
      const std::string near = closest_name(a, kCommands);
      if (g_rank > 0) return kExitInput;  // under mpirun, rank 0 says it
      std::cerr << "stplace: error: unknown command \"" << a << "\""
                << (near.empty() ? "" : "; did you mean " + near + "?") << " (commands: check, "
                << "evaluate, timeline, intervals, map, draw, view, optimize, bench, report, "
                   "sweep; --help "
                   "for more)\n";
      return kExitInput;
    }
  }
  std::vector<char*> reordered = {argv[0]};
  for (std::string& a : args) reordered.push_back(a.data());
  try {
    app.parse(static_cast<int>(reordered.size()), reordered.data());
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    if (g_rank == 0) {  // an option the command does not know: the nearest one it does
      const std::string hint = option_hints(app, args);
      std::cerr << "stplace: error: " << e.what() << hint << " (--help for the options)\n";
    }
    return kExitInput;
  } catch (const CLI::ParseError& e) {
    if (g_rank == 0) app.exit(e);  // under mpirun, once
    return kExitInput;
  }
  try {
    for (const Command& c : commands) {
      if (!*c.app) continue;
      // Under mpirun a sweep spreads its cases over the ranks, evaluate and optimize
      // --mpi-replications their replications; any other command runs on rank 0 alone.
      if (g_ranks > 1 && g_rank > 0 && c.app->get_name() != "sweep" &&
          c.app->get_name() != "evaluate" && c.app->get_name() != "optimize")
        return 0;
      return c.run();
    }
  } catch (const stplace::InputError& e) {
    // Under mpirun every rank reads the same input and meets the same error: rank 0 says it.
    if (g_rank == 0) std::cerr << "stplace: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    // A failure may be one rank's own: each says it, with its rank when there are several.
    std::cerr << "stplace: failure"
              << (g_ranks > 1 ? " (rank " + std::to_string(g_rank) + ")" : std::string()) << ": "
              << e.what() << "\n";
    return kExitFailure;
  }
  return kExitFailure;
}
