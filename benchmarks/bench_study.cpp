// Whole-command speed, measured in-process: one placement evaluation of the default
// problem, a whole default `optimize`, a whole 1-degree `map`, and issue 6's two
// whole-command cases. Run: scripts/bench.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "stplace/problem/overrides.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/search/placement.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/simulation.hpp"
#include "stplace/simulation/skymap.hpp"

using namespace stplace;

namespace {

// The default problem, with `--set`-style overrides (key.path=JSON).
Problem default_problem(std::initializer_list<const char*> overrides = {}) {
  std::ifstream in(std::string(STPLACE_SOURCE_DIR) + "/problems/sso500_imager.json");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc = nlohmann::json::parse(text.str());
  for (const char* o : overrides) apply_override(doc, o);
  return load_problem(doc);
}

// One evaluation of the default problem (3 trackers x 8640 steps x 16 replications).
void BM_DefaultPlacementEvaluation(benchmark::State& state) {
  const PlacementProblem p(default_problem(), static_cast<int>(state.range(0)));
  const std::vector<double> x = p.initial_x();
  for (auto _ : state) benchmark::DoNotOptimize(p.objective(x));  // what the optimiser calls
  state.counters["evaluations_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DefaultPlacementEvaluation)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// One evaluation of the default problem with 10-degree heads (docs/model.md 21): arg 0
// without the star test, 1 with it on all three (4 stars of V <= 5.5): the star test's
// per-step cost on a cached history.
void BM_PlacementEvaluationStars(benchmark::State& state) {
  std::initializer_list<const char*> narrow = {"trackers.0.fov_deg=10", "trackers.1.fov_deg=10",
                                               "trackers.2.fov_deg=10"};
  std::initializer_list<const char*> stars = {"trackers.0.fov_deg=10",
                                              "trackers.1.fov_deg=10",
                                              "trackers.2.fov_deg=10",
                                              "trackers.0.min_stars=4",
                                              "trackers.1.min_stars=4",
                                              "trackers.2.min_stars=4",
                                              "trackers.0.star_magnitude_limit=5.5",
                                              "trackers.1.star_magnitude_limit=5.5",
                                              "trackers.2.star_magnitude_limit=5.5"};
  const PlacementProblem p(default_problem(state.range(0) ? stars : narrow), 1);
  const std::vector<double> x = p.initial_x();
  benchmark::DoNotOptimize(p.objective(x));  // the history and the memo's first cells
  for (auto _ : state) benchmark::DoNotOptimize(p.objective(x));
}
BENCHMARK(BM_PlacementEvaluationStars)
    ->Arg(0)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The whole default optimisation (2000 evaluations), histories and validation included.
void BM_DefaultOptimize(benchmark::State& state) {
  const Problem problem = default_problem();
  for (auto _ : state) benchmark::DoNotOptimize(optimize_placement(problem, 0).best.objective);
}
BENCHMARK(BM_DefaultOptimize)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

// The default optimisation with the three heads on a -Y bracket beside a 2.4 x 2 m solar
// wing (docs/model.md 20): arg 0 without the wing, 1 with it on a Sun-tracking drive (the
// search's cost of the drive: its per-placement tables and per-step look-ups).
void BM_DefaultOptimizeWithWing(benchmark::State& state) {
  const std::string mesh = "/tmp/stplace_bench_wing.off";
  std::ofstream(mesh) << "OFF\n8 12 0\n-1.2 -0.6 -0.01\n1.2 -0.6 -0.01\n1.2 -2.6 -0.01\n"
                         "-1.2 -2.6 -0.01\n-1.2 -0.6 0.01\n1.2 -0.6 0.01\n1.2 -2.6 0.01\n"
                         "-1.2 -2.6 0.01\n3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n"
                         "3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";
  const std::string wing = "spacecraft={\"parts\":[{\"mesh\":\"" + mesh +
                           "\",\"axis_body\":[0,1,0],\"pivot_m\":[0,-0.6,0],"
                           "\"normal_body\":[0,0,-1],\"law\":\"sun_tracking\"}]}";
  const Problem problem =
      state.range(0) == 0
          ? default_problem()
          : default_problem({"trackers.0.position_m=[0.4,-0.5,-0.3]",
                             "trackers.1.position_m=[0,-0.5,-0.5]",
                             "trackers.2.position_m=[-0.4,-0.5,-0.3]", wing.c_str()});
  for (auto _ : state) benchmark::DoNotOptimize(optimize_placement(problem, 0).best.objective);
}
BENCHMARK(BM_DefaultOptimizeWithWing)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

// A whole 1-degree sky map of the default problem (65160 directions).
void BM_DefaultMap1Deg(benchmark::State& state) {
  const Problem problem = default_problem();
  SkyMapRequest q;
  q.grid_deg = 1;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        compute_sky_map(problem.flight, problem.tracker_list(), q, 0).t_rel.data());
}
BENCHMARK(BM_DefaultMap1Deg)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

// Issue 6's whole-command cases, in-process (scripts/bench also times the processes):
// `evaluate` of one day at 1 s x 16 replications, and a 5-degree map of one day at
// 2 s x 8 replications.
void BM_EvaluateOneDayAt1s(benchmark::State& state) {
  const Problem p = default_problem({"simulation.step_s=1"});
  for (auto _ : state)
    benchmark::DoNotOptimize(
        evaluate_placement(p.flight, p.tracker_list(), p.objective, 0).objective);
}
BENCHMARK(BM_EvaluateOneDayAt1s)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_Map5DegOneDayAt2s(benchmark::State& state) {
  const Problem p = default_problem({"simulation.step_s=2", "simulation.replications=8"});
  SkyMapRequest q;
  q.grid_deg = 5;
  for (auto _ : state)
    benchmark::DoNotOptimize(compute_sky_map(p.flight, p.tracker_list(), q, 0).t_rel.data());
}
BENCHMARK(BM_Map5DegOneDayAt2s)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
