// stplace: the command line, a thin layer over the library.
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "stplace/error.hpp"
#include "stplace/overrides.hpp"
#include "stplace/problem.hpp"
#include "stplace/report.hpp"
#include "stplace/simulation.hpp"
#include "stplace/study.hpp"
#include "stplace/version.hpp"

#include <unistd.h>

namespace {

using nlohmann::json;
using namespace stplace;

constexpr int kExitInput = 2;
constexpr int kExitFailure = 1;

struct CommonOptions {
  std::string problem_path;
  bool json_output = false;
  std::string out_path;
  std::vector<std::string> overrides;
  int threads = 0;
};

void add_common(CLI::App* command, CommonOptions& o) {
  command->add_option("problem", o.problem_path, "problem file (JSON)")->required();
  command->add_flag("--json", o.json_output, "machine-readable result on standard output");
  command->add_option("--out", o.out_path, "write the result to this file instead");
  command
      ->add_option("--set", o.overrides,
                   "override one key: key.path=VALUE (VALUE is JSON; repeatable)")
      ->take_all()
      ->allow_extra_args(false);
  command
      ->add_option("--threads", o.threads, "threads (default: every core; same result for any N)")
      ->check(CLI::Range(0, 1024));
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot read the file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Loaded {
  Problem problem;
  Provenance provenance;
};

Loaded load(const CommonOptions& o) {
  Loaded l;
  const std::string text = read_file(o.problem_path);
  json document = parse_json_text(text, o.problem_path);
  for (const std::string& assignment : o.overrides) apply_override(document, assignment);
  l.problem = load_problem(document);
  l.provenance = {o.problem_path, sha256_hex(text), o.overrides};
  return l;
}

// Writes to --out atomically (a temporary file renamed into place), else to stdout.
void emit(const CommonOptions& o, const std::string& text) {
  if (o.out_path.empty()) {
    std::cout << text;
    std::cout.flush();
    return;
  }
  const std::string temporary = o.out_path + ".partial";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary + ": " + std::strerror(errno));
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + temporary);
  }
  std::filesystem::rename(temporary, o.out_path);
}

int run_check(const CommonOptions& o, bool resolved) {
  const Loaded l = load(o);
  const OrbitSummary summary = summarize_orbit(l.problem.flight);
  if (o.json_output) {
    json j = orbit_summary_json(summary);
    j["valid"] = true;
    if (resolved) j["resolved"] = resolved_json(l.problem);
    j["provenance"] = provenance_json(l.provenance, l.problem);
    emit(o, j.dump(2) + "\n");
  } else {
    std::string text =
        "valid problem file: " + o.problem_path + "\n\n" + orbit_summary_text(l.problem, summary);
    if (resolved) text += "\nresolved problem:\n" + resolved_json(l.problem).dump(2) + "\n";
    emit(o, text);
  }
  return 0;
}

int run_evaluate(const CommonOptions& o) {
  const Loaded l = load(o);
  const Evaluation ev = evaluate_placement(l.problem.flight, l.problem.tracker_list(),
                                           l.problem.objective, o.threads);
  if (o.json_output) {
    json j = evaluation_json(l.problem, ev);
    j["provenance"] = provenance_json(l.provenance, l.problem);
    emit(o, j.dump(2) + "\n");
  } else {
    emit(o, evaluation_text(l.problem, ev));
  }
  return 0;
}

// One CSV line -> JSON values (numbers where they parse, strings otherwise).
json csv_row(const std::string& line) {
  json row = json::array();
  std::stringstream cells(line);
  std::string cell;
  while (std::getline(cells, cell, ',')) {
    char* end = nullptr;
    const double x = std::strtod(cell.c_str(), &end);
    if (!cell.empty() && end == cell.c_str() + cell.size())
      row.push_back(x);
    else
      row.push_back(cell);
  }
  return row;
}

int run_timeline(const CommonOptions& o) {
  const Loaded l = load(o);
  std::ostringstream csv;
  write_timeline_csv(csv, l.problem);
  if (!o.json_output) {
    emit(o, csv.str());
    return 0;
  }
  std::istringstream lines(csv.str());
  std::string line;
  std::getline(lines, line);
  json j;
  j["columns"] = csv_row(line);
  j["rows"] = json::array();
  while (std::getline(lines, line)) j["rows"].push_back(csv_row(line));
  j["provenance"] = provenance_json(l.provenance, l.problem);
  emit(o, j.dump() + "\n");
  return 0;
}

// Ctrl-C asks the search to stop and still write its best placement; a second
// Ctrl-C ends the process at once.
std::atomic<bool> g_interrupted{false};

extern "C" void on_interrupt(int) {
  if (g_interrupted.exchange(true)) _exit(130);
}

struct OptimizeOptions {
  std::string algorithm, history_path, save_problem_path;
  long long max_evals = 0, seed = -1, starts = 0;
};

int run_optimize(CommonOptions o, const OptimizeOptions& opt) {
  // The command-line settings are overrides of the file's optimizer block, validated and recorded.
  if (!opt.algorithm.empty())
    o.overrides.push_back("optimizer.algorithm=\"" + opt.algorithm + "\"");
  if (opt.max_evals > 0)
    o.overrides.push_back("optimizer.max_evals=" + std::to_string(opt.max_evals));
  if (opt.starts > 0) o.overrides.push_back("optimizer.starts=" + std::to_string(opt.starts));
  if (opt.seed >= 0) o.overrides.push_back("optimizer.seed=" + std::to_string(opt.seed));
  const Loaded l = load(o);

  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);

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
  const StudyResult study = optimise_placement(l.problem, o.threads, &g_interrupted, progress);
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
    emit(to_file, resolved_json(study.best_problem).dump(2) + "\n");
  }
  if (o.json_output) {
    json j = study_json(study);
    j["provenance"] = provenance_json(l.provenance, l.problem);
    emit(o, j.dump(2) + "\n");
  } else {
    emit(o, study_text(study));
  }
  return study.search.interrupted ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stplace: where to point the star trackers of an Earth-observation satellite"};
  app.set_version_flag("--version", std::string("stplace ") + stplace::version());
  app.require_subcommand(1);

  CommonOptions check_options, evaluate_options, timeline_options;
  bool resolved = false;
  CLI::App* check =
      app.add_subcommand("check", "validate a problem file and print the derived orbit");
  add_common(check, check_options);
  check->add_flag("--resolved", resolved, "also print the problem with every default filled in");
  CLI::App* evaluate = app.add_subcommand(
      "evaluate", "T_rel and joint measures of the placement written in the file");
  add_common(evaluate, evaluate_options);
  CLI::App* timeline =
      app.add_subcommand("timeline", "one CSV row per step of the first replication");
  add_common(timeline, timeline_options);
  CommonOptions optimize_options;
  OptimizeOptions optimize_extra;
  CLI::App* optimize = app.add_subcommand(
      "optimize", "search the free trackers' az/el and print the best placement");
  add_common(optimize, optimize_options);
  optimize->add_option("--algorithm", optimize_extra.algorithm,
                       "NLopt algorithm (overrides the file)");
  optimize
      ->add_option("--max-evals", optimize_extra.max_evals,
                   "evaluation budget (overrides the file)")
      ->check(CLI::PositiveNumber);
  optimize->add_option("--starts", optimize_extra.starts, "local runs (overrides the file)")
      ->check(CLI::PositiveNumber);
  optimize->add_option("--seed", optimize_extra.seed, "optimiser seed (overrides the file)")
      ->check(CLI::NonNegativeNumber);
  optimize->add_option("--history", optimize_extra.history_path,
                       "write every evaluation (x, objective, feasible) as CSV");
  optimize->add_option("--save-problem", optimize_extra.save_problem_path,
                       "write the problem with the best placement, ready for evaluate");

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitInput;
  }

  try {
    if (*check) return run_check(check_options, resolved);
    if (*evaluate) return run_evaluate(evaluate_options);
    if (*timeline) return run_timeline(timeline_options);
    if (*optimize) return run_optimize(optimize_options, optimize_extra);
  } catch (const stplace::InputError& e) {
    std::cerr << "stplace: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "stplace: failure: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitFailure;
}
