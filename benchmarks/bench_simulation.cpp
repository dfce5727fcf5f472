// Speed of the two hot paths: building a replication's attitude history, and
// evaluating a placement on a cached history. Run: scripts/bench.
#include <benchmark/benchmark.h>

#include <vector>

#include "stplace/flight.hpp"
#include "stplace/orbit.hpp"
#include "stplace/simulation.hpp"
#include "stplace/tracker.hpp"

#include "bench_common.hpp"

using namespace stplace;

namespace {

using bench::default_flight;
using bench::three_trackers;

void BM_BuildHistory(benchmark::State& state) {
  const FlightSetup f = default_flight(static_cast<std::size_t>(state.range(0)));
  AttitudeHistory h;
  std::size_t replication = 0;
  for (auto _ : state) {
    build_history_into(f, replication++ % 16, h);  // as evaluate does: one buffer a thread
    benchmark::DoNotOptimize(h.sun_x.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BuildHistory)->Arg(8640)->Arg(86400)->Unit(benchmark::kMillisecond);

void BM_EvaluateTracker(benchmark::State& state) {
  const FlightSetup f = default_flight(static_cast<std::size_t>(state.range(0)));
  const AttitudeHistory h = build_history(f, 0);
  const Tracker t = three_trackers()[0];
  std::vector<std::uint8_t> sky(h.steps);
  for (auto _ : state) {
    benchmark::DoNotOptimize(evaluate_tracker(h, t, f.constants.earth_radius_m, sky.data()));
    benchmark::ClobberMemory();
  }
  state.counters["tracker_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluateTracker)->Arg(8640)->Arg(864000);

// A whole placement (3 trackers, joint measures) on cached histories, R = 2.
void BM_EvaluatePlacement(benchmark::State& state) {
  const FlightSetup f = default_flight(static_cast<std::size_t>(state.range(0)));
  const HistoryCache cache(f, static_cast<int>(state.range(1)));
  const std::vector<Tracker> trackers = three_trackers();
  const std::vector<ObjectiveTerm> objective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0}};
  for (auto _ : state) benchmark::DoNotOptimize(cache.evaluate(trackers, objective).objective);
  state.counters["tracker_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * state.range(0) * 2 * 3),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluatePlacement)
    ->Args({8640, 1})
    ->Args({864000, 1})
    ->Args({864000, 2})
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
