// stplace: the command line, a thin layer over the library.
#include <cerrno>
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
#include "stplace/version.hpp"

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
  } catch (const stplace::InputError& e) {
    std::cerr << "stplace: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "stplace: failure: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitFailure;
}
