// End to end: the stplace binary on the shipped problems and on bad files.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "source_path.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/problem/files.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Outcome {
  int code;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("stplace_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// Runs the binary with `args` (already shell-quoted where needed), with `environment`
// ("NAME=value ...") added to its environment.
Outcome run(const std::string& args, const std::string& environment = "") {
  const fs::path out = scratch() / "out.txt", err = scratch() / "err.txt";
  const std::string command = "env " + environment + " " + std::string(STPLACE_BINARY) + " " +
                              args + " >" + out.string() + " 2>" + err.string() + " </dev/null";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

std::string problem(const std::string& name) {
  return stplace::testing::source_path("problems/" + name);
}

std::vector<fs::path> shipped_problems() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(stplace::testing::source_path("problems")))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(Cli, EvaluateEveryShippedProblem) {
  const auto files = shipped_problems();
  ASSERT_GE(files.size(), 5u);
  for (const fs::path& file : files) {
    const Outcome r = run("evaluate --json " + file.string());
    ASSERT_EQ(r.code, 0) << file << "\n" << r.err;
    const json j = json::parse(r.out);
    EXPECT_GT(j["steps"].get<int>(), 0);
    for (const json& t : j["trackers"]) {
      const double sky = t["t_rel"], sun = t["sun_blinded"], earth = t["earth_blocked"];
      EXPECT_GE(sky, 0.0);
      EXPECT_LE(sky, 1.0);
      // Sky, Sun and Earth partition the steps up to the overlap "both"; with the Moon
      // the causes together cover at least every blind step.
      if (t.contains("moon_blinded"))
        EXPECT_GE(sky + sun + earth + t["moon_blinded"].get<double>(), 1.0 - 1e-12) << file;
      else
        EXPECT_NEAR(sky + sun + earth - t["sun_and_earth"].get<double>(), 1.0, 1e-12) << file;
    }
    const auto& at_least = j["joint"]["at_least"];
    for (std::size_t m = 1; m < at_least.size(); ++m)
      EXPECT_LE(at_least[m].get<double>(), at_least[m - 1].get<double>());
    EXPECT_EQ(j["provenance"]["input_sha256"], stplace::sha256_hex(slurp(file)));
  }
}

TEST(Cli, CheckReproducesTheInterfaceExample) {
  // docs/problem-files.md: the values `check --json` prints for the example problem.
  const Outcome r = run("check --json " + problem("sso500_imager.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["a_km"].get<double>(), 6878.137, 1e-6);
  EXPECT_EQ(j["e"].get<double>(), 0.0);
  EXPECT_NEAR(j["inclination_deg"].get<double>(), 97.4018, 1e-4);
  EXPECT_NEAR(j["raan_deg"].get<double>(), 337.856, 1e-3);
  EXPECT_NEAR(j["period_s"].get<double>(), 5676.978, 1e-3);
  EXPECT_NEAR(j["raan_rate_deg_per_day"].get<double>(), 0.985647, 1e-6);
  EXPECT_NEAR(j["argp_rate_deg_per_day"].get<double>(), -3.508, 1e-3);
  EXPECT_TRUE(j["sun_synchronous"].get<bool>());
  EXPECT_NEAR(j["beta_angle_deg"].get<double>(), -22.32, 0.01);
  EXPECT_NEAR(j["eclipse_fraction"].get<double>(), 0.368, 0.0005);
  // And the closed form at that beta, within 0.002 (how the acceptance checks judge it).
  const double closed = stplace::circular_eclipse_fraction(
      500e3, j["beta_angle_deg"].get<double>() * stplace::kDeg, 6378137.0);
  EXPECT_NEAR(j["eclipse_fraction"].get<double>(), closed, 0.002);
}

TEST(Cli, EclipseFractionAgainstTheClosedFormOverBeta) {
  // Circular 500 km, J2 off, the node swept so that beta takes many values.
  for (double raan : {0.0, 30.0, 60.0, 80.0, 90.0}) {
    json doc = json::parse(slurp(problem("sso500_imager.json")));
    doc["orbit"].erase("ltan_h");
    doc["orbit"]["raan_deg"] = raan;
    doc["orbit"]["inclination_deg"] = 90;
    doc["models"]["j2"] = false;
    doc["models"]["j2_mean_motion"] = false;
    const fs::path file = scratch() / "beta.json";
    std::ofstream(file) << doc.dump();
    const Outcome r = run("check --json " + file.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const json j = json::parse(r.out);
    const double closed = stplace::circular_eclipse_fraction(
        500e3, j["beta_angle_deg"].get<double>() * stplace::kDeg, 6378137.0);
    EXPECT_NEAR(j["eclipse_fraction"].get<double>(), closed, 0.002) << "raan " << raan;
  }
}

TEST(Cli, ThreadsDoNotChangeTheResult) {
  const std::string file = problem("sso500_imager.json");
  const Outcome one = run("evaluate --json --threads 1 " + file);
  const Outcome two = run("evaluate --json --threads 2 " + file);
  ASSERT_EQ(one.code, 0);
  EXPECT_EQ(one.out, two.out);  // byte for byte
}

TEST(Cli, SetOverridesAKeyLikeEditingTheFile) {
  json doc = json::parse(slurp(problem("sso500_imager.json")));
  doc["trackers"][0]["az_deg"] = -60;
  doc["simulation"]["replications"] = 4;
  const fs::path edited = scratch() / "edited.json";
  std::ofstream(edited) << doc.dump(2);
  const Outcome a = run("evaluate --json " + edited.string());
  const Outcome b =
      run("evaluate --json --set trackers.0.az_deg=-60 --set simulation.replications=4 " +
          problem("sso500_imager.json"));
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  json ja = json::parse(a.out), jb = json::parse(b.out);
  EXPECT_EQ(jb["provenance"]["overrides"].size(), 2u);
  ja.erase("provenance");
  jb.erase("provenance");
  EXPECT_EQ(ja, jb);
}

TEST(Cli, ResolvedProblemEvaluatesTheSame) {
  const Outcome c = run("check --json --resolved " + problem("sso500_imager.json"));
  ASSERT_EQ(c.code, 0) << c.err;
  const fs::path resolved = scratch() / "resolved.json";
  std::ofstream(resolved) << json::parse(c.out)["resolved"].dump(2);
  const Outcome a = run("evaluate --json " + problem("sso500_imager.json"));
  const Outcome b = run("evaluate --json " + resolved.string());
  ASSERT_EQ(b.code, 0) << b.err;
  json ja = json::parse(a.out), jb = json::parse(b.out);
  for (std::size_t t = 0; t < ja["trackers"].size(); ++t)
    EXPECT_NEAR(ja["trackers"][t]["t_rel"].get<double>(), jb["trackers"][t]["t_rel"].get<double>(),
                1e-3);
}

TEST(Cli, OutWritesTheFileAndNothingElse) {
  const fs::path out = scratch() / "result.json";
  fs::remove(out);
  const Outcome r =
      run("evaluate --json --out " + out.string() + " " + problem("nadir_only_polar.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(json::parse(slurp(out))["replications"], 2);
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

TEST(Cli, TimelineHasOneRowPerStep) {
  const Outcome r =
      run("timeline --set simulation.duration_s=3600 " + problem("sso500_imager.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(
      header.rfind("t_s,mode,eclipse,sun_x,sun_y,sun_z,r_x_km,r_y_km,r_z_km,off_nadir_deg", 0), 0u);
  EXPECT_NE(header.find("ST1_sky"), std::string::npos);
  EXPECT_NE(header.find("ST3_sky"), std::string::npos);
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    std::stringstream cells(line);
    std::string t, mode, eclipse, sx, sy, sz, rx, ry, rz;
    std::getline(cells, t, ',');
    std::getline(cells, mode, ',');
    std::getline(cells, eclipse, ',');
    std::getline(cells, sx, ',');
    std::getline(cells, sy, ',');
    std::getline(cells, sz, ',');
    std::getline(cells, rx, ',');
    std::getline(cells, ry, ',');
    std::getline(cells, rz, ',');
    EXPECT_TRUE(mode == "imaging" || mode == "eclipse" || mode == "sun_pointing" ||
                mode == "nadir");
    EXPECT_NEAR(std::hypot(std::stod(sx), std::stod(sy), std::stod(sz)), 1.0, 1e-8);
    EXPECT_NEAR(std::hypot(std::stod(rx), std::stod(ry), std::stod(rz)), 6878.137, 1e-3);
  }
  EXPECT_EQ(rows, 360);
}

TEST(Cli, TimelineAgreesWithEvaluate) {
  // Summing the timeline's sky column gives evaluate's replication-0 T_rel.
  const std::string file = problem("nadir_only_polar.json");
  const Outcome t = run("timeline " + file);
  const Outcome e = run("evaluate --json --set simulation.replications=1 " + file);
  ASSERT_EQ(t.code, 0);
  std::istringstream lines(t.out);
  std::string line;
  std::getline(lines, line);
  long rows = 0, sky = 0;
  while (std::getline(lines, line)) {
    ++rows;
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) cells.push_back(c);
    sky += std::stoi(cells[12]);  // ZEN_sky
  }
  EXPECT_DOUBLE_EQ(double(sky) / double(rows),
                   json::parse(e.out)["trackers"][0]["t_rel"].get<double>());
}

// Yaw steering from the command line (docs/model.md 19): the timeline's yaw_deg, check's
// largest yaw of the first orbit (the closed form at the node of a 786 km SSO: 3.9213
// deg), and the fast evaluation equal to the reference one.
TEST(Cli, YawSteeringIsInTheTimelineCheckAndEvaluate) {
  const std::string file =
      problem("sso500_imager.json") +
      " --set attitude.yaw_steering=true --set orbit.perigee_altitude_km=786 --set "
      "orbit.apogee_altitude_km=786 "
      "--set simulation.replications=2 --set simulation.duration_s=21600";
  const Outcome t = run("timeline " + file);
  ASSERT_EQ(t.code, 0) << t.err;
  const std::string header = t.out.substr(0, t.out.find('\n'));
  EXPECT_NE(header.find(",roll_deg,yaw_deg,"), std::string::npos) << header;
  EXPECT_EQ(run("timeline " + problem("sso500_imager.json")).out.find("yaw_deg"),
            std::string::npos);
  const Outcome c = run("check --json " + file);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NEAR(json::parse(c.out)["largest_yaw_deg"].get<double>(), 3.9213, 2e-4);
  EXPECT_NE(run("check " + file).out.find("yaw steering  largest yaw 3.92"), std::string::npos);
  json fast = json::parse(run("evaluate --json " + file).out),
       reference = json::parse(run("evaluate --json --reference " + file).out);
  for (std::size_t i = 0; i < fast["trackers"].size(); ++i)
    EXPECT_EQ(fast["trackers"][i]["t_rel"], reference["trackers"][i]["t_rel"]) << i;
}

TEST(Cli, BadFilesExitTwoAndNameTheKey) {
  const fs::path dir = fs::path(STPLACE_SOURCE_DIR) / "tests/data/bad";
  std::ifstream manifest(dir / "MANIFEST.txt");
  std::string line;
  int cases = 0;
  while (std::getline(manifest, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto bar = line.find(" | ");
    const std::string file = line.substr(0, bar), expected = line.substr(bar + 3);
    for (const char* command : {"check", "evaluate", "timeline"}) {
      const Outcome r = run(std::string(command) + " " + (dir / file).string());
      EXPECT_EQ(r.code, 2) << file << ": " << r.err;
      EXPECT_NE(r.err.find(expected), std::string::npos)
          << file << "\n  stderr:   " << r.err << "  expected: " << expected;
      EXPECT_EQ(r.err.find("terminate"), std::string::npos);
      EXPECT_TRUE(r.out.empty());
    }
    ++cases;
  }
  EXPECT_GE(cases, 15);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate x.json").code, 2);
  EXPECT_EQ(run("evaluate").code, 2);
  EXPECT_EQ(run("evaluate /nonexistent/problem.json").code, 2);
  EXPECT_NE(
      run("evaluate /nonexistent/problem.json").err.find("/nonexistent/problem.json: cannot read"),
      std::string::npos);
  const Outcome bad_set =
      run("evaluate --set trackers.9.az_deg=1 " + problem("sso500_imager.json"));
  EXPECT_EQ(bad_set.code, 2);
  EXPECT_NE(bad_set.err.find("--set trackers.9.az_deg=1: trackers.9: index out of range"),
            std::string::npos)
      << bad_set.err;
  EXPECT_EQ(run("--help").code, 0);
  EXPECT_EQ(run("--version").code, 0);
  // An unknown option gets a did-you-mean, like an unknown command.
  const Outcome typo = run("evaluate --treads 2 " + problem("sso500_imager.json"));
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("--treads: did you mean --threads?"), std::string::npos) << typo.err;
  // A file to write that is the user's mistake: exit 2 with the path, not 1.
  const std::string one = " --set simulation.replications=1 " + problem("sso500_imager.json");
  const Outcome empty = run("evaluate --out \"\"" + one);
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("--out: the path is empty"), std::string::npos) << empty.err;
  const Outcome through_a_file = run("evaluate --out /etc/hostname/result.json" + one);
  EXPECT_EQ(through_a_file.code, 2);
  EXPECT_NE(through_a_file.err.find("/etc/hostname/result.json"), std::string::npos);
  const Outcome folder = run("evaluate --out " + scratch().string() + one);
  EXPECT_EQ(folder.code, 2);
  EXPECT_NE(folder.err.find("is a directory"), std::string::npos);
  const Outcome sweep_into_a_file =
      run("sweep " + stplace::testing::source_path("problems/sweeps/ltan_sun_exclusion.json") +
          " --out /etc/hostname");
  EXPECT_EQ(sweep_into_a_file.code, 2);
  EXPECT_NE(sweep_into_a_file.err.find("--out: /etc/hostname is a file, not a folder"),
            std::string::npos)
      << sweep_into_a_file.err;
}

// STPLACE_KERNELS caps the tracker kernels (CI's scalar stage, docs/ci.md): the scalar path
// prints the same bytes as the best one, and a value that names no path is refused before
// anything runs, with status 2 and the variable named.
TEST(Cli, TheKernelsCanBeChosenFromTheEnvironment) {
  const std::string args = "evaluate --json --threads 2 " + problem("sso500_datasheet.json");
  const Outcome best = run(args, "-u STPLACE_KERNELS");
  ASSERT_EQ(best.code, 0) << best.err;
  for (const char* path : {"scalar", "sse2", "avx2", "avx512"}) {
    const Outcome capped = run(args, std::string("STPLACE_KERNELS=") + path);
    ASSERT_EQ(capped.code, 0) << path << ": " << capped.err;
    EXPECT_EQ(capped.out, best.out) << path;
  }
  const Outcome bad = run(args, "STPLACE_KERNELS=avx3");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.out, "");
  EXPECT_NE(bad.err.find("STPLACE_KERNELS=\"avx3\": expected scalar, sse2, avx2 or avx512"),
            std::string::npos)
      << bad.err;
}

namespace {

std::string small_optimize_args() {
  return " --set simulation.replications=4 --set simulation.duration_s=43200 --max-evals 200 " +
         problem("sso500_imager.json");
}

}  // namespace

TEST(CliOptimize, DeterministicFeasibleAndReusable) {
  const fs::path history = scratch() / "history.csv", saved = scratch() / "best.json";
  const Outcome a = run("optimize --json --threads 1 --history " + history.string() +
                        " --save-problem " + saved.string() + small_optimize_args());
  const Outcome b = run("optimize --json --threads 2" + small_optimize_args());
  // No history cached (every replication flown again at every evaluation).
  const Outcome uncached = run("optimize --json --threads 2 --cache-mib 0" + small_optimize_args());
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  ASSERT_EQ(uncached.code, 0) << uncached.err;
  json ja = json::parse(a.out), jb = json::parse(b.out), jc = json::parse(uncached.out);
  for (json* j : {&ja, &jb, &jc}) {
    j->erase("wall_s");
    (*j)["provenance"].erase("overrides");
  }
  EXPECT_EQ(ja, jb);  // the same result, whatever the thread count
  EXPECT_EQ(ja, jc);  // and whatever the cache holds
  EXPECT_EQ(ja["evaluations"], 200);
  EXPECT_FALSE(ja["interrupted"].get<bool>());
  for (const json& c : ja["constraints"]) EXPECT_LE(c["value_deg"].get<double>(), 0.0) << c;
  EXPECT_TRUE(ja["validation"].contains("trackers"));
  // The history has one row per evaluation, and its best matches the result.
  std::istringstream rows(slurp(history));
  std::string line;
  int count = -1;
  while (std::getline(rows, line)) ++count;
  EXPECT_EQ(count, 200);
  // The saved problem evaluates to the same objective.
  const Outcome e = run("evaluate --json " + saved.string());
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NEAR(json::parse(e.out)["objective"].get<double>(), ja["objective"].get<double>(), 1e-9);
  // It is the user's own file with the angles changed: "sso" and ltan_h as written, so it
  // can be overridden again and stays sun-synchronous.
  const json file = json::parse(slurp(saved));
  EXPECT_EQ(file["orbit"]["inclination_deg"], "sso");
  EXPECT_EQ(file["orbit"]["ltan_h"], 10.5);
  EXPECT_EQ(file["trackers"][0]["az_deg"], ja["best_x"]["ST1_az_deg"]);
  EXPECT_EQ(run("evaluate " + saved.string() + " --set orbit.ltan_h=6").code, 0);
}

TEST(Cli, ReferenceEvaluationPrintsTheSameReport) {
  const std::string problem = stplace::testing::source_path("problems/sso500_imager.json");
  const Outcome fast = run("evaluate " + problem), plain = run("evaluate --reference " + problem);
  ASSERT_EQ(fast.code, 0) << fast.err;
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(fast.out, plain.out);
  const Outcome j = run("evaluate --json --reference " + problem);
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_EQ(json::parse(j.out)["evaluation_path"], "reference");
  EXPECT_EQ(run("optimize --cache-mib -1 " + problem).code, 2);
}

TEST(CliOptimize, BadAlgorithmsExitTwo) {
  const Outcome unknown = run("optimize --algorithm LN_FOO" + small_optimize_args());
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("optimizer.algorithm"), std::string::npos) << unknown.err;
  const Outcome gradient = run("optimize --algorithm LD_LBFGS" + small_optimize_args());
  EXPECT_EQ(gradient.code, 2);
  EXPECT_NE(gradient.err.find("needs gradients"), std::string::npos) << gradient.err;
}

TEST(CliOptimize, CtrlCLeavesACompleteResultFile) {
  const fs::path out = scratch() / "interrupted.json";
  fs::remove(out);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string file = problem("sso500_imager.json");
    const std::string out_path = out.string();
    freopen("/dev/null", "w", stderr);
    execl(STPLACE_BINARY, STPLACE_BINARY, "optimize", "--json", "--max-evals", "1000000", "--out",
          out_path.c_str(), file.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Let it build the histories and start searching, then press Ctrl-C.
  ::usleep(1500 * 1000);
  ::kill(child, SIGINT);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const json j = json::parse(slurp(out));  // complete, parseable
  EXPECT_TRUE(j["interrupted"].get<bool>());
  EXPECT_GT(j["evaluations"].get<int>(), 0);
  EXPECT_LT(j["evaluations"].get<int>(), 1000000);
  for (const json& c : j["constraints"]) EXPECT_LE(c["value_deg"].get<double>(), 0.0);
}

TEST(CliMap, CsvGridOrderAndValuesMatchEvaluate) {
  const std::string file = problem("sso500_imager.json");
  const std::string sets = " --set simulation.replications=3 --set simulation.duration_s=21600";
  const Outcome m = run("map --tracker ST2 --grid-deg 30" + sets + " " + file);
  ASSERT_EQ(m.code, 0) << m.err;
  std::istringstream lines(m.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "az_deg,el_deg,t_rel,sun_blinded,earth_blocked");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  ASSERT_EQ(rows.size(), 12u * 7u);  // az -180..150, el -90..90
  EXPECT_EQ(rows[0][0], "-180");
  EXPECT_EQ(rows[0][1], "-90");
  EXPECT_EQ(rows[1][1], "-60");  // ordered by az, then el
  EXPECT_EQ(rows[7][0], "-150");
  EXPECT_EQ(rows.back()[0], "150");
  EXPECT_EQ(rows.back()[1], "90");
  // A sampled direction against evaluate with ST2 moved there: the same number, to the last digit.
  const auto& r = rows[4 * 7 + 4];  // az -60, el 30
  const Outcome e = run("evaluate --json" + sets + " --set trackers.1.az_deg=" + r[0] +
                        " --set trackers.1.el_deg=" + r[1] + " " + file);
  ASSERT_EQ(e.code, 0) << e.err;
  const json t = json::parse(e.out)["trackers"][1];
  EXPECT_EQ(std::stod(r[2]), t["t_rel"].get<double>());
  EXPECT_EQ(std::stod(r[3]), t["sun_blinded"].get<double>());
  EXPECT_EQ(std::stod(r[4]), t["earth_blocked"].get<double>());
}

TEST(CliMap, PicturesAndErrors) {
  const std::string file = problem("sso500_imager.json");
  const std::string sets = " --set simulation.replications=2 --set simulation.duration_s=10800";
  const fs::path svg = scratch() / "map.svg", gain = scratch() / "gain.csv",
                 strip = scratch() / "tl.svg";
  const Outcome m = run("map --grid-deg 10 --svg " + svg.string() + " --what gain --csv " +
                        gain.string() + sets + " " + file);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_TRUE(m.out.empty());
  EXPECT_EQ(slurp(svg).rfind("<svg", 0), 0u);
  EXPECT_EQ(slurp(gain).substr(0, slurp(gain).find('\n')),
            "az_deg,el_deg,t_rel,sun_blinded,earth_blocked,gain");
  const Outcome t = run("timeline --svg " + strip.string() + sets + " " + file);
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(slurp(strip).find("attitude mode"), std::string::npos);
  // Redirected stdout (as here) still gets the CSV, the same as without --svg.
  EXPECT_EQ(t.out.rfind("t_s,mode,eclipse,", 0), 0u);
  EXPECT_EQ(t.out, run("timeline" + sets + " " + file).out);
  const Outcome bad_name = run("map --tracker ST9 " + file);
  EXPECT_EQ(bad_name.code, 2);
  EXPECT_NE(bad_name.err.find("--tracker: no tracker named \"ST9\"; the problem has ST1, ST2, ST3"),
            std::string::npos)
      << bad_name.err;
  EXPECT_EQ(run("map --grid-deg 0 " + file).code, 2);
  // Refused before the grid is built (it asked for 4.2 GB of axes first, then bad_alloc).
  const Outcome fine = run("map --grid-deg 1e-9 " + file);
  EXPECT_EQ(fine.code, 2);
  EXPECT_NE(fine.err.find("directions; the limit is 2000000"), std::string::npos) << fine.err;
  EXPECT_EQ(run("map --az 10 " + file).code, 2);
  EXPECT_EQ(run("map --what moon " + file).code, 2);
}

// docs/model.md 17 end to end: evaluate's devices, a device map whose cell at the device's
// own direction equals evaluate's numbers, the timeline's columns, the saved placement.
TEST(CliDevices, EvaluateMapTimelineAndSavedPlacement) {
  const std::string file = problem("sso500_devices.json");
  const std::string sets = " --set simulation.replications=3 --set simulation.duration_s=21600";
  const Outcome e = run("evaluate --json" + sets + " " + file);
  ASSERT_EQ(e.code, 0) << e.err;
  const json j = json::parse(e.out);
  ASSERT_EQ(j["devices"].size(), 2u);
  const json& rad = j["devices"][0];
  const json& ant = j["devices"][1];
  EXPECT_EQ(rad["type"], "radiator");
  for (const char* key : {"sun_free", "sun_free_se", "earth_view_factor", "earth_view_factor_se"})
    EXPECT_TRUE(rad[key].is_number()) << key;
  for (const char* key : {"linked", "linked_se", "contacts_per_orbit", "longest_gap_s"})
    EXPECT_TRUE(ant[key].is_number()) << key;
  EXPECT_FALSE(ant.contains("sun_free"));
  // The objective is the weighted sum of the terms' values, the devices' included.
  double sum = 0;
  for (auto it = j["objective_terms"].begin(); it != j["objective_terms"].end(); ++it)
    sum += it.value().get<double>() * j["objective_term_values"][it.key()].get<double>();
  EXPECT_NEAR(sum, j["objective"].get<double>(), 1e-12);
  EXPECT_EQ(j["objective_term_values"]["ANT1.linked"], ant["linked"]);

  // RAD1 sits at (-90, 0) and ANT1 at (0, 80): both on a 10 deg grid.
  for (const auto& [name, az, el, fields] :
       {std::tuple{std::string("RAD1"), -90, 0,
                   std::vector<std::string>{"sun_free", "earth_view_factor"}},
        std::tuple{std::string("ANT1"), 0, 80,
                   std::vector<std::string>{"linked", "contacts_per_orbit", "longest_gap_s"}}}) {
    const Outcome m = run("map --device " + name + " --grid-deg 10" + sets + " " + file);
    ASSERT_EQ(m.code, 0) << m.err;
    std::istringstream rows(m.out);
    std::string header, row;
    std::getline(rows, header);
    std::string expected = "az_deg,el_deg";
    for (const std::string& f : fields) expected += "," + f;
    EXPECT_EQ(header, expected);
    const std::string prefix = std::to_string(az) + "," + std::to_string(el) + ",";
    bool found = false;
    while (std::getline(rows, row)) {
      if (row.rfind(prefix, 0) != 0) continue;
      found = true;
      std::istringstream cells(row.substr(prefix.size()));
      const json& dev = name == "RAD1" ? rad : ant;
      for (const std::string& f : fields) {
        std::string cell;
        std::getline(cells, cell, ',');
        EXPECT_EQ(std::stod(cell), dev[f].get<double>()) << name << " " << f;
      }
    }
    EXPECT_TRUE(found) << name;
  }
  const Outcome no_device = run("map --device RAD9" + sets + " " + file);
  EXPECT_EQ(no_device.code, 2);
  EXPECT_NE(no_device.err.find("--device: no device named \"RAD9\"; the problem has RAD1, ANT1"),
            std::string::npos)
      << no_device.err;
  const Outcome wrong_field = run("map --device RAD1 --what linked" + sets + " " + file);
  EXPECT_EQ(wrong_field.code, 2);
  EXPECT_NE(wrong_field.err.find("--what: a radiator maps sun_free, earth_view_factor"),
            std::string::npos)
      << wrong_field.err;
  EXPECT_EQ(run("map --device RAD1 --tracker ST1" + sets + " " + file).code, 2);
  EXPECT_EQ(run("map --device RAD1 --gain-term at_least_2" + sets + " " + file).code, 2);
  const fs::path svg = scratch() / "device_map.svg";
  ASSERT_EQ(run("map --device ANT1 --grid-deg 15 --svg " + svg.string() + sets + " " + file).code,
            0);
  EXPECT_NE(slurp(svg).find("Fraction of time linked to a relay"), std::string::npos);

  const Outcome t = run("timeline" + sets + " " + file);
  ASSERT_EQ(t.code, 0) << t.err;
  const std::string columns = t.out.substr(0, t.out.find('\n'));
  EXPECT_NE(columns.find(",RAD1_sun_free,RAD1_view_factor,ANT1_linked"), std::string::npos);

  const fs::path saved = scratch() / "devices_best.json";
  const Outcome o = run("optimize --max-evals 60 --starts 2 --save-problem " + saved.string() +
                        sets + " " + file);
  ASSERT_EQ(o.code, 0) << o.err;
  const json best = json::parse(slurp(saved));
  const Outcome again = run("evaluate --json " + saved.string());
  ASSERT_EQ(again.code, 0) << again.err;
  const json k = json::parse(again.out);
  EXPECT_EQ(best["devices"][0]["az_deg"], k["devices"][0]["az_deg"]);
  EXPECT_NE(best["devices"][1]["el_deg"].get<double>(), 80.0);  // the search moved it
}

// --save-problem keeps the user's file as written (issue 35, item 7): the keys in their
// order, every line but the free heads' angles the same, and the relative paths of the
// files it reads (mesh, OEM, AEM) rewritten relative to where it is saved, so that it
// evaluates from any working directory.
TEST(CliOptimize, SaveProblemKeepsKeyOrderAndRelativePaths) {
  const fs::path folder = scratch() / "saved" / "deeper";
  fs::create_directories(folder);
  for (const char* name : {"smallsat_structure.json", "sso500_ccsds_plan.json"}) {
    const fs::path saved = folder / name;
    const Outcome o =
        run("optimize --max-evals 20 --set simulation.replications=1 "
            "--save-problem " +
            saved.string() + " " + problem(name));
    ASSERT_EQ(o.code, 0) << o.err;
    const nlohmann::ordered_json before = nlohmann::ordered_json::parse(slurp(problem(name)));
    const nlohmann::ordered_json after = nlohmann::ordered_json::parse(slurp(saved));
    std::vector<std::string> keys_before, keys_after;
    for (const auto& [k, v] : before.items()) keys_before.push_back(k);
    for (const auto& [k, v] : after.items()) keys_after.push_back(k);
    EXPECT_EQ(keys_after, keys_before) << name;
    for (const char* key : {"/spacecraft/mesh", "/orbit/oem_file", "/attitude/aem_file"}) {
      const json::json_pointer at(key);
      if (!before.contains(at)) continue;
      const fs::path written = after[at].get<std::string>();
      EXPECT_TRUE(written.is_relative()) << written;
      EXPECT_TRUE(fs::equivalent(
          folder / written, fs::path(problem(name)).parent_path() / before[at].get<std::string>()))
          << written;
    }
    // From another working directory, the saved file evaluates to the study's placement.
    const Outcome again = run("evaluate --json " + fs::relative(saved).string());
    ASSERT_EQ(again.code, 0) << again.err;
  }
}

TEST(CliReport, FromASavedResult) {
  const fs::path result = scratch() / "result.json", html = scratch() / "report.html";
  const Outcome o = run("optimize --json --max-evals 40 --out " + result.string() +
                        " --set simulation.replications=2 --set simulation.duration_s=10800 " +
                        problem("sso500_imager.json"));
  ASSERT_EQ(o.code, 0) << o.err;
  const Outcome r = run("report " + result.string() + " --out " + html.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string page = slurp(html);
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("<h2>Sky maps</h2>"), std::string::npos);
  const Outcome bad = run("report " + problem("sso500_imager.json"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("not an `optimize --json` result"), std::string::npos) << bad.err;
}

namespace {

json without_timing(json j) {
  j.erase("wall_s");
  j.erase("provenance");
  return j;
}

}  // namespace

TEST(CliOptimize, KilledAndResumedEndsWithTheUninterruptedResult) {
  const std::string file = problem("sso500_imager.json");
  const std::string sets = " --set simulation.replications=6 --max-evals 1500 --threads 1 ";
  const fs::path full = scratch() / "full.json", journal = scratch() / "journal.txt",
                 resumed = scratch() / "resumed.json";
  ASSERT_EQ(run("optimize --json" + sets + "--out " + full.string() + " " + file).code, 0);
  // SIGKILL part-way through a checkpointed run.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    const std::string j = journal.string();
    execl(STPLACE_BINARY, STPLACE_BINARY, "optimize", "--json", "--set",
          "simulation.replications=6", "--max-evals", "1500", "--threads", "1", "--checkpoint",
          j.c_str(), file.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Killed once its journal holds the header and a few evaluations (not after a fixed
  // time: under the sanitizers on a slow day 400 ms was not always past the header, and
  // cutting the header is another case, a journal of no known problem).
  const auto lines_in = [](const fs::path& path) {
    const std::string text = slurp(path);
    return std::count(text.begin(), text.end(), '\n');
  };
  for (int waited_ms = 0; waited_ms < 30000 && lines_in(journal) < 6; waited_ms += 20)
    ::usleep(20 * 1000);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  // Also cut the journal's last line in half, as a kill during a write would.
  std::string text = slurp(journal);
  ASSERT_GT(text.size(), 100u);
  text.resize(text.size() - 20);
  std::ofstream(journal, std::ios::trunc) << text;
  const Outcome r =
      run("optimize --json --set simulation.replications=6 --max-evals 1500 --threads 2 --resume " +
          journal.string() + " --out " + resumed.string() + " " + file);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(without_timing(json::parse(slurp(resumed))), without_timing(json::parse(slurp(full))));
  // A journal of another problem or other settings is refused.
  const Outcome other =
      run("optimize --set simulation.replications=6 --max-evals 1500 --seed 9 --resume " +
          journal.string() + " " + file);
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("made from a different problem or optimizer settings"),
            std::string::npos)
      << other.err;
}

// A checkpoint is the search of one problem: its fingerprint holds the contents of the
// files it reads, so an edited OEM is refused on resume (its path alone was hashed, and
// the old evaluations were replayed against the new orbit). A journal whose first line
// was cut as the run started says so, rather than "a different problem".
TEST(CliOptimize, AResumeAfterAnInputFileChangedIsRefused) {
  const fs::path dir = scratch() / "changed_oem";
  fs::create_directories(dir / "ccsds");
  for (const char* f :
       {"sso500_ccsds_plan.json", "ccsds/sso500_twobody.oem", "ccsds/roll_plan.aem"})
    fs::copy_file(problem(f), dir / f, fs::copy_options::overwrite_existing);
  const std::string file = (dir / "sso500_ccsds_plan.json").string();
  const std::string journal = (dir / "journal.txt").string();
  const std::string sets = " --set simulation.replications=1 --max-evals 8 --threads 1 ";
  ASSERT_EQ(run("optimize" + sets + "--checkpoint " + journal + " " + file).code, 0);
  ASSERT_EQ(run("optimize" + sets + "--resume " + journal + " " + file).code, 0);
  std::string oem = slurp(dir / "ccsds/sso500_twobody.oem");
  oem.insert(oem.find('\n') + 1, "COMMENT edited after the checkpoint\n");
  std::ofstream(dir / "ccsds/sso500_twobody.oem", std::ios::trunc) << oem;
  const Outcome changed = run("optimize" + sets + "--resume " + journal + " " + file);
  EXPECT_EQ(changed.code, 2);
  EXPECT_NE(changed.err.find("the contents of a file it reads"), std::string::npos) << changed.err;
  std::ofstream(journal, std::ios::trunc) << "# stplace optimize journal v1 finger";
  const Outcome cut = run("optimize" + sets + "--resume " + journal + " " + file);
  EXPECT_EQ(cut.code, 2);
  EXPECT_NE(cut.err.find("its first line is cut"), std::string::npos) << cut.err;
}

// The fact a first mission missed (issue 35): for LTAN 10:30 the Sun lies on +Y_B's side
// (Y_B is minus the orbit normal) and -Y_B is the cold side, where the shipped heads are;
// for LTDN 10:30 (LTAN 22:30) it is the other way round, and check says so, warning for
// each head whose region leans to the Sun side (refused with --strict).
TEST(CliCheck, SaysWhichFaceIsTheSunSide) {
  const std::string file = problem("sso500_imager.json");
  const Outcome am = run("check --json " + file);
  ASSERT_EQ(am.code, 0) << am.err;
  const json a = json::parse(am.out)["sun_in_body"];
  EXPECT_EQ(a["sun_side"], "+Y_B");
  EXPECT_EQ(a["cold_side"], "-Y_B");
  EXPECT_EQ(a["earth_face"], "+Z_B");
  EXPECT_GT(a["sun_side_fraction"].get<double>(), 0.5);
  EXPECT_LT(a["cold_side_fraction"].get<double>(), 0.25);
  EXPECT_FALSE(a["mountings"][0]["on_sun_side"].get<bool>());
  EXPECT_EQ(am.err.find("lies on the Sun side"), std::string::npos) << am.err;
  const Outcome pm = run("check --set orbit.ltan_h=22.5 " + file);
  ASSERT_EQ(pm.code, 0) << pm.err;
  EXPECT_NE(pm.out.find("Sun side: -Y_B"), std::string::npos) << pm.out;
  EXPECT_NE(pm.out.find("cold side: +Y_B"), std::string::npos);
  EXPECT_NE(pm.err.find("trackers.0 (ST1): its region lies on the Sun side"), std::string::npos)
      << pm.err;
  EXPECT_NE(pm.err.find("mount it towards the cold side, +Y_B"), std::string::npos);
  EXPECT_EQ(run("check --strict --set orbit.ltan_h=22.5 " + file).code, 2);
}

// The intervals of replication 0 against evaluate of that replication alone, an
// independent path (the kernels' counts, not the timeline's verdicts): each head's outage
// total is (1 - T_rel) x the run, the heads' "fewer than m" total is (1 - A_m) x the run,
// its count and longest are evaluate's outages' (datasheet problem: Moon, limbs, rates).
TEST(CliIntervals, TotalsAreOneMinusTrelAndTheOutagesOfEvaluate) {
  for (const char* name :
       {"sso500_imager.json", "agile_imager_slews.json", "sso500_devices.json"}) {
    const std::string file = problem(name) + " --set simulation.replications=1";
    const Outcome iv = run("intervals --json " + file), ev = run("evaluate --json " + file);
    ASSERT_EQ(iv.code, 0) << iv.err;
    ASSERT_EQ(ev.code, 0) << ev.err;
    const json i = json::parse(iv.out), e = json::parse(ev.out);
    const double run_s = i["duration_s"].get<double>();
    std::map<std::string, json> summary;
    for (const json& s : i["summary"])
      summary[s["subject"].get<std::string>() + "/" + s["cause"].get<std::string>()] = s;
    for (const json& t : e["trackers"]) {
      const std::string key = t["name"].get<std::string>() + "/outage";
      const double total = summary.count(key) ? summary[key]["total_s"].get<double>() : 0.0;
      EXPECT_NEAR(total, (1 - t["t_rel"].get<double>()) * run_s, 1e-6) << name << " " << key;
    }
    const json& joint = e["joint"];
    for (std::size_t m = 0; m < joint["at_least"].size(); ++m) {
      const std::string key = "heads/fewer than " + std::to_string(m + 1) + " seeing sky";
      const double total = summary.count(key) ? summary[key]["total_s"].get<double>() : 0.0;
      EXPECT_NEAR(total, (1 - joint["at_least"][m].get<double>()) * run_s, 1e-6) << name << key;
      if (!summary.count(key)) continue;
      EXPECT_EQ(summary[key]["count"], joint["outages"][m]["count"]) << name << key;
      EXPECT_EQ(summary[key]["longest_s"].get<double>(),
                joint["outages"][m]["longest_s"].get<double>())
          << name << key;
    }
  }
  // The text and the CSV of the same intervals; timeline --intervals is the CSV.
  const std::string one = problem("sso500_imager.json") + " --set simulation.replications=1";
  const Outcome text = run("intervals " + one), csv = run("intervals --csv " + one);
  EXPECT_NE(text.out.find("fewer than 2 seeing sky"), std::string::npos);
  EXPECT_EQ(csv.out.rfind("subject,cause,start_utc,end_utc,start_s,end_s,duration_s\n", 0), 0u);
  EXPECT_EQ(run("timeline --intervals " + one).out, csv.out);
}

// A requirement that cannot be met even alone (issue 35, item 2) is named before the
// search with its best value and where, and the search goes on without it; the bound is
// the device's own value there (evaluate with the radiator fixed at that direction);
// --strict refuses it.
TEST(CliOptimize, AnUnreachableRequirementIsNamedAndDropped) {
  const std::string file = problem("sso500_devices.json");
  const std::string ask = " --set constraints.device_min.RAD1.sun_free=0.999999 ";
  const Outcome r = run("optimize --json --max-evals 60" + ask + file);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("constraints.device_min.RAD1.sun_free: cannot be met even alone: the "
                       "best that RAD1.sun_free reaches anywhere in its region is"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("the search goes on without it"), std::string::npos);
  const json j = json::parse(r.out);
  ASSERT_EQ(j["requirements_dropped"].size(), 1u);
  const json& d = j["requirements_dropped"][0];
  EXPECT_EQ(d["key"], "constraints.device_min.RAD1.sun_free");
  const double best = d["best_alone"].get<double>();
  EXPECT_LT(best, 0.999999);
  // The bound is the radiator's own Sun-free fraction at that direction.
  const Outcome at =
      run("evaluate --json --set devices.0.az_deg=" +
          std::to_string(d["best_at"]["az_deg"].get<double>()) + " --set devices.0.el_deg=" +
          std::to_string(d["best_at"]["el_deg"].get<double>()) + " " + file);
  ASSERT_EQ(at.code, 0) << at.err;
  bool seen = false;
  const json evaluated = json::parse(at.out);  // alive through the loop
  for (const json& dev : evaluated["devices"]) {
    if (dev["name"] != "RAD1") continue;
    EXPECT_NEAR(dev["sun_free"].get<double>(), best, 1e-12);
    seen = true;
  }
  EXPECT_TRUE(seen);
  // Reachable as shipped: nothing dropped.
  EXPECT_FALSE(json::parse(run("optimize --json --max-evals 60 " + file).out)
                   .contains("requirements_dropped"));
  EXPECT_EQ(run("optimize --strict --max-evals 60" + ask + file).code, 2);
}

// The heads' requirements are bounded too (issue 35, item 2): each head's best T_rel in
// its region is its own T_rel there (evaluate at that direction), A_3 of three heads can be
// at most the weakest head's best, and the result's A_3 stays under that bound.
TEST(CliOptimize, HeadRequirementsAreBoundedByEachHeadAtItsBest) {
  const std::string file = problem("sso500_imager.json") +
                           " --set simulation.replications=2 --set simulation.duration_s=21600";
  const std::string ask = " --set 'constraints.min_at_least={\"3\":0.999,\"2\":0.9}'";
  const Outcome r = run("optimize --json --max-evals 60" + ask + " " + file);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("constraints.min_at_least.3: cannot be met even alone: with every head at "
                       "its own best T_rel"),
            std::string::npos)
      << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["requirements_dropped"].size(), 1u);  // A_2 >= 0.9 is within its bound: kept
  const json d = j["requirements_dropped"][0];
  EXPECT_EQ(d["key"], "constraints.min_at_least.3");
  ASSERT_EQ(d["alone"].size(), 3u);
  double weakest = 1;
  for (std::size_t t = 0; t < 3; ++t) {
    const json& a = d["alone"][t];
    weakest = std::min(weakest, a["best"].get<double>());
    const std::string at = " --set trackers." + std::to_string(t) +
                           ".az_deg=" + std::to_string(a["az_deg"].get<double>()) +
                           " --set trackers." + std::to_string(t) +
                           ".el_deg=" + std::to_string(a["el_deg"].get<double>());
    const json ev = json::parse(run("evaluate --json" + at + " " + file).out);
    EXPECT_NEAR(ev["trackers"][t]["t_rel"].get<double>(), a["best"].get<double>(), 1e-12) << t;
  }
  EXPECT_DOUBLE_EQ(d["best_alone"].get<double>(), weakest);
  EXPECT_LE(j["joint"]["at_least"][2].get<double>(), weakest);
  EXPECT_EQ(run("optimize --strict --max-evals 60" + ask + " " + file).code, 2);
}

// --requirement-costs: each requirement's cost is the objective of the same search without
// it (run here as its own optimize) less the study's objective.
TEST(CliOptimize, RequirementCostsAreTheObjectiveWithTheRequirementRelaxed) {
  const std::string file = problem("sso500_imager.json") +
                           " --set simulation.replications=2 --set simulation.duration_s=21600";
  const std::string with = " --set constraints.min_t_rel=0.86";
  const Outcome r = run("optimize --json --max-evals 80 --requirement-costs" + with + " " + file);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["requirement_costs"].size(), 1u);
  const json c = j["requirement_costs"][0];
  EXPECT_EQ(c["key"], "constraints.min_t_rel");
  const json relaxed = json::parse(run("optimize --json --max-evals 80 " + file).out);
  EXPECT_DOUBLE_EQ(c["objective_relaxed"].get<double>(), relaxed["objective"].get<double>());
  EXPECT_DOUBLE_EQ(c["cost"].get<double>(),
                   relaxed["objective"].get<double>() - j["objective"].get<double>());
  EXPECT_EQ(c["met"].get<bool>(), c["value"].get<double>() >= 0.86);
  // The text says it too; without the option, how to get it.
  EXPECT_NE(run("optimize --max-evals 80 --requirement-costs" + with + " " + file)
                .out.find("what each cost: the objective of the same search with it relaxed"),
            std::string::npos);
  EXPECT_NE(run("optimize --max-evals 80" + with + " " + file).out.find("--requirement-costs"),
            std::string::npos);
}

TEST(CliLimits, DocumentedLimitsAreEnforcedAndCanBeRaised) {
  const std::string file = problem("sso500_imager.json");
  const Outcome steps = run("check --max-steps 1000 " + file);
  EXPECT_EQ(steps.code, 2);
  EXPECT_NE(steps.err.find("simulation.replications: asks for 8640 steps x 16 replications"),
            std::string::npos)
      << steps.err;
  EXPECT_NE(steps.err.find("--max-steps"), std::string::npos);
  EXPECT_EQ(run("check --max-steps 200000 " + file).code, 0);
  const Outcome size = run("check --max-input-mib 0.001 " + file);
  EXPECT_EQ(size.code, 2);
  EXPECT_NE(size.err.find("file is larger than the limit of 1048 bytes"), std::string::npos)
      << size.err;
  const std::string deep = stplace::testing::source_path("tests/data/bad/deep_nesting.json");
  EXPECT_NE(run("check " + deep).err.find("--max-json-depth"), std::string::npos);
  // Raised, the same file gets past the depth check to the loader's own error.
  EXPECT_NE(run("check --max-json-depth 300 " + deep).err.find("expected an object"),
            std::string::npos);
  EXPECT_EQ(run("check /dev/zero").code, 2);  // an endless input is refused, not read
}

// bench took the limit options but read its problems with the defaults.
// A timeline of 1e8 steps held about 21 GB before a row was written: estimated first,
// refused with the estimate and the option that allows it.
TEST(CliLimits, AnOutputTooLargeForMemoryIsRefusedBeforeTheRun) {
  const std::string file = problem("sso500_imager.json");
  const Outcome huge =
      run("timeline --set simulation.duration_s=1e9 --set simulation.replications=1 " + file);
  EXPECT_EQ(huge.code, 2);
  EXPECT_NE(huge.err.find("simulation.duration_s: the timeline of 100000000 steps x 31 columns "
                          "would take about 46.2 GiB of memory as CSV"),
            std::string::npos)
      << huge.err;
  EXPECT_NE(huge.err.find("--max-memory-gib N"), std::string::npos);
  const std::string day = " --set simulation.replications=1 " + file;
  EXPECT_EQ(run("timeline --json --max-memory-gib 0.001" + day).code, 2);  // 12.9 MB of JSON
  EXPECT_EQ(run("timeline --max-memory-gib 0.01" + day).code, 0);          // 4.3 MB of CSV
}

// A mesh, like the problem, is held to --max-input-mib (a link to /dev/urandom grew
// without end before).
TEST(CliLimits, AMeshIsHeldToTheInputLimit) {
  const fs::path dir = scratch() / "big_mesh";
  fs::create_directories(dir / "meshes");
  fs::copy_file(problem("smallsat_structure.json"), dir / "structure.json",
                fs::copy_options::overwrite_existing);
  std::string mesh = slurp(problem("meshes/smallsat_bus.off"));
  for (int i = 0; i < 400; ++i) mesh += "# a comment line of some fifty characters or so ...\n";
  std::ofstream(dir / "meshes" / "smallsat_bus.off", std::ios::trunc) << mesh;
  const std::string file = (dir / "structure.json").string();
  const Outcome small = run("check --max-input-mib 0.015 " + file);  // 15.4 kB: the problem fits
  EXPECT_EQ(small.code, 2);
  EXPECT_NE(small.err.find("spacecraft.mesh: " + (dir / "meshes" / "smallsat_bus.off").string() +
                           ": file is larger than the limit of 15728 bytes"),
            std::string::npos)
      << small.err;
  EXPECT_EQ(run("check --max-input-mib 1 " + file).code, 0);
}

TEST(CliLimits, BenchReadsItsProblemsWithinTheLimitsGiven) {
  const fs::path dir = fs::path(::testing::TempDir()) / "stplace_bench_limits";
  fs::create_directories(dir);
  const fs::path suite = dir / "suite.json";
  std::ofstream(suite) << "{\"problems\": [\"" << problem("sso500_imager.json")
                       << "\"], \"settings\": [{\"algorithm\": \"LN_COBYLA\"}], \"seeds\": 1,"
                          " \"max_evals\": 5}";
  const Outcome small = run("bench " + suite.string() + " --out " + (dir / "out").string() +
                            " --max-input-mib 0.002");
  EXPECT_EQ(small.code, 2) << small.err;
  EXPECT_NE(small.err.find("sso500_imager.json"), std::string::npos) << small.err;
  EXPECT_NE(small.err.find("larger than the limit"), std::string::npos) << small.err;
  const Outcome shallow =
      run("bench " + suite.string() + " --out " + (dir / "out").string() + " --max-json-depth 3");
  EXPECT_EQ(shallow.code, 2) << shallow.err;
  EXPECT_NE(shallow.err.find("nested deeper than 3"), std::string::npos) << shallow.err;
  fs::remove_all(dir);
}

// The datasheet model where the user looks (docs/problem-files.md "Part II keys"): check's umbra,
// penumbra and Moon; evaluate's moon_blinded and what was modelled; the timeline's Moon
// columns; map --what moon (and a clear error for a tracker without a Moon test).
TEST(CliDatasheet, MoonLimbAndConeInEveryOutput) {
  const std::string file = problem("sso500_datasheet.json");
  const json c = json::parse(run("check --json " + file).out);
  EXPECT_GT(c["penumbra_fraction"].get<double>(), 0.0);
  EXPECT_NEAR(c["penumbra_s"].get<double>(), 19.0, 2.0);  // about 9.5 s at each shadow edge
  EXPECT_NEAR(c["umbra_fraction"].get<double>(), c["eclipse_fraction"].get<double>(), 1e-12);
  EXPECT_LT(c["moon_illumination"].get<double>(), 0.1);  // new Moon on 2026-03-19
  const json cyl = json::parse(run("check --json " + problem("sso500_imager.json")).out);
  EXPECT_EQ(cyl["penumbra_fraction"].get<double>(), 0.0);
  const json e = json::parse(run("evaluate --json " + file).out);
  EXPECT_EQ(e["exclusions"]["moon"], true);
  EXPECT_EQ(e["exclusions"]["earth_dark"], true);
  EXPECT_EQ(e["exclusions"]["eclipse"], "conical");
  for (const json& t : e["trackers"]) {
    EXPECT_GT(t["moon_blinded"].get<double>(), 0.01);
    EXPECT_TRUE(t["moon_blinded_se"].is_number());
    EXPECT_EQ(t["moon_exclusion_deg"], 25.0);
    EXPECT_EQ(t["earth_dark_exclusion_deg"], 10.0);
    EXPECT_TRUE(t["by_mode"]["eclipse"].contains("moon_blinded"));
  }
  EXPECT_FALSE(
      json::parse(run("evaluate --json " + problem("sso500_imager.json")).out)["trackers"][0]
          .contains("moon_blinded"));
  const Outcome tl = run("timeline " + file + " --set simulation.duration_s=600");
  ASSERT_EQ(tl.code, 0) << tl.err;
  const std::string header = tl.out.substr(0, tl.out.find('\n'));
  for (const char* column : {",moon_x,moon_y,moon_z,", ",sun_fraction,", ",ST1_moon"})
    EXPECT_NE(header.find(column), std::string::npos) << header;
  const Outcome map = run("map --json " + file + " --grid-deg 30 --what moon");
  ASSERT_EQ(map.code, 0) << map.err;
  const json m = json::parse(map.out);
  double top = 0;
  for (const json& v : m["moon_blinded"]) top = std::max(top, v.get<double>());
  EXPECT_GT(top, 0.02);
  const Outcome no_moon = run("map " + problem("sso500_imager.json") + " --what moon");
  EXPECT_EQ(no_moon.code, 2);
  EXPECT_NE(no_moon.err.find("--what: moon: tracker ST1 has no moon_exclusion_deg"),
            std::string::npos)
      << no_moon.err;
}

// The accuracy section of evaluate (docs/model.md 15) in both forms: the JSON names of
// docs/problem-files.md, "inf" for a 95th percentile above the steps without a head, the N-1 rows.
TEST(CliAccuracy, EvaluateReportsTheKnowledgeAndItsN1Table) {
  const std::string file = problem("sso500_knowledge.json");
  const Outcome text = run("evaluate " + file);
  ASSERT_EQ(text.code, 0) << text.err;
  for (const char* line : {"attitude knowledge (1 sigma; requirement 3 sigma within 6.00 arcsec",
                           "accuracy_met: ", "95th percentile", "if one tracker fails (N-1)",
                           "= 1 x accuracy_met (0."})
    EXPECT_NE(text.out.find(line), std::string::npos) << line;
  const json e = json::parse(run("evaluate --json " + file).out);
  const json& a = e["accuracy"];
  EXPECT_GT(a["met"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(a["met"].get<double>(), e["objective"].get<double>());
  EXPECT_TRUE(a["p95_worst_arcsec"].is_number());
  EXPECT_GT(a["p95_worst_arcsec"].get<double>(), a["mean_worst_arcsec"].get<double>() * 0.5);
  ASSERT_EQ(a["n_minus_1"].size(), 3u);
  EXPECT_EQ(a["n_minus_1"][0]["tracker"], "ST1");
  EXPECT_EQ(a["mean_axis_arcsec"].size(), 3u);
  // All three heads into the Earth half the time: no attitude on over 5 % of the steps.
  const json blind = json::parse(
      run("evaluate --json " + file +
          " --set constraints.min_separation_deg=0 --set trackers.0.el_deg=-5"
          " --set trackers.1.el_deg=-5 --set trackers.2.el_deg=-5 --set trackers.0.region=null"
          " --set trackers.1.region=null --set trackers.2.region=null")
          .out);
  EXPECT_EQ(blind["accuracy"]["p95_worst_arcsec"], "inf");
  EXPECT_FALSE(json::parse(run("evaluate --json " + problem("sso500_imager.json")).out)
                   .contains("accuracy"));
  // The timeline's knowledge columns: with all three heads delivering, the knowledge the
  // model gives those three, met.
  const Outcome tl = run("timeline " + file + " --set simulation.duration_s=3000");
  ASSERT_EQ(tl.code, 0) << tl.err;
  std::istringstream rows(tl.out);
  std::string header, row;
  std::getline(rows, header);
  EXPECT_NE(header.find(",worst_error_arcsec,accuracy_met"), std::string::npos) << header;
  std::map<std::string, std::size_t> at;
  {
    std::istringstream hs(header);
    std::size_t i = 0;
    for (std::string c; std::getline(hs, c, ',');) at[c] = i++;
  }
  std::size_t all_three = 0;
  while (std::getline(rows, row)) {
    std::vector<std::string> cells;
    std::istringstream cs(row);
    for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
    if (cells[at["ST1_sky"]] == "1" && cells[at["ST2_sky"]] == "1" && cells[at["ST3_sky"]] == "1") {
      ++all_three;
      EXPECT_EQ(cells[at["accuracy_met"]], "1") << row;
      EXPECT_LT(std::stod(cells[at["worst_error_arcsec"]]), 2.0) << row;
    }
  }
  EXPECT_GT(all_three, 10u);
  const fs::path report = scratch() / "knowledge.html";
  const Outcome opt = run("optimize " + file + " --max-evals 20 --report " + report.string());
  ASSERT_EQ(opt.code, 0) << opt.err;
  const std::string html = slurp(report);
  for (const char* part :
       {"<h2>Attitude knowledge</h2>", "worst-direction error, 1 sigma", "if this tracker fails",
        "requirement 6 arcsec (3 sigma) = 2 arcsec at 1 sigma"})
    EXPECT_NE(html.find(part), std::string::npos) << part;
}

// Warnings (issue 19): on stderr for every command, in the JSON as `warnings`, and
// refused with exit 2 and the key path under --strict.
TEST(CliWarnings, StderrJsonAndStrict) {
  const std::string file = problem("sso500_imager.json") + " --set simulation.step_s=600";
  const Outcome e = run("evaluate " + file);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.err.find("stplace: warning: simulation.step_s: 600 s is more than 1/20"),
            std::string::npos)
      << e.err;
  const json j = json::parse(run("check --json " + file).out);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(j["warnings"][0].get<std::string>().rfind("simulation.step_s:", 0), 0u);
  EXPECT_TRUE(
      json::parse(run("check --json " + problem("sso500_imager.json")).out)["warnings"].empty());
  const Outcome strict = run("evaluate --strict " + file);
  EXPECT_EQ(strict.code, 2);
  EXPECT_NE(strict.err.find("simulation.step_s: 600 s is more than"), std::string::npos)
      << strict.err;
  EXPECT_NE(strict.err.find("refused by --strict"), std::string::npos) << strict.err;
  EXPECT_EQ(run("evaluate --strict " + problem("sso500_imager.json")).code, 0);
}

// The command line a first-time user types (issue 19): the British spelling, a
// misspelt command or algorithm, options before the command, plain range errors, a
// directory for a file, --out into a missing folder: each a clear message, exit 2.
TEST(CliWarnings, WhatAFirstTimeUserTypes) {
  const std::string file = problem("sso500_imager.json");
  EXPECT_EQ(run("optimise " + file + " --max-evals 5").code, 0);
  const Outcome typo = run("evalute " + file);
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("unknown command \"evalute\"; did you mean evaluate?"), std::string::npos)
      << typo.err;
  for (const char* alg : {"ln_cobyla", "LN_COBILA"}) {
    const Outcome a = run("optimize " + file + " --max-evals 5 --algorithm " + alg);
    EXPECT_EQ(a.code, 2);
    EXPECT_NE(a.err.find("did you mean LN_COBYLA?"), std::string::npos) << a.err;
  }
  const Outcome before = run("--threads 1 evaluate --json " + file);
  ASSERT_EQ(before.code, 0) << before.err;
  EXPECT_EQ(json::parse(before.out)["objective"],
            json::parse(run("evaluate --json " + file).out)["objective"]);
  const Outcome evals = run("optimize " + file + " --max-evals -5");
  EXPECT_EQ(evals.code, 2);
  EXPECT_NE(evals.err.find("--max-evals: must be at least 1, got -5"), std::string::npos)
      << evals.err;
  for (const char* cmd : {"evaluate ", "map ", "timeline "}) {
    const Outcome t = run(std::string(cmd) + file + " --threads -1");
    EXPECT_EQ(t.code, 2) << cmd;
    EXPECT_NE(t.err.find("--threads: must be in [0, 1024] (0: every core), got -1"),
              std::string::npos)
        << t.err;
  }
  const Outcome dir = run("evaluate " + stplace::testing::source_path("problems"));
  EXPECT_EQ(dir.code, 2);
  EXPECT_NE(dir.err.find("is a directory, not a file"), std::string::npos) << dir.err;
  const Outcome out = run("evaluate " + file + " --out " + (scratch() / "no/such/x.txt").string());
  EXPECT_EQ(out.code, 2);
  EXPECT_NE(out.err.find("does not exist"), std::string::npos) << out.err;
}

// `check` lists every tracker's boresight and datasheet, and its region as sky: the -Y
// face (az -170..-10, el 0..75) less its two holes is 8233.6 deg^2 of the 41 253 of the
// sphere (the integral of cos(el), worked by hand: 2.6971 - 0.0873 - 0.1022 sr).
// The mistakes a first mission made (issue 35, item 4), each warned with its key path and
// the likely cause; none of them on the shipped problem itself.
TEST(CliWarnings, TheMistakesOfAFirstMission) {
  const std::string imager = problem("sso500_imager.json");
  const std::string structure = problem("smallsat_structure.json");
  const auto warned = [&](const std::string& file, const std::string& set) {
    return run("check --set " + set + " " + file).err;
  };
  EXPECT_NE(warned(imager, "trackers.0.max_rate_deg_s=0.5")
                .find("trackers.0.max_rate_deg_s: the rate limit never applies: without "
                      "attitude.slew"),
            std::string::npos);
  EXPECT_NE(warned(imager, "orbit.ltan_h=10.3")
                .find("orbit.ltan_h: 10.3 h is 10:18 (hours as a decimal); if you meant 10:30, "
                      "write 10.5"),
            std::string::npos);
  EXPECT_EQ(warned(imager, "orbit.ltan_h=10.5").find("hours as a decimal"), std::string::npos);
  EXPECT_EQ(warned(imager, "orbit.ltan_h=10.25").find("hours as a decimal"), std::string::npos);
  EXPECT_NE(warned(imager, "orbit.apogee_altitude_km=150000 --set orbit.inclination_deg=60")
                .find("orbit.apogee_altitude_km: 150000 km is beyond 100 000 km"),
            std::string::npos);
  EXPECT_NE(warned(imager, "'trackers.0.region={\"outer\":[[-1,0],[1,0],[0,0.5]]}'")
                .find("deg^2 of sky, less than the tracker's own field of view (313.363 deg^2)"),
            std::string::npos);
  EXPECT_NE(warned(structure, "trackers.0.position_m=[300,-550,0]")
                .find("trackers.0.position_m: the aperture lies"),
            std::string::npos);
  EXPECT_NE(warned(structure, "spacecraft.mesh_unit='\"mm\"'")
                .find("spacecraft.mesh_unit: the mesh is 0.007092 m across in \"mm\""),
            std::string::npos);
  const std::string clean = run("check " + structure).err + run("check " + imager).err;
  for (const char* w : {"never applies", "hours as a decimal", "beyond 100 000 km",
                        "less than the tracker's own", "outside the mesh", "mesh_unit"})
    EXPECT_EQ(clean.find(w), std::string::npos) << w;
}

TEST(CliWarnings, CheckListsTheTrackersAndTheirSky) {
  using stplace::kDeg, stplace::kPi;
  const Outcome t = run("check " + problem("sso500_imager.json"));
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("ST2      az -40.00, el 45.00 deg; Sun 40.0, Earth +25.0 deg"),
            std::string::npos)
      << t.out;
  const json j = json::parse(run("check --json " + problem("sso500_imager.json")).out);
  ASSERT_EQ(j["trackers"].size(), 3u);
  const double sr = 160 * kDeg * std::sin(75 * kDeg) -
                    20 * kDeg * (std::sin(15 * kDeg) - std::sin(0.5 * kDeg)) -
                    60 * kDeg * (std::sin(74.5 * kDeg) - std::sin(60 * kDeg));
  EXPECT_NEAR(j["trackers"][0]["region_sky_deg2"].get<double>(), sr * std::pow(180 / kPi, 2), 1e-6);
  EXPECT_NEAR(j["trackers"][0]["region_sky_fraction"].get<double>(), sr / (4 * kPi), 1e-12);
}

// The timeline's cross-check columns: each tracker's angle to the Sun and above the limb,
// and the body-to-inertial quaternion. Rotating ST2's boresight into I with the quaternion
// gives the angle to the inertial Sun the row prints, and a Sun-blinded step is within
// the tracker's Sun half-angle.
TEST(CliWarnings, TimelineAnglesAndQuaternion) {
  using stplace::kDeg;
  const std::string file = problem("sso500_datasheet.json");
  const json c = json::parse(run("check --json " + file).out);
  const json& b = c["trackers"][1]["boresight_body"];
  const double half = c["trackers"][1]["sun_exclusion_deg"].get<double>();
  const Outcome t = run("timeline --json " + file + " --set simulation.duration_s=6000");
  ASSERT_EQ(t.code, 0) << t.err;
  const json j = json::parse(t.out);
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < j["columns"].size(); ++i) at[j["columns"][i]] = i;
  for (const char* col : {"ST2_sun_deg", "ST2_limb_deg", "ST2_moon_deg", "q_w", "q_z"})
    ASSERT_TRUE(at.count(col)) << col;
  std::size_t blinded = 0;
  for (const json& row : j["rows"]) {
    const double w = row[at["q_w"]], x = row[at["q_x"]], y = row[at["q_y"]], z = row[at["q_z"]];
    ASSERT_NEAR(w * w + x * x + y * y + z * z, 1.0, 1e-8);
    const double v[3] = {b[0], b[1], b[2]};
    // v_I = q v q*: v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    const double cx = y * v[2] - z * v[1], cy = z * v[0] - x * v[2], cz = x * v[1] - y * v[0];
    const double vi[3] = {v[0] + 2 * (w * cx + y * cz - z * cy),
                          v[1] + 2 * (w * cy + z * cx - x * cz),
                          v[2] + 2 * (w * cz + x * cy - y * cx)};
    const double s[3] = {row[at["sun_x"]], row[at["sun_y"]], row[at["sun_z"]]};
    const double angle =
        std::acos(std::clamp(vi[0] * s[0] + vi[1] * s[1] + vi[2] * s[2], -1.0, 1.0)) / kDeg;
    EXPECT_NEAR(angle, row[at["ST2_sun_deg"]].get<double>(), 2e-3);
    if (row[at["ST2_sun"]] == 1) {
      ++blinded;
      EXPECT_LE(row[at["ST2_sun_deg"]].get<double>(), half + 1e-3);
    }
  }
  EXPECT_GT(blinded, 0u);  // the blinded branch ran
}

// Requirements (issue 19): `check` lists them, `evaluate` says whether the placement in
// the file meets each one (text and JSON), `optimize` keeps them and says so, and a
// bound that no outage length can meet but zero is warned about.
TEST(CliRequirements, CheckEvaluateAndOptimize) {
  const std::string file = problem("sso500_imager.json") +
                           " --set 'constraints.max_outage_s={\"2\": 60}'"
                           " --set constraints.min_t_rel=0.85";
  const Outcome c = run("check " + file);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("constraints.max_outage_s.2: no stretch longer than 60 s with fewer than "
                       "2 trackers delivering"),
            std::string::npos)
      << c.out;
  const Outcome e = run("evaluate " + file);
  ASSERT_EQ(e.code, 0) << e.err;
  // The file's placement has a 120 s gap with fewer than two heads (the joint table).
  EXPECT_NE(e.out.find("MISSED  constraints.max_outage_s.2: longest outage 120 s, at most 60 s "
                       "(over by 60 s)"),
            std::string::npos)
      << e.out;
  EXPECT_NE(e.out.find("met     constraints.min_t_rel: "), std::string::npos) << e.out;
  const json j = json::parse(run("evaluate --json " + file).out);
  ASSERT_EQ(j["requirements"].size(), 2u);
  EXPECT_EQ(j["requirements"][0]["key"], "constraints.max_outage_s.2");
  EXPECT_EQ(j["requirements"][0]["value"], j["joint"]["outages"][1]["longest_s"]);
  EXPECT_EQ(j["requirements"][0]["at_most"], 60.0);
  EXPECT_EQ(j["requirements"][0]["met"], false);
  EXPECT_EQ(j["requirements"][1]["met"], true);
  const Outcome o = run("optimize --json --max-evals 600 " + file);
  ASSERT_EQ(o.code, 0) << o.err;
  const json r = json::parse(o.out);
  EXPECT_EQ(r["requirements_met"], true);
  EXPECT_LE(r["joint"]["outages"][1]["longest_s"].get<double>(), 60.0);
  EXPECT_TRUE(r["validation"].contains("requirements"));
  const Outcome w = run("check " + problem("sso500_imager.json") +
                        " --set 'constraints.max_outage_s={\"1\": 5}'");
  EXPECT_NE(w.err.find("constraints.max_outage_s.1: 5 s is shorter than one step (10 s)"),
            std::string::npos)
      << w.err;
}

// An at_least_<m> term that no placement can raise (issue 19): ST1 fixed at nadir with a
// 150 deg Earth margin never delivers, so A_3 is 0 whatever the others do.
TEST(CliWarnings, AnAtLeastTermAboveTheTrackersThatDeliver) {
  const std::string file = problem("sso500_imager.json") +
                           " --set trackers.0.az_deg=0 --set trackers.0.el_deg=-90"
                           " --set trackers.0.earth_margin_deg=150 --set trackers.0.fixed=true"
                           " --set objective.at_least_3=1";
  const Outcome e = run("evaluate --json " + file);
  ASSERT_EQ(e.code, 0) << e.err;
  const std::string w =
      "objective.at_least_3: 2 of the 3 trackers deliver at all (ST1 never does, fixed), so A_3 "
      "is 0 wherever the free ones point";
  EXPECT_NE(e.err.find("stplace: warning: " + w), std::string::npos) << e.err;
  const json j = json::parse(e.out);
  EXPECT_EQ(j["joint"]["at_least"][2], 0.0);
  EXPECT_NE(std::find(j["warnings"].begin(), j["warnings"].end(), w), j["warnings"].end());
  EXPECT_TRUE(
      json::parse(run("evaluate --json " + problem("sso500_imager.json")).out)["warnings"].empty());
}

// The structure changes the answer (issue 16): the optimum of sso500_imager.json, found
// without the wings and antenna, is obstructed on problems/smallsat_structure.json; the
// search there returns heads whose fields of view clear the structure, and `check` says
// how much sky each one has left.
TEST(CliStructure, TheOptimiserStaysClearOfTheStructure) {
  const json free_best =
      json::parse(run("optimize --json --max-evals 600 " + problem("sso500_imager.json")).out);
  std::string at_free_best;
  for (std::size_t t = 0; t < 3; ++t) {
    const std::string name = "ST" + std::to_string(t + 1);
    at_free_best += " --set trackers." + std::to_string(t) +
                    ".az_deg=" + free_best["best_x"][name + "_az_deg"].dump() + " --set trackers." +
                    std::to_string(t) + ".el_deg=" + free_best["best_x"][name + "_el_deg"].dump();
  }
  const std::string file = problem("smallsat_structure.json");
  const json there = json::parse(run("evaluate --json " + file + at_free_best).out);
  int obstructed = 0;
  for (const json& t : there["trackers"]) {
    obstructed += t["structure_clearance_deg"].get<double>() < 0;
    if (t["structure_clearance_deg"].get<double>() < 0) {
      EXPECT_EQ(t["t_rel"], 0.0);
    }
  }
  EXPECT_GE(obstructed, 1);
  const Outcome o = run("optimize --json --max-evals 600 " + file);
  ASSERT_EQ(o.code, 0) << o.err;
  const json best = json::parse(o.out);
  for (const json& t : best["trackers"]) {
    EXPECT_GE(t["structure_clearance_deg"].get<double>(), -1e-9) << t["name"];
    EXPECT_GT(t["t_rel"].get<double>(), 0.8) << t["name"];
  }
  bool structure_constraint = false;
  for (const json& c : best["constraints"])
    structure_constraint = structure_constraint || c["name"] == "ST1 structure";
  EXPECT_TRUE(structure_constraint);
  // The gain map counts the structure: a head put where its cone is obstructed adds
  // nothing; the CSV flags those directions, the same ones the structure margin gives.
  const Outcome g = run("map --tracker ST3 --what gain --grid-deg 10 " + file);
  ASSERT_EQ(g.code, 0) << g.err;
  std::istringstream rows(g.out);
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "az_deg,el_deg,t_rel,sun_blinded,earth_blocked,gain,obstructed");
  int obstructed_cells = 0, rows_read = 0;
  while (std::getline(rows, line)) {
    std::vector<std::string> cells;
    std::istringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 7u) << line;
    ++rows_read;
    if (cells[6] == "1") {
      ++obstructed_cells;
      EXPECT_EQ(cells[5], "0") << line;  // no gain where the head would be obstructed
    }
  }
  EXPECT_GT(obstructed_cells, 0);
  EXPECT_LT(obstructed_cells, rows_read);
  const Outcome c = run("check " + file);
  EXPECT_NE(c.out.find("smallsat_bus.off: 84 triangles (closed)"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("free of structure"), std::string::npos);
}

// `stplace draw`: the SVG to --svg; a problem without a mesh is an input error.
TEST(CliStructure, DrawWritesTheSpacecraftAndRefusesAProblemWithoutAMesh) {
  const fs::path svg = scratch() / "spacecraft.svg";
  const Outcome d = run("draw " + problem("smallsat_structure.json") + " --svg " + svg.string());
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(slurp(svg).rfind("<svg", 0), 0u);
  const Outcome none = run("draw " + problem("sso500_imager.json"));
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("spacecraft.mesh: the problem has no mesh to draw"), std::string::npos)
      << none.err;
}

namespace {

// A timeline's CSV as rows of cells, each column found by its name.
struct TimelineTable {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> rows;
  explicit TimelineTable(const std::string& csv) {
    std::istringstream lines(csv);
    std::string line;
    std::getline(lines, line);
    names = split(line);
    while (std::getline(lines, line)) rows.push_back(split(line));
  }
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    for (std::stringstream s(line); std::getline(s, cells.emplace_back(), ',');) {
    }
    return cells;
  }
  std::size_t column(const std::string& name) const {
    const auto at =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
    EXPECT_LT(at, names.size()) << name;
    return at;
  }
};

// A 2.4 x 2 m wing along -Y from y = -0.6, 2 cm thick, turned by `deg` about +Y_B through
// (0, -0.6, 0) (as a drive at that angle turns it), written as an OFF file.
fs::path write_wing(const std::string& name, double deg, double pivot_z = 0) {
  const double c = std::cos(deg * stplace::kDeg), s = std::sin(deg * stplace::kDeg);
  std::ostringstream off;
  off << "OFF\n8 12 0\n";
  for (double z : {-0.01, 0.01})  // about the pivot's height
    for (const auto& [x, y] : {std::pair{-1.2, -0.6}, {1.2, -0.6}, {1.2, -2.6}, {-1.2, -2.6}})
      off << x * c + z * s << " " << y << " " << -x * s + z * c + pivot_z
          << "\n";  // R_y(deg) about the pivot (0, y, pivot_z)
  for (const char* f : {"3 0 2 1", "3 0 3 2", "3 4 5 6", "3 4 6 7", "3 0 1 5", "3 0 5 4", "3 1 2 6",
                        "3 1 6 5", "3 2 3 7", "3 2 7 6", "3 3 0 4", "3 3 4 7"})
    off << f << "\n";
  const fs::path path = scratch() / name;
  std::ofstream(path) << off.str();
  return path;
}

// The default imager with its heads' apertures on a -Y bracket near the wing, 2 replications
// of 6 h, and `spacecraft` as given.
fs::path wing_problem(const std::string& name, const json& spacecraft, const json& extra = {}) {
  json doc = json::parse(slurp(problem("sso500_imager.json")));
  doc["simulation"]["replications"] = 2;
  doc["simulation"]["duration_s"] = 21600;
  const double positions[3][3] = {{0.4, -0.5, -0.3}, {0, -0.5, -0.5}, {-0.4, -0.5, -0.3}};
  for (std::size_t t = 0; t < 3; ++t)
    doc["trackers"][t]["position_m"] = {positions[t][0], positions[t][1], positions[t][2]};
  doc["spacecraft"] = spacecraft;
  for (auto it = extra.begin(); it != extra.end(); ++it) doc[it.key()] = it.value();
  const fs::path path = scratch() / name;
  std::ofstream(path) << doc.dump(2);
  return path;
}

json wing_part(const fs::path& mesh, const json& law, double pivot_z = 0) {
  return {{"name", "WING"},
          {"mesh", mesh.string()},
          {"axis_body", {0, 1, 0}},
          {"pivot_m", {0, -0.6, pivot_z}},
          {"normal_body", {0, 0, -1}},
          {"law", law}};
}

}  // namespace

// docs/model.md 20: a part held at a fixed angle is the same wing built into the rigid mesh
// at that angle: a head the rigid wing obstructs never delivers (structure_blinded 1, T_rel
// 0), one it clears has the T_rel of the mesh-free flight; at several placements.
TEST(CliParts, AFixedPartIsTheSameWingBuiltIntoTheMesh) {
  // The pivot 0.25 m towards the zenith, off the origin: a position, taken as written.
  const fs::path flat = write_wing("wing0.off", 0, -0.25),
                 upright = write_wing("wing75.off", 75, -0.25);
  const fs::path parts = wing_problem(
      "fixed_part.json", {{"parts", json::array({wing_part(flat, {{"fixed_deg", 75}}, -0.25)})}});
  const json resolved = json::parse(run("check --resolved --json " + parts.string()).out);
  EXPECT_EQ(resolved["resolved"]["spacecraft"]["parts"][0]["pivot_m"], json({0, -0.6, -0.25}));
  const fs::path rigid = wing_problem("rigid_wing.json", {{"mesh", upright.string()}});
  std::size_t obstructed = 0, clear = 0;
  for (const char* at : {"", " --set trackers.0.el_deg=10 --set trackers.1.az_deg=-80",
                         " --set trackers.2.el_deg=70 --set trackers.0.az_deg=-60"}) {
    const json a = json::parse(run("evaluate --json" + std::string(at) + " " + parts.string()).out);
    const json b = json::parse(run("evaluate --json" + std::string(at) + " " + rigid.string()).out);
    for (std::size_t t = 0; t < 3; ++t) {
      const bool blocked = b["trackers"][t]["structure_clearance_deg"].get<double>() < 0;
      EXPECT_EQ(a["trackers"][t]["structure_blinded"].get<double>(), blocked ? 1.0 : 0.0)
          << at << t;
      EXPECT_EQ(a["trackers"][t]["t_rel"], b["trackers"][t]["t_rel"]) << at << t;
      (blocked ? obstructed : clear) += 1;
    }
  }
  EXPECT_GT(obstructed, 0u);
  EXPECT_GT(clear, 0u);
}

// A sun-tracking wing: the fast evaluation equals the reference one (every T_rel, every
// structure fraction), the timeline's <head>_structure averages to evaluate's fraction, its
// WING_angle_deg holds through eclipses, and the intervals name the cause.
TEST(CliParts, ASunTrackingWingEvaluatesAsTheReference) {
  const fs::path flat = write_wing("wing_track.off", 0);
  const fs::path file = wing_problem("tracking_wing.json",
                                     {{"parts", json::array({wing_part(flat, "sun_tracking")})}});
  const json fast = json::parse(run("evaluate --json " + file.string()).out);
  const json reference = json::parse(run("evaluate --json --reference " + file.string()).out);
  double structure = 0;
  for (std::size_t t = 0; t < 3; ++t) {
    EXPECT_EQ(fast["trackers"][t]["t_rel"], reference["trackers"][t]["t_rel"]) << t;
    EXPECT_EQ(fast["trackers"][t]["structure_blinded"],
              reference["trackers"][t]["structure_blinded"])
        << t;
    structure += fast["trackers"][t]["structure_blinded"].get<double>();
    EXPECT_TRUE(fast["trackers"][t]["by_mode"]["imaging"].contains("structure_blinded"));
  }
  EXPECT_GT(structure, 0.05);  // the wing does get in the way
  const Outcome tl = run("timeline --set simulation.replications=1 " + file.string());
  ASSERT_EQ(tl.code, 0) << tl.err;
  const TimelineTable table(tl.out);
  const auto column = [&](const std::string& n) { return table.column(n); };
  const std::size_t st1 = column("ST1_structure"), angle = column("WING_angle_deg"),
                    eclipse = column("eclipse");
  ASSERT_LT(st1, table.names.size());
  ASSERT_LT(angle, table.names.size());
  double blocked = 0, steps = 0, held = 0, previous = 0;
  for (const std::vector<std::string>& cells : table.rows) {
    ++steps;
    blocked += std::stod(cells[st1]);
    const double phi = std::stod(cells[angle]);
    if (cells[eclipse] == "1") {
      EXPECT_EQ(phi, previous) << steps;
      ++held;
    }
    previous = phi;
  }
  const json one =
      json::parse(run("evaluate --json --set simulation.replications=1 " + file.string()).out);
  EXPECT_NEAR(blocked / steps, one["trackers"][0]["structure_blinded"].get<double>(), 1e-12);
  EXPECT_GT(held, 100);
  EXPECT_NE(run("intervals --set simulation.replications=1 " + file.string()).out.find("structure"),
            std::string::npos);
}

TEST(CliParts, BadPartsNameTheirKeyPath) {
  const fs::path flat = write_wing("wing_bad.off", 0);
  const json part = wing_part(flat, "sun_tracking");
  const auto error_of = [&](json p, const json& extra = {}) {
    const fs::path file = wing_problem("bad_part.json", {{"parts", json::array({p})}}, extra);
    const Outcome o = run("check " + file.string());
    EXPECT_EQ(o.code, 2) << p.dump();
    return o.err;
  };
  json p = part;
  p["axis_body"] = {0, 0, 0};
  EXPECT_NE(error_of(p).find("spacecraft.parts.0.axis_body: vector must be non-zero"),
            std::string::npos);
  p = part;
  p["normal_body"] = {0, 0.1, -1};
  EXPECT_NE(error_of(p).find("spacecraft.parts.0.normal_body: must be perpendicular to axis_body"),
            std::string::npos);
  p = part;
  p["name"] = "ST2";
  EXPECT_NE(error_of(p).find("spacecraft.parts.0.name: \"ST2\" is already the name of a tracker"),
            std::string::npos);
  p = part;
  p["mesh"] = (scratch() / "no_such_wing.off").string();
  EXPECT_NE(error_of(p).find("spacecraft.parts.0.mesh: "), std::string::npos);
  p = part;
  p["law"] = "tracking";
  EXPECT_NE(error_of(p).find("spacecraft.parts.0.law: expected \"sun_tracking\" or"),
            std::string::npos);
  p = part;
  p["law"] = json::object();
  EXPECT_NE(error_of(p).find("spacecraft.parts.0.law.fixed_deg: required key is missing"),
            std::string::npos);
  p = part;
  p["axis"] = {0, 1, 0};
  EXPECT_NE(error_of(p).find("spacecraft.parts.0.axis: unknown key"), std::string::npos);
  // A head without its aperture's position.
  const fs::path file = wing_problem("no_position.json", {{"parts", json::array({part})}});
  json doc = json::parse(slurp(file));
  doc["trackers"][1].erase("position_m");
  std::ofstream(file) << doc.dump();
  const Outcome o = run("check " + file.string());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("trackers.1.position_m: needed with spacecraft.parts"), std::string::npos)
      << o.err;
}

// A solar panel on a Sun-tracking wing (docs/model.md 20): its power factor at a sunlit
// step is |S_B - (S_B . a) a| = sin(angle(S_B, a)) for the drive axis a = +Y_B (read from
// a head looking along +Y_B: its _sun_deg), 0 in eclipse; and bad `part` keys are refused.
TEST(CliParts, APanelOnTheWingTurnsWithIt) {
  const fs::path flat = write_wing("wing_panel.off", 0);
  const fs::path file = wing_problem(
      "panel_on_wing.json", {{"parts", json::array({wing_part(flat, "sun_tracking")})}},
      {{"devices", {{{"name", "SA1"}, {"type", "solar_panel"}, {"part", "WING"}}}}});
  json doc = json::parse(slurp(file));
  doc["trackers"][0]["az_deg"] = 90;  // along +Y_B, the drive axis
  doc["trackers"][0]["el_deg"] = 0;
  doc["trackers"][0]["fixed"] = true;
  doc["trackers"][0].erase("region");
  std::ofstream(file) << doc.dump();
  const Outcome tl = run("timeline --set simulation.replications=1 " + file.string());
  ASSERT_EQ(tl.code, 0) << tl.err;
  const TimelineTable table(tl.out);
  const auto column = [&](const std::string& n) { return table.column(n); };
  const std::size_t power = column("SA1_power"), sun = column("ST1_sun_deg"),
                    eclipse = column("eclipse");
  ASSERT_LT(power, table.names.size());
  ASSERT_LT(sun, table.names.size());
  std::size_t sunlit = 0;
  for (const std::vector<std::string>& cells : table.rows) {
    const double p = std::stod(cells[power]);
    if (cells[eclipse] == "1") {
      ASSERT_EQ(p, 0.0);
      continue;
    }
    ++sunlit;
    ASSERT_NEAR(p, std::sin(std::stod(cells[sun]) * stplace::kDeg), 2e-6) << cells[0];
  }
  EXPECT_GT(sunlit, 1000u);
  // Bad keys: a part on a radiator, a direction besides a part, a part the problem lacks.
  const auto error_of = [&](const json& device) {
    json d = json::parse(slurp(file));
    d["devices"] = json::array({device});
    const fs::path bad = scratch() / "bad_panel.json";
    std::ofstream(bad) << d.dump();
    const Outcome o = run("check " + bad.string());
    EXPECT_EQ(o.code, 2) << device.dump();
    return o.err;
  };
  EXPECT_NE(error_of({{"type", "radiator"}, {"part", "WING"}})
                .find("devices.0.part: applies to a solar_panel only"),
            std::string::npos);
  EXPECT_NE(error_of({{"type", "solar_panel"}, {"part", "WING"}, {"az_deg", 10}})
                .find("devices.0.az_deg: not with part"),
            std::string::npos);
  EXPECT_NE(error_of({{"type", "solar_panel"}, {"part", "WINGS"}})
                .find("devices.0.part: no part named \"WINGS\"; the parts are [\"WING\"]"),
            std::string::npos);
}

// Whether the ray o + t d (t > 0, body axes) meets the flat wing of write_wing(.., 0) (the
// box [-1.2, 1.2] x [-2.6, -0.6] x [-0.01, 0.01] m at angle 0) turned by phi about +Y through
// the pivot (0, -0.6, 0): the ray turned back into the wing's frame, R_y(-phi) (x, z) =
// (x cos phi - z sin phi, x sin phi + z cos phi), against the box's slabs.
bool ray_meets_flat_wing(stplace::Vec3 o_B, stplace::Vec3 d_B, double phi_rad) {
  using stplace::Vec3;
  const double cp = std::cos(phi_rad), sp = std::sin(phi_rad);
  const auto back = [&](Vec3 v) { return Vec3{v.x * cp - v.z * sp, v.y, v.x * sp + v.z * cp}; };
  const Vec3 o = back(o_B - Vec3{0, -0.6, 0}) + Vec3{0, -0.6, 0}, d = back(d_B);
  double t0 = 1e-12, t1 = 1e300;
  const double lo[3] = {-1.2, -2.6, -0.01}, hi[3] = {1.2, -0.6, 0.01};
  const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dd[a]) < 1e-15) {
      if (oo[a] < lo[a] || oo[a] > hi[a]) t1 = -1;
      continue;
    }
    double ta = (lo[a] - oo[a]) / dd[a], tb = (hi[a] - oo[a]) / dd[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

// devices[].position_m (docs/model.md 20): a radiator facing the zenith under a Sun-tracking
// wing is shaded, Sun-free, exactly where the ray from it to the Sun meets the wing at the
// step's drive angle. The truth: the Sun in body axes from three fixed heads along +X, +Y
// and +Z_B (their _sun_deg), the drive angle from WING_angle_deg, and a slab test of the
// ray against the wing's box turned back by that angle.
TEST(CliParts, ARadiatorBehindTheWingIsShadedWhereTheRayMeetsIt) {
  using stplace::normalized;
  using stplace::Vec3;
  const fs::path flat = write_wing("wing_shade.off", 0);
  const fs::path file = wing_problem("radiator_under_wing.json",
                                     {{"parts", json::array({wing_part(flat, "sun_tracking")})}},
                                     {{"devices",
                                       {{{"name", "RAD1"},
                                         {"type", "radiator"},
                                         {"az_deg", 0},
                                         {"el_deg", 90},
                                         {"position_m", {0.4, -1.5, 0.3}}}}}});
  json doc = json::parse(slurp(file));
  const double axes[3][2] = {{0, 0}, {90, 0}, {0, -90}};  // +X, +Y, +Z_B
  for (std::size_t t = 0; t < 3; ++t) {
    doc["trackers"][t]["az_deg"] = axes[t][0];
    doc["trackers"][t]["el_deg"] = axes[t][1];
    doc["trackers"][t]["fixed"] = true;
    doc["trackers"][t].erase("region");
    doc["trackers"][t]["position_m"] = {3.0, 3.0 + static_cast<double>(t), 3.0};  // far away
  }
  doc["constraints"] = json::object();
  std::ofstream(file) << doc.dump();
  const Outcome tl = run("timeline --set simulation.replications=1 " + file.string());
  ASSERT_EQ(tl.code, 0) << tl.err;
  const TimelineTable table(tl.out);
  const auto column = [&](const std::string& n) { return table.column(n); };
  const std::size_t sun_free = column("RAD1_sun_free"), angle = column("WING_angle_deg"),
                    eclipse = column("eclipse");
  const std::size_t sun[3] = {column("ST1_sun_deg"), column("ST2_sun_deg"), column("ST3_sun_deg")};
  std::size_t lit = 0, shaded = 0, disagree = 0;
  for (const std::vector<std::string>& c : table.rows) {
    Vec3 S{std::cos(std::stod(c[sun[0]]) * stplace::kDeg),
           std::cos(std::stod(c[sun[1]]) * stplace::kDeg),
           std::cos(std::stod(c[sun[2]]) * stplace::kDeg)};
    S = normalized(S);
    if (c[eclipse] == "1" || S.z >= 0) continue;  // the Sun behind its zenith-facing plate
    ++lit;
    const double phi = std::stod(c[angle]) * stplace::kDeg;
    const bool hit = ray_meets_flat_wing({0.4, -1.5, 0.3}, S, phi);
    shaded += hit;
    disagree += hit != (c[sun_free] == "1");
  }
  EXPECT_GT(lit, 1000u);
  EXPECT_GT(shaded, lit / 20);                                  // the wing does shade it
  EXPECT_LT(shaded, lit - lit / 20);                            // and not always
  EXPECT_LE(disagree, lit / 500) << disagree << " of " << lit;  // the 4-decimal angles' rounding
  // The fast evaluation against the reference: the same Sun-free fraction.
  const json fast = json::parse(run("evaluate --json " + file.string()).out);
  const json reference = json::parse(run("evaluate --json --reference " + file.string()).out);
  EXPECT_NEAR(fast["devices"][0]["sun_free"].get<double>(),
              reference["devices"][0]["sun_free"].get<double>(), 1e-3);
  // position_m without any structure, and beside a part, are refused.
  json bare = doc;
  bare.erase("spacecraft");
  for (json& t : bare["trackers"]) t.erase("position_m");
  const fs::path no_structure = scratch() / "no_structure.json";
  std::ofstream(no_structure) << bare.dump();
  const Outcome o = run("check " + no_structure.string());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("devices.0.position_m: needs spacecraft.mesh or spacecraft.parts"),
            std::string::npos)
      << o.err;
}

// The radiator's map hatches the normals along which its ray meets the wing: at every 8th
// tabulated drive angle (0, 2, 4, .. 358 deg) for "always" (1), at some of them (2). The
// radiator sits beside the wing's root, off its sweep.
TEST(CliParts, ADeviceMapHatchesWhereItsRayMeetsTheStructure) {
  const fs::path flat = write_wing("wing_map.off", 0);
  const fs::path file =
      wing_problem("radiator_map.json", {{"parts", json::array({wing_part(flat, "sun_tracking")})}},
                   {{"devices",
                     {{{"name", "RAD1"},
                       {"type", "radiator"},
                       {"az_deg", 0},
                       {"el_deg", 90},
                       {"position_m", {0.4, -0.3, 0.3}}}}}});
  const std::string sets = " --set simulation.replications=1 --set simulation.duration_s=6000 ";
  const Outcome o = run("map --device RAD1 --grid-deg 15 --json" + sets + file.string());
  ASSERT_EQ(o.code, 0) << o.err;
  const json m = json::parse(o.out);
  ASSERT_TRUE(m.contains("obstructed"));
  const auto az = m["az_deg"].get<std::vector<double>>();
  const auto el = m["el_deg"].get<std::vector<double>>();
  std::size_t counts[3] = {0, 0, 0};
  for (std::size_t i = 0; i < az.size(); ++i)
    for (std::size_t j = 0; j < el.size(); ++j) {
      const double a = az[i] * stplace::kDeg, e = el[j] * stplace::kDeg;
      const stplace::Vec3 d{std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), -std::sin(e)};
      int met = 0;
      for (int k = 0; k < 180; ++k)
        met += ray_meets_flat_wing({0.4, -0.3, 0.3}, d, 2.0 * k * stplace::kDeg);
      const int expected = met == 180 ? 1 : met > 0 ? 2 : 0;
      const int got = m["obstructed"][i * el.size() + j].get<int>();
      EXPECT_EQ(got, expected) << "az " << az[i] << " el " << el[j];
      counts[got] += 1;
    }
  EXPECT_GT(counts[2], 10u);  // the wing sweeps through many normals
  EXPECT_GT(counts[0], 10u);  // and misses others (only rays within 1 cm of its axis meet
                              // it at every angle: none of this grid)
  const fs::path svg = scratch() / "radiator_map.svg";
  ASSERT_EQ(
      run("map --device RAD1 --grid-deg 15 --svg " + svg.string() + sets + file.string()).code, 0);
  EXPECT_NE(slurp(svg).find("meets the structure"), std::string::npos);
}

// The default imager's heads narrowed to 10 deg with the star test (docs/model.md 21), one
// replication of 3 h.
json stars_problem(int min_stars = 4, double limit = 5.5) {
  json doc = json::parse(slurp(problem("sso500_imager.json")));
  doc["simulation"]["replications"] = 2;
  doc["simulation"]["duration_s"] = 10800;
  for (std::size_t t = 0; t < 3; ++t) {
    doc["trackers"][t]["fov_deg"] = 10;
    if (t < 2) {
      doc["trackers"][t]["min_stars"] = min_stars;
      doc["trackers"][t]["star_magnitude_limit"] = limit;
    }
  }
  return doc;
}

fs::path write_problem(const std::string& name, const json& doc) {
  const fs::path path = scratch() / name;
  std::ofstream(path) << doc.dump(2);
  return path;
}

// The fast evaluation counts what the reference does (every star tested at every step),
// the timeline's counts give evaluate's measures, and the star-poor steps deliver nothing.
TEST(CliStars, TheStarTestEvaluatesAsTheReferenceAndTheTimeline) {
  const std::string file = write_problem("stars.json", stars_problem()).string();
  const json fast = json::parse(run("evaluate --json " + file).out);
  const json reference = json::parse(run("evaluate --json --reference " + file).out);
  for (std::size_t t = 0; t < 3; ++t)
    for (const char* key : {"t_rel", "star_poor", "mean_stars", "min_stars_seen"}) {
      if (t == 2) {
        EXPECT_FALSE(fast["trackers"][t].contains(key == std::string("t_rel") ? "x" : key));
        continue;
      }
      EXPECT_EQ(fast["trackers"][t][key], reference["trackers"][t][key]) << t << " " << key;
    }
  EXPECT_EQ(fast["joint"]["at_least"], reference["joint"]["at_least"]);
  EXPECT_TRUE(fast["joint"].contains("at_least"));
  const double poor = fast["trackers"][0]["star_poor"].get<double>();
  EXPECT_GT(poor, 0.02);  // the test bites
  EXPECT_LT(poor, 0.98);
  // Without the test the same heads see more sky.
  json plain = stars_problem();
  for (std::size_t t = 0; t < 2; ++t) {
    plain["trackers"][t].erase("min_stars");
    plain["trackers"][t].erase("star_magnitude_limit");
  }
  const json without =
      json::parse(run("evaluate --json " + write_problem("no_stars.json", plain).string()).out);
  EXPECT_GT(without["trackers"][0]["t_rel"].get<double>(),
            fast["trackers"][0]["t_rel"].get<double>() + 0.01);
  // The timeline of replication 0: its counts and verdicts.
  const Outcome tl = run("timeline --set simulation.replications=1 " + file);
  ASSERT_EQ(tl.code, 0) << tl.err;
  const TimelineTable table(tl.out);
  const std::size_t stars = table.column("ST1_stars"), sky = table.column("ST1_sky");
  std::size_t poor_steps = 0, sum = 0;
  for (const std::vector<std::string>& c : table.rows) {
    const int n = std::stoi(c[stars]);
    sum += static_cast<std::size_t>(n);
    if (n < 4) {
      ++poor_steps;
      EXPECT_EQ(c[sky], "0");  // a star-poor step is not a good step
    }
  }
  const json one = json::parse(run("evaluate --json --set simulation.replications=1 " + file).out);
  const double K = static_cast<double>(table.rows.size());
  EXPECT_DOUBLE_EQ(one["trackers"][0]["star_poor"].get<double>(), poor_steps / K);
  EXPECT_DOUBLE_EQ(one["trackers"][0]["mean_stars"].get<double>(), sum / K);
}

TEST(CliStars, BadStarKeysNameTheirKeyPath) {
  const auto error = [](json doc) {
    const Outcome o = run("check " + write_problem("bad_stars.json", doc).string());
    EXPECT_EQ(o.code, 2) << o.err;
    return o.err;
  };
  json doc = stars_problem();
  doc["trackers"][0].erase("star_magnitude_limit");
  EXPECT_NE(error(doc).find("trackers.0.star_magnitude_limit: missing"), std::string::npos);
  doc = stars_problem();
  doc["trackers"][1].erase("min_stars");
  EXPECT_NE(error(doc).find("trackers.1.min_stars: missing"), std::string::npos);
  doc = stars_problem();
  doc["trackers"][0]["min_stars"] = 2.5;
  EXPECT_NE(error(doc).find("trackers.0.min_stars: expected a whole number"), std::string::npos);
  doc["trackers"][0]["min_stars"] = 0;
  EXPECT_NE(error(doc).find("trackers.0.min_stars"), std::string::npos);
  doc = stars_problem();
  doc["trackers"][0]["star_magnitude_limit"] = 13;
  EXPECT_NE(error(doc).find("trackers.0.star_magnitude_limit"), std::string::npos);
  doc["trackers"][0]["star_magnitude_limit"] = -2.5;
  EXPECT_NE(error(doc).find("trackers.0.star_magnitude_limit"), std::string::npos);
  doc = stars_problem();
  doc["stars"] = {{"catalogue", scratch().string()}};
  EXPECT_NE(error(doc).find("stars.catalogue: \"" + scratch().string() + "\" is a directory"),
            std::string::npos);
  doc["stars"] = {{"catalogue", "missing.csv"}};
  EXPECT_NE(error(doc).find("stars.catalogue: cannot read"), std::string::npos);
  doc["stars"] = {{"catalog", "bsc5"}};
  EXPECT_NE(error(doc).find("stars.catalog: unknown key"), std::string::npos);
}

// A CSV catalogue relative to the problem file, with the same stars as bsc5 to V 5.5,
// counts as bsc5 does.
TEST(CliStars, ACsvCatalogueBesideTheProblemCountsAsBsc5) {
  std::ifstream bsc("/usr/share/xplanet/stars/BSC");
  std::ofstream csv(scratch() / "bright.csv");
  csv << "ra_deg,dec_deg,vmag\n";
  csv.precision(17);
  for (std::string line; std::getline(bsc, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    double dec, ra_h, v;
    if (row >> dec >> ra_h >> v && v <= 5.5) csv << 15 * ra_h << "," << dec << "," << v << "\n";
  }
  csv.close();
  json doc = stars_problem();
  const std::string a = write_problem("bsc5_stars.json", doc).string();
  doc["stars"] = {{"catalogue", "bright.csv"}};
  const std::string b = write_problem("csv_stars.json", doc).string();
  const json ja = json::parse(run("evaluate --json " + a).out);
  const json jb = json::parse(run("evaluate --json " + b).out);
  for (std::size_t t = 0; t < 2; ++t)
    for (const char* key : {"star_poor", "mean_stars", "min_stars_seen", "t_rel"})
      EXPECT_EQ(ja["trackers"][t][key], jb["trackers"][t][key]) << t << " " << key;
}

// draw --sky: every star of the field to its limit, the galactic plane, a track per head,
// and the star-poor steps marked where the head has the test.
TEST(CliStars, DrawSkyShowsTheCatalogueAndEveryHeadsTrack) {
  const std::string file = write_problem("stars_sky.json", stars_problem()).string();
  const Outcome o = run("draw --sky " + file);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("2887 stars of V &lt;= 5.5"), std::string::npos);  // KNOWN_VALUES
  for (const char* head : {"ST1 boresight", "ST2 boresight", "ST3 boresight"})
    EXPECT_NE(o.out.find(head), std::string::npos) << head;
  EXPECT_NE(o.out.find("galactic plane"), std::string::npos);
  std::size_t stars = 0;
  for (std::size_t at = 0; (at = o.out.find("fill=\"#f8f9fa\"", at)) != std::string::npos; ++at)
    ++stars;
  EXPECT_EQ(stars, 2887u);
  EXPECT_NE(o.out.find("r=\"3.5\" fill=\"none\""), std::string::npos);  // some star-poor step
}
