// Speed of the two hot paths: building a replication's attitude history, and
// evaluating a placement on a cached history. Run: scripts/bench.
#include <benchmark/benchmark.h>

#include <string>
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

// range(1) of the kernel benchmarks: the SIMD path (0 scalar, 1 SSE2, 2 AVX2, 3 AVX-512), so
// that the gain of each instruction set shows; a path the CPU lacks is skipped.
bool use_path(benchmark::State& state, int arg) {
  const auto wanted = static_cast<SimdPath>(state.range(arg));
  if (set_simd_path(wanted) != wanted) {
    state.SkipWithError("this CPU lacks the SIMD path");
    return false;
  }
  state.SetLabel(std::string(simd_path_name(wanted)));
  return true;
}

void BM_EvaluateTracker(benchmark::State& state) {
  if (!use_path(state, 1)) return;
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
BENCHMARK(BM_EvaluateTracker)->ArgsProduct({{8640, 864000}, {0, 1, 2, 3}});

// A whole placement (3 trackers, joint measures) on cached histories, R = 2: the
// optimiser's inner loop. bytes_per_s: the history it reads (29 bytes a step, once
// for all trackers), to set against BM_StreamingRead on an array of the same size.
void BM_EvaluatePlacement(benchmark::State& state) {
  if (!use_path(state, 2)) return;
  const FlightSetup f = default_flight(static_cast<std::size_t>(state.range(0)));
  const HistoryCache cache(f, static_cast<int>(state.range(1)));
  const std::vector<Tracker> trackers = three_trackers();
  const std::vector<ObjectiveTerm> objective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0}};
  for (auto _ : state) benchmark::DoNotOptimize(cache.evaluate(trackers, objective).objective);
  const auto steps = static_cast<double>(state.iterations() * state.range(0) * 2);
  state.counters["tracker_steps_per_s"] =
      benchmark::Counter(3 * steps, benchmark::Counter::kIsRate);
  state.counters["bytes_per_s"] = benchmark::Counter(
      steps * static_cast<double>(kHistoryBytesPerStep - 2), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluatePlacement)
    ->ArgsProduct({{8640}, {1}, {0, 1, 2, 3}})
    ->ArgsProduct({{864000, 3153600}, {1, 2}, {0, 1, 2, 3}})
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
