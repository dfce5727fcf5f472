// Speed of the two hot paths: building a replication's attitude history, and
// evaluating a placement on a cached history. Run: scripts/bench.
#include <benchmark/benchmark.h>

#include <vector>

#include "stplace/flight.hpp"
#include "stplace/orbit.hpp"
#include "stplace/simulation.hpp"
#include "stplace/tracker.hpp"

using namespace stplace;

namespace {

// The default problem's flight: 500 km SSO, LTAN 10:30 (node 337.86 deg), retargeting.
FlightSetup default_flight(std::size_t steps) {
  FlightSetup f;
  f.epoch = parse_epoch("2026-03-21T00:00:00Z");
  const double r = f.constants.earth_radius_m + 500e3;
  f.elements = elements_from_radii(r, r);
  f.elements.inclination_rad = sun_synchronous_inclination(r, 0, f.constants);
  f.elements.raan_rad = 337.856 * kDeg;
  f.step_s = 10;
  f.duration_s = static_cast<double>(steps) * f.step_s;
  f.replications = 2;
  return f;
}

std::vector<Tracker> three_trackers() {
  return {{"ST1", boresight_from_az_el(-90 * kDeg, 20 * kDeg), 35 * kDeg, 20 * kDeg, 0},
          {"ST2", boresight_from_az_el(-40 * kDeg, 40 * kDeg), 35 * kDeg, 20 * kDeg, 0},
          {"ST3", boresight_from_az_el(-140 * kDeg, 40 * kDeg), 35 * kDeg, 20 * kDeg, 0}};
}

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
