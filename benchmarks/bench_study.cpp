// Whole-command speed: one placement evaluation of the default problem and a whole
// default `optimize`, measured in-process. Run: scripts/bench.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "stplace/placement.hpp"
#include "stplace/problem.hpp"
#include "stplace/study.hpp"

using namespace stplace;

namespace {

Problem default_problem() {
  std::ifstream in(std::string(STPLACE_SOURCE_DIR) + "/problems/sso500_imager.json");
  std::stringstream text;
  text << in.rdbuf();
  return load_problem(nlohmann::json::parse(text.str()));
}

// One evaluation of the default problem (3 trackers x 8640 steps x 16 replications).
void BM_DefaultPlacementEvaluation(benchmark::State& state) {
  const PlacementProblem p(default_problem(), static_cast<int>(state.range(0)));
  const std::vector<double> x = p.initial_x();
  for (auto _ : state) benchmark::DoNotOptimize(p.evaluate(x).objective);
  state.counters["evaluations_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DefaultPlacementEvaluation)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The whole default optimisation (2000 evaluations), histories and validation included.
void BM_DefaultOptimize(benchmark::State& state) {
  const Problem problem = default_problem();
  for (auto _ : state) benchmark::DoNotOptimize(optimise_placement(problem, 0).best.objective);
}
BENCHMARK(BM_DefaultOptimize)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
