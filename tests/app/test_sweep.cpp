// stplace sweep (sweep.hpp): the cases of a factorial and of a Latin hypercube, bad
// sweep files, cases whose values are invalid, and resuming after a kill.
#include "stplace/app/sweep.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "source_path.hpp"
#include "stplace/core/error.hpp"
#include "stplace/problem/files.hpp"

namespace stplace {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string kProblems = stplace::testing::source_path("problems");

json sweep(json axes, json extra = json::object()) {
  json d = {{"problem", "sso500_imager.json"}, {"axes", std::move(axes)}};
  for (auto it = extra.begin(); it != extra.end(); ++it) d[it.key()] = it.value();
  return d;
}

std::string error_of(const json& d) {
  try {
    load_sweep(d, kProblems);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Sweep, FactorialCasesVaryTheLastAxisFastest) {
  const SweepSpec s = load_sweep(
      sweep(json::array({{{"key", "orbit.ltan_h"}, {"values", {6, 12}}},
                         {{"name", "sun"},
                          {"keys", {"trackers.0.sun_margin_deg", "trackers.1.sun_margin_deg"}},
                          {"values", {40, 50, 60}}}}),
            {{"set", {{"simulation.replications", 2}}}}),
      kProblems);
  const std::vector<SweepCase> cases = sweep_cases(s);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_EQ(cases[1].values[0], 6);
  EXPECT_EQ(cases[1].values[1], 50);
  EXPECT_EQ(cases[3].values[0], 12);
  EXPECT_EQ(cases[3].values[1], 40);
  EXPECT_EQ(
      cases[5].overrides,
      (std::vector<std::string>{"simulation.replications=2", "orbit.ltan_h=12",
                                "trackers.0.sun_margin_deg=60", "trackers.1.sun_margin_deg=60"}));
}

TEST(Sweep, LatinHypercubeHasOneSampleInEveryStratumOfEveryAxis) {
  const json axes = json::array({{{"key", "orbit.ltan_h"}, {"range", {6, 12}}},
                                 {{"key", "trackers.0.fov_deg"}, {"range", {10, 30}}}});
  const SweepSpec s = load_sweep(
      sweep(axes, {{"design", {{"latin_hypercube", {{"samples", 12}, {"seed", 5}}}}}}), kProblems);
  const std::vector<SweepCase> cases = sweep_cases(s);
  ASSERT_EQ(cases.size(), 12u);
  for (std::size_t a = 0; a < 2; ++a) {
    const double lo = a == 0 ? 6 : 10, hi = a == 0 ? 12 : 30;
    std::set<int> strata;
    for (const SweepCase& c : cases) {
      const double u = (c.values[a].get<double>() - lo) / (hi - lo);
      ASSERT_GE(u, 0.0);
      ASSERT_LT(u, 1.0);
      strata.insert(static_cast<int>(u * 12));
    }
    EXPECT_EQ(strata.size(), 12u) << "axis " << a;  // each of the 12 strata exactly once
  }
  // The seed decides the design: the same seed the same cases, another seed others.
  EXPECT_EQ(sweep_cases(s)[4].values, cases[4].values);
  SweepSpec other = s;
  other.seed = 6;
  EXPECT_NE(sweep_cases(other)[4].values, cases[4].values);
}

TEST(Sweep, BadSweepFilesNameTheKey) {
  EXPECT_NE(error_of({{"problem", "sso500_imager.json"}}).find("axes"), std::string::npos);
  EXPECT_NE(error_of(sweep(json::array())).find("axes: expected a non-empty list"),
            std::string::npos);
  EXPECT_NE(error_of(sweep(json::array({{{"values", {1}}}}))).find("axes.0.key: missing"),
            std::string::npos);
  EXPECT_NE(error_of(sweep(json::array({{{"key", "orbit.ltan_h"}, {"range", {6, 12}}}})))
                .find("axes.0.range: a factorial design takes listed values"),
            std::string::npos);
  EXPECT_NE(error_of(sweep(json::array({{{"key", "orbit.ltan_h"}, {"range", {12, 6}}}}),
                           {{"design", {{"latin_hypercube", {{"samples", 3}}}}}}))
                .find("low < high"),
            std::string::npos);
  EXPECT_NE(error_of(sweep(json::array({{{"key", "orbit.ltan_h"}, {"values", {6}}}}),
                           {{"run", "optimise_it"}}))
                .find("run"),
            std::string::npos);
  EXPECT_NE(error_of(sweep(json::array({{{"key", "orbit.no_such_key"}, {"values", {6}}}})))
                .find("orbit.no_such_key"),
            std::string::npos);
  // One key on two axes: the later one overwrote the earlier in every case.
  EXPECT_NE(
      error_of(sweep(json::array({{{"key", "orbit.ltan_h"}, {"values", {6, 9}}},
                                  {{"name", "again"}, {"key", "orbit.ltan_h"}, {"values", {12}}}})))
          .find("axes.1: sets orbit.ltan_h, which axes.0 sets too"),
      std::string::npos);
  // A Latin hypercube over a range no double spans sampled NaN (written null: the key gone).
  const json lhs = {{"design", {{"latin_hypercube", {{"samples", 3}}}}}};
  EXPECT_NE(
      error_of(sweep(json::array({{{"key", "orbit.ltan_h"}, {"range", {-1e308, 1e308}}}}), lhs))
          .find("axes.0.range: the range [-1e+308,1e+308] is wider than a double holds"),
      std::string::npos)
      << error_of(sweep(json::array({{{"key", "orbit.ltan_h"}, {"range", {-1e308, 1e308}}}}), lhs));
  EXPECT_NE(
      error_of(sweep(json::array(
                         {{{"key", "simulation.seed"}, {"range", {0, 1e30}}, {"integer", true}}}),
                     lhs))
          .find("within +-2^53"),
      std::string::npos);
  // A study too large for memory is refused before it runs, saying how large.
  InputLimits small;
  small.max_memory_bytes = 1e6;
  try {
    load_sweep(sweep(json::array({{{"key", "orbit.ltan_h"}, {"range", {6, 12}}}}),
                     {{"design", {{"latin_hypercube", {{"samples", 1000}}}}}}),
               kProblems, small);
    ADD_FAILURE() << "a sweep of 1000 cases passed a 1 MB limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the sweep's 1000 cases would hold about 0.01 GiB of "
                                         "records in memory"),
              std::string::npos)
        << e.what();
  }
  json missing = sweep(json::array({{{"key", "orbit.ltan_h"}, {"values", {6}}}}));
  missing["problem"] = "no_such_problem.json";
  EXPECT_NE(error_of(missing).find("problem"), std::string::npos);
}

TEST(Sweep, AnInvalidCaseIsRecordedNotFatal) {
  const SweepSpec s = load_sweep(
      sweep(json::array({{{"key", "orbit.ltan_h"}, {"values", {10.5, 30}}}}),
            {{"set", {{"simulation.replications", 1}, {"simulation.duration_s", 6000}}}}),
      kProblems);
  const std::vector<SweepCase> cases = sweep_cases(s);
  const json good = run_sweep_case(s, cases[0], 1), bad = run_sweep_case(s, cases[1], 1);
  EXPECT_TRUE(good.contains("measures"));
  EXPECT_EQ(good["measures"]["objective"].get<double>() > 0, true);
  EXPECT_EQ(good["problem_sha256"].get<std::string>().size(), 64u);
  ASSERT_TRUE(bad.contains("error"));
  EXPECT_NE(bad["error"].get<std::string>().find("orbit.ltan_h"), std::string::npos);
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Sweep, ResumesAfterACutLineToTheSameFiles) {
  const SweepSpec s = load_sweep(
      sweep(json::array({{{"key", "orbit.ltan_h"}, {"values", {6, 9, 12}}},
                         {{"key", "trackers.0.fov_deg"}, {"values", {16, 24}}}}),
            {{"set", {{"simulation.replications", 2}, {"simulation.duration_s", 12000}}}}),
      kProblems);
  const fs::path base = fs::temp_directory_path() / "stplace_test_sweep";
  fs::remove_all(base);
  const std::string whole = (base / "whole").string(), cut = (base / "cut").string();
  const SweepOutcome all = run_sweep(s, whole, 2, nullptr);
  write_sweep_outputs(s, all, whole);
  EXPECT_EQ(all.run_now, 6u);
  EXPECT_FALSE(all.interrupted);
  // Stopped after nothing: the stop flag is honoured and nothing is lost.
  std::atomic<bool> stop{true};
  const SweepOutcome none = run_sweep(s, cut, 2, &stop);
  EXPECT_TRUE(none.interrupted);
  EXPECT_EQ(none.run_now, 0u);
  // Two cases finished and a third cut mid-line, in another order than the sweep's.
  const std::string journal = read(fs::path(whole) / "cases.jsonl");
  std::vector<std::string> lines;
  std::istringstream in(journal);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::ofstream(fs::path(cut) / "cases.jsonl", std::ios::binary)
      << lines[4] << "\n"
      << lines[1] << "\n"
      << lines[2].substr(0, lines[2].size() / 2);
  const SweepOutcome resumed = run_sweep(s, cut, 2, nullptr);
  EXPECT_EQ(resumed.reused, 2u);
  EXPECT_EQ(resumed.run_now, 4u);
  write_sweep_outputs(s, resumed, cut);
  for (const char* f : {"cases.jsonl", "cases.csv", "summary.json", "index.html"})
    EXPECT_EQ(read(fs::path(whole) / f), read(fs::path(cut) / f)) << f;
  // A journal of another sweep is refused.
  SweepSpec other = s;
  other.axes[0].values = {7, 9, 12};
  EXPECT_THROW(run_sweep(other, cut, 2, nullptr), InputError);
  // The same sweep with an axis renamed: its records' values name the old axis, which the
  // sweep's files then read as missing from a const JSON (a crash before). Refused, saying
  // why; so is a record without values.
  SweepSpec renamed = s;
  renamed.axes[0].name = "ltan";
  try {
    run_sweep(renamed, cut, 2, nullptr);
    ADD_FAILURE() << "a journal of the axis' old name was reused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("its values name no axis \"ltan\" (an axis renamed?)"),
              std::string::npos)
        << e.what();
  }
  json record = json::parse(lines[0]);
  record.erase("values");
  const std::string edited = (base / "edited").string();
  fs::create_directories(edited);
  std::ofstream(fs::path(edited) / "cases.jsonl", std::ios::binary) << record.dump() << "\n";
  try {
    run_sweep(s, edited, 2, nullptr);
    ADD_FAILURE() << "a record without values was reused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 1 is not a case of this sweep (it has no "
                                         "\"values\")"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(base);
}

// The sweep's files read as the problem is written (issue 35, item 7): the measures in
// the documented order with the heads in the problem's order (ST2 listed first here), the
// index table with the outages and requirements_met, each line of a two-axis plot named
// with its axis.
TEST(Sweep, FilesFollowTheProblemsOrderAndTheIndexShowsOutagesAndRequirements) {
  json d = sweep(json::array({{{"key", "orbit.ltan_h"}, {"values", {9, 10.5}}},
                              {{"key", "trackers.0.fov_deg"}, {"values", {16, 24}}}}),
                 {{"set",
                   {{"simulation.replications", 1},
                    {"simulation.duration_s", 6000},
                    {"trackers.0.name", "ST9"},
                    {"constraints.min_t_rel", 0.5}}}});
  const SweepSpec s = load_sweep(d, kProblems);
  const fs::path dir = fs::temp_directory_path() / "stplace_test_sweep_order";
  fs::remove_all(dir);
  const SweepOutcome o = run_sweep(s, dir.string(), 2, nullptr);
  const json summary = write_sweep_outputs(s, o, dir.string());
  const std::string csv = read(dir / "cases.csv");
  // The base problem's first head is ST1 (the set renames it ST9 in every case but the
  // file order is the base file's): the measures in the documented order.
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "case,orbit.ltan_h,trackers.0.fov_deg,objective,t_rel_ST9,t_rel_ST2,t_rel_ST3,"
            "at_least_1,at_least_2,at_least_3,longest_outage_1_s,longest_outage_2_s,"
            "longest_outage_3_s,requirements_met,ST9_az_deg,ST9_el_deg,ST2_az_deg,ST2_el_deg,"
            "ST3_az_deg,ST3_el_deg,problem_sha256,error");
  const std::string index = read(dir / "index.html");
  for (const char* part : {"<th>longest_outage_2_s</th>", "<th>requirements_met</th>",
                           "<td>yes</td>", "trackers.0.fov_deg = 16", "orbit.ltan_h = 10.5"})
    EXPECT_NE(index.find(part), std::string::npos) << part;
  fs::remove_all(dir);
}

TEST(Sweep, TheShippedTestHypercubeRunsEveryCase) {
  const std::string dir = stplace::testing::source_path("tests/data/sweeps");
  std::ifstream in(dir + "/lhs_evaluate.json");
  const SweepSpec s = load_sweep(json::parse(in), dir);
  const fs::path out = fs::temp_directory_path() / "stplace_test_sweep_lhs";
  fs::remove_all(out);
  const SweepOutcome o = run_sweep(s, out.string(), 2, nullptr);
  write_sweep_outputs(s, o, out.string());
  ASSERT_EQ(o.records.size(), 7u);
  for (const json& r : o.records) {
    EXPECT_TRUE(r.contains("measures")) << r.dump();
    EXPECT_TRUE(r["values"]["simulation.seed"].is_number_integer());
  }
  // A hypercube has no grid: line charts only, every one a valid SVG file.
  EXPECT_FALSE(fs::exists(out / "plots" / "objective_grid.svg"));
  EXPECT_TRUE(fs::exists(out / "plots" / "objective_vs_altitude_km.svg"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace stplace

namespace stplace {
namespace {

// What run_sweep says when it refuses (InputError), "" when it runs.
std::string refusal(const SweepSpec& s, const std::string& dir) {
  try {
    run_sweep(s, dir, 2, nullptr);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A study resumed into a folder must be the same study: the base problem's text, `run`,
// the optimize budget and the contents of a file a case read are part of it. Before,
// records whose overrides matched were reused whatever changed, and summary.json said
// "complete".
TEST(Sweep, AResumeOfAChangedStudyIsRefusedSayingWhat) {
  const fs::path base = fs::temp_directory_path() / "stplace_test_sweep_stale";
  fs::remove_all(base);
  fs::create_directories(base / "meshes");
  fs::copy_file(fs::path(kProblems) / "smallsat_structure.json", base / "structure.json");
  fs::copy_file(fs::path(kProblems) / "meshes" / "smallsat_bus.off",
                base / "meshes" / "smallsat_bus.off");
  const json set = {{"simulation.replications", 1}, {"simulation.duration_s", 6000}};
  json d = {{"problem", "structure.json"},
            {"set", set},
            {"axes", json::array({{{"key", "orbit.ltan_h"}, {"values", {9, 12}}}})}};
  const std::string dir = (base / "out").string();
  const SweepOutcome first = run_sweep(load_sweep(d, base.string()), dir, 2, nullptr);
  ASSERT_EQ(first.run_now, 2u);
  ASSERT_FALSE(first.records[0].contains("error")) << first.records[0].dump();
  EXPECT_EQ(first.records[0]["input_files"].size(), 1u);
  EXPECT_EQ(run_sweep(load_sweep(d, base.string()), dir, 2, nullptr).reused, 2u);

  const std::string another = "it was run from another study";
  json optimize = d;
  optimize["run"] = "optimize";
  EXPECT_NE(refusal(load_sweep(optimize, base.string()), dir).find(another), std::string::npos);
  optimize["optimize"] = {{"max_evals", 7}};
  EXPECT_NE(refusal(load_sweep(optimize, base.string()), dir).find(another), std::string::npos);
  {
    std::ofstream(base / "structure.json", std::ios::app) << "\n";  // the same problem, edited
    EXPECT_NE(refusal(load_sweep(d, base.string()), dir).find(another), std::string::npos);
    fs::copy_file(fs::path(kProblems) / "smallsat_structure.json", base / "structure.json",
                  fs::copy_options::overwrite_existing);
  }
  std::ofstream(base / "meshes" / "smallsat_bus.off", std::ios::app) << "# edited\n";
  const std::string changed = refusal(load_sweep(d, base.string()), dir);
  EXPECT_NE(changed.find("smallsat_bus.off, which it read, has changed since (its SHA-256 "
                         "differs)"),
            std::string::npos)
      << changed;
  fs::remove_all(base);
}

// Two runs into one folder, an --out that is a file, and a journal on a full disk.
TEST(Sweep, AFolderInUseAFileAndAFullDiskAreSaidNotLost) {
  const SweepSpec s = load_sweep(
      sweep(json::array({{{"key", "name"}, {"values", {"a, b", "say \"hi\""}}}}),
            {{"set", {{"simulation.replications", 1}, {"simulation.duration_s", 6000}}}}),
      kProblems);
  const fs::path base = fs::temp_directory_path() / "stplace_test_sweep_folder";
  fs::remove_all(base);
  const std::string dir = (base / "out").string();
  fs::create_directories(dir);
  {
    const FolderLock other(dir);  // another sweep under way
    EXPECT_NE(refusal(s, dir).find("another stplace run is writing into this folder"),
              std::string::npos)
        << refusal(s, dir);
  }
  const SweepOutcome o = run_sweep(s, dir, 2, nullptr);
  write_sweep_outputs(s, o, dir);
  // RFC 4180: a value with a comma or a quote is quoted, its quotes doubled.
  const std::string csv = read(fs::path(dir) / "cases.csv");
  EXPECT_NE(csv.find("\n0,\"a, b\","), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n1,\"say \"\"hi\"\"\","), std::string::npos) << csv;
  std::ofstream(base / "a_file") << "x";
  EXPECT_NE(refusal(s, (base / "a_file").string()).find("is a file, not a folder"),
            std::string::npos);
  EXPECT_NE(refusal(s, "").find("--out: is empty"), std::string::npos);
  // A full disk: the write fails, is said with the file and the system's reason.
  LineJournal full("/dev/full", false);
  try {
    full.write_line(std::string(100000, 'x'));
    ADD_FAILURE() << "a write to /dev/full succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write to /dev/full: No space left on device"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(base);
}

}  // namespace
}  // namespace stplace
