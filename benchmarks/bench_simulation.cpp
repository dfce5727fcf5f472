// Speed of the two hot paths: building a replication's attitude history, and
// evaluating a placement on a cached history. Run: scripts/bench.
#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/device.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/simulation/simulation.hpp"

using namespace stplace;

namespace {

using bench::default_flight;
using bench::three_trackers;

void BM_BuildHistory(benchmark::State& state) {
  const SimulationSetup f(default_flight(static_cast<std::size_t>(state.range(0))));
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
  const SimulationSetup f(default_flight(static_cast<std::size_t>(state.range(0))));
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
  const SimulationSetup f(default_flight(static_cast<std::size_t>(state.range(0))));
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

// The fused placement kernel alone (evaluate_trackers over one history, tile by
// tile, as HistoryCache::evaluate calls it), without the joint counting that
// BM_EvaluatePlacement adds: range(0) steps (17280: cache-resident, 6307200: far
// beyond the L3, as BM_EvaluatePlacement's 2 x 8640 and 2 x 3153600), range(1)
// the SIMD path, range(2) 1 = sky counts only (the optimiser's objective).
void BM_PlacementKernel(benchmark::State& state) {
  if (!use_path(state, 1)) return;
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool sky_only = state.range(2) == 1;
  const SimulationSetup f(default_flight(n));
  const AttitudeHistory h = build_history(f, 0);
  const std::vector<Tracker> trackers = three_trackers();
  const PlacementTests tests(trackers, f.constants.earth_radius_m);
  std::vector<std::uint8_t> coverage(kTileSteps);
  for (auto _ : state) {
    TrackerCounts counts[3];
    for (std::size_t b = 0; b < h.steps; b += kTileSteps)
      evaluate_trackers(h, b, std::min(h.steps, b + kTileSteps), tests, coverage.data(), counts,
                        sky_only);
    benchmark::DoNotOptimize(counts);
    benchmark::ClobberMemory();
  }
  const auto steps = static_cast<double>(state.iterations()) * static_cast<double>(n);
  state.counters["tracker_steps_per_s"] =
      benchmark::Counter(3 * steps, benchmark::Counter::kIsRate);
  state.counters["bytes_per_s"] = benchmark::Counter(
      steps * static_cast<double>(kHistoryBytesPerStep - 2), benchmark::Counter::kIsRate);
  // Single-precision operations a step, set against BM_PeakFlops: the Earth limit
  // once (the three trackers share it: 4 multiplies, min, max, subtract twice,
  // sqrt = 9) and, per tracker, two dot products (6 multiplies, 4 adds) and two
  // comparisons (12).
  state.counters["flops"] = benchmark::Counter(steps * (9 + 3 * 12), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlacementKernel)
    ->ArgsProduct({{2 * 8640, 2 * 3153600}, {1, 2, 3}, {0, 1}})
    ->UseRealTime();

// Eight placements' objectives (the optimiser's random samples come in batches of
// eight) one by one (range(1) 0) or in one pass (1, HistoryCache::objectives: each
// tile read from memory once for all eight), on one thread; range(0) steps.
void BM_EightPlacements(benchmark::State& state) {
  const auto steps = static_cast<std::size_t>(state.range(0));
  const bool together = state.range(1) == 1;
  const SimulationSetup f(default_flight(steps));
  const HistoryCache cache(f, 1);
  std::vector<std::vector<Tracker>> placements;
  for (int p = 0; p < 8; ++p) {
    std::vector<Tracker> t = three_trackers();
    t[0].boresight_B = boresight_from_az_el((-150 + 10 * p) * kDeg, 20 * kDeg);
    placements.push_back(t);
  }
  const std::vector<ObjectiveTerm> objective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0},
                                                {ObjectiveTerm::Kind::at_least, 2, 1.0}};
  for (auto _ : state) {
    if (together) {
      benchmark::DoNotOptimize(cache.objectives(placements, objective));
    } else {
      for (const auto& p : placements) benchmark::DoNotOptimize(cache.objective(p, objective));
    }
  }
  state.counters["tracker_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 8 * 3 * 2 * static_cast<double>(steps),
      benchmark::Counter::kIsRate);
  state.SetLabel(together ? "one pass" : "one by one");
}
BENCHMARK(BM_EightPlacements)
    ->ArgsProduct({{8640, 3153600}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The placement evaluation of BM_EvaluatePlacement and a streaming read of as many
// bytes (BM_StreamingRead's), timed back to back in every iteration, in turns of
// which goes first: the fraction of the streaming bandwidth the evaluation reaches,
// measured so that it does not depend on what else this machine is doing (its
// speed changes by up to 5x from one minute to the next, and the two separate
// benchmarks run minutes apart). range(1) threads: with 2, the evaluation runs
// two replications at once and two threads read half of the bytes each.
// range(2) 1: the objective alone (HistoryCache::objective, what the optimiser
// asks for thousands of times), 0: the whole evaluation with every count.
void BM_PlacementAgainstStreaming(benchmark::State& state) {
  const auto steps = static_cast<std::size_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const SimulationSetup f(default_flight(steps));
  const HistoryCache cache(f, threads);
  const std::vector<Tracker> trackers = three_trackers();
  const std::vector<ObjectiveTerm> objective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0}};
  const double bytes =
      static_cast<double>(f.replications * steps) * static_cast<double>(kHistoryBytesPerStep - 2);
  const auto per_thread = static_cast<std::size_t>(bytes / sizeof(float)) / threads;
  std::vector<std::vector<float>> arrays(threads, std::vector<float>(per_thread, 1.0f));
  const auto read = [&] {
    if (threads == 1)
      return benchmark::DoNotOptimize(bench::streaming_sum(arrays[0].data(), per_thread));
    parallel_for(arrays.size(), threads, [&](std::size_t i, std::size_t) {
      benchmark::DoNotOptimize(bench::streaming_sum(arrays[i].data(), per_thread));
    });
  };
  const bool objective_only = state.range(2) == 1;  // the optimiser's inner loop
  const auto evaluate = [&] {
    benchmark::DoNotOptimize(objective_only ? cache.objective(trackers, objective)
                                            : cache.evaluate(trackers, objective).objective);
  };
  using clock = std::chrono::steady_clock;
  const auto seconds = [](auto&& work) {
    const auto t0 = clock::now();
    work();
    return std::chrono::duration<double>(clock::now() - t0).count();
  };
  double read_s = 0, evaluate_s = 0;
  bool read_first = true;
  for (auto _ : state) {
    if (read_first) read_s += seconds(read);
    evaluate_s += seconds(evaluate);
    if (!read_first) read_s += seconds(read);
    read_first = !read_first;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["evaluation_bytes_per_s"] = n * bytes / evaluate_s;
  state.counters["streaming_bytes_per_s"] = n * bytes / read_s;
  state.counters["fraction_of_streaming"] = read_s / evaluate_s;
  state.SetLabel(std::string(simd_path_name(simd_path())));
}
BENCHMARK(BM_PlacementAgainstStreaming)
    // L2-resident, and the default problem's 4.3 MB (16 x 8640 steps) in L3: one
    // thread (two would only time their start)
    ->ArgsProduct({{8640, 69120}, {1}, {0, 1}})
    ->ArgsProduct({{864000, 3153600}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// The devices of docs/model.md 17 in the optimiser's inner loop: three heads on the default
// flight (a day at 10 s, 16 replications, cached) with no device (0), a radiator whose
// objective term is its Earth view factor (1), a relay antenna with two relays (2), a solar
// panel (3), all three (4), and the radiator with only its sun_free term (5: the view factor
// is then not summed). A device costs one loop over the history per evaluation.
void BM_ObjectiveDevices(benchmark::State& state) {
  SimulationSetup f(default_flight(8640));
  f.replications = 16;
  f.relays = {{9 * kDeg, 100e3}, {31 * kDeg, 100e3}};
  const HistoryCache cache(f, 1);
  Device rad;
  rad.name = "RAD", rad.type = DeviceType::radiator;
  rad.axis_B = boresight_from_az_el(-90 * kDeg, -20 * kDeg), rad.sun_margin_rad = 5 * kDeg;
  Device ant;
  ant.name = "ANT", ant.type = DeviceType::relay_antenna;
  ant.axis_B = boresight_from_az_el(90 * kDeg, 40 * kDeg), ant.relays = {0, 1};
  ant.cone_half_angle_rad = 65 * kDeg;
  Device sa;
  sa.name = "SA", sa.type = DeviceType::solar_panel, sa.axis_B = {0, 0, -1};
  const long which = state.range(0);
  std::vector<Device> devices;
  if (which == 1 || which == 4 || which == 5) devices.push_back(rad);
  if (which == 2 || which == 4) devices.push_back(ant);
  if (which == 3 || which == 4) devices.push_back(sa);
  std::vector<ObjectiveTerm> objective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0},
                                          {ObjectiveTerm::Kind::at_least, 2, 1.0}};
  const DeviceField first[] = {DeviceField::earth_view_factor, DeviceField::linked,
                               DeviceField::power_factor};
  for (std::size_t d = 0; d < devices.size(); ++d) {
    ObjectiveTerm term{ObjectiveTerm::Kind::device, 0, 1.0};
    term.device = d, term.device_name = devices[d].name;
    term.field = which == 5 ? DeviceField::sun_free : first[static_cast<int>(devices[d].type)];
    objective.push_back(term);
  }
  const std::vector<Tracker> trackers = three_trackers();
  for (auto _ : state) benchmark::DoNotOptimize(cache.objective(trackers, objective, devices));
  const char* labels[] = {"no device",   "radiator",  "relay antenna (2 relays)",
                          "solar panel", "all three", "radiator, sun_free term only"};
  state.SetLabel(labels[which]);
  state.counters["device_steps_per_s"] = benchmark::Counter(
      static_cast<double>(devices.size()) * static_cast<double>(state.iterations() * 8640 * 16),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ObjectiveDevices)->DenseRange(0, 5)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// The datasheet model's cost (issue 13): the same flight and placement with the Moon
// (a history column each of x, y, z and illumination, filled by interpolation), the
// conical shadow, and every tracker with a Moon cone and a dark-limb margin, against the
// same without. range(0): 0 without, 1 with. The two must be read against each other in
// one run: history build within 1.5x, placement evaluation within 1.3x.
FlightSetup datasheet_flight(std::size_t steps, bool on) {
  SimulationSetup f(default_flight(steps));
  if (on) {
    f.moon.enabled = true;
    f.eclipse = EclipseModel::conical;
  }
  return f;
}

// range(0): 0 neither, 1 both, 2 the Moon only, 3 the dark limb only.
std::vector<Tracker> datasheet_trackers(long which) {
  std::vector<Tracker> trackers = three_trackers();
  for (Tracker& t : trackers) {
    if (which == 1 || which == 2) t.moon_exclusion_rad = 25 * kDeg;
    if (which == 1 || which == 3) t.earth_dark_exclusion_rad = 10 * kDeg;
  }
  return trackers;
}

// The datasheet placements' objective and labels (range(0) of the placement benchmarks).
const std::vector<ObjectiveTerm> kDatasheetObjective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0},
                                                        {ObjectiveTerm::Kind::at_least, 2, 1.0}};
const char* const kDatasheetLabels[] = {"plain", "Moon, dark limb", "Moon", "dark limb"};

// range(0): 0 neither, 1 the Moon and the conical shadow, 2 the Moon only, 3 the conical
// shadow only, 4 the Moon and the cone cold: every build at a new epoch 40 days on, so
// that none of the Moon's exact positions (moon.cpp caches them) was computed before.
void BM_BuildHistoryDatasheet(benchmark::State& state) {
  SimulationSetup f(datasheet_flight(86400, state.range(0) != 0));
  if (state.range(0) == 2) f.eclipse = EclipseModel::cylindrical;
  if (state.range(0) == 3) f.moon.enabled = false;
  const bool cold = state.range(0) == 4;
  static double cold_epochs = 0;  // across the calls Google Benchmark makes to size a run
  AttitudeHistory h;
  std::size_t replication = 0;
  for (auto _ : state) {
    if (cold)
      f.epoch.days_since_j2000 =
          datasheet_flight(1, true).epoch.days_since_j2000 + 40.0 * (cold_epochs += 1.0);
    build_history_into(f, cold ? 0 : replication++ % 16, h);
    benchmark::DoNotOptimize(h.sun_x.data());
  }
  const char* labels[] = {"plain", "Moon, conical", "Moon", "conical", "Moon, conical, cold"};
  state.SetLabel(labels[state.range(0)]);
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * 86400), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BuildHistoryDatasheet)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

// The history with rest-to-rest slews (2 deg/s, 0.5 deg/s^2: an agile imager) against
// the same flight turning instantly; docs/model.md 14 asks for 8 M steps/s a core.
// range(0): 0 instantaneous, 1 slews, 2 slews and the body rate (a tracker's rate limit).
void BM_BuildHistorySlews(benchmark::State& state) {
  SimulationSetup f(default_flight(86400));
  if (state.range(0)) f.attitude.slew = SlewLimits{2.0 * kDeg, 0.5 * kDeg};
  f.body_rate = state.range(0) == 2;
  AttitudeHistory h;
  std::size_t replication = 0;
  for (auto _ : state) {
    build_history_into(f, replication++ % 16, h);
    benchmark::DoNotOptimize(h.sun_x.data());
  }
  const char* labels[] = {"instantaneous", "slews", "slews, body rate"};
  state.SetLabel(labels[state.range(0)]);
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * 86400), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BuildHistorySlews)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// Part III's features in the history build (docs/model.md 19-21), each against the plain
// flight (1 day at 1 s): range(0) 0 plain, 1 yaw steering, 2 a Sun-tracking wing's drive
// angle a step, 3 the attitude in J2000 axes for the star test.
void BM_BuildHistoryPartIII(benchmark::State& state) {
  SimulationSetup f(default_flight(86400));
  if (state.range(0) == 1) f.attitude.yaw_steering = true;
  if (state.range(0) == 2) f.parts = {PartDrive{}};
  if (state.range(0) == 3) f.star_attitude = true;
  AttitudeHistory h;
  std::size_t replication = 0;
  for (auto _ : state) {
    build_history_into(f, replication++ % 16, h);
    benchmark::DoNotOptimize(h.sun_x.data());
  }
  const char* labels[] = {"plain", "yaw steering", "Sun-tracking drive", "star attitude"};
  state.SetLabel(labels[state.range(0)]);
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * 86400), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BuildHistoryPartIII)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

// The same placement with and without the trackers' rate limit (1 deg/s) and
// re-acquisition (30 s) on a cached history with slews: docs/model.md 14's delivery rule on
// the fused pass's bit rows (issue 14 asks for 1.3x).
void BM_EvaluatePlacementDelivery(benchmark::State& state) {
  SimulationSetup f(default_flight(8640));
  f.attitude.slew = SlewLimits{2.0 * kDeg, 0.5 * kDeg};
  f.body_rate = true;
  const HistoryCache cache(f, 1);
  std::vector<Tracker> trackers = three_trackers();
  if (state.range(0))
    for (Tracker& t : trackers) t.max_rate_rad_s = 1.0 * kDeg, t.reacquisition_s = 30;
  const std::vector<ObjectiveTerm> objective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0},
                                                {ObjectiveTerm::Kind::at_least, 2, 1.0}};
  for (auto _ : state) benchmark::DoNotOptimize(cache.objective(trackers, objective));
  state.SetLabel(state.range(0) ? "rate limit, re-acquisition" : "plain");
  state.counters["tracker_steps_per_s"] = benchmark::Counter(
      3.0 * static_cast<double>(state.iterations() * 8640 * 2), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluatePlacementDelivery)
    ->Arg(0)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The optimiser's inner loop with the accuracy_met objective (docs/model.md 15: one fused pass
// to bit rows, the histogram of delivering sets, each set's covariance once) against the
// same placement with at_least_2 + mean_t_rel; issue 15 asks for at most 1.5x. The
// default flight, a day at 10 s, 16 replications: the default problem's size.
void BM_ObjectiveAccuracy(benchmark::State& state) {
  SimulationSetup f(default_flight(8640));
  f.replications = 16;
  AccuracyRequirement requirement;
  requirement.worst_rad = 6 * kArcsec;
  f.accuracy = requirement;
  const HistoryCache cache(f, 1);
  std::vector<Tracker> trackers = three_trackers();
  for (Tracker& t : trackers) t.noise = TrackerNoise{1.4 * kArcsec, 13 * kArcsec};
  using K = ObjectiveTerm::Kind;
  const std::vector<ObjectiveTerm> objective =
      state.range(0) ? std::vector<ObjectiveTerm>{{K::accuracy_met, 0, 1.0}}
                     : std::vector<ObjectiveTerm>{{K::mean_t_rel, 0, 1.0}, {K::at_least, 2, 1.0}};
  for (auto _ : state) benchmark::DoNotOptimize(cache.objective(trackers, objective));
  state.SetLabel(state.range(0) ? "accuracy_met" : "mean_t_rel + at_least_2");
  state.counters["tracker_steps_per_s"] = benchmark::Counter(
      3.0 * static_cast<double>(state.iterations() * 8640 * 16), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ObjectiveAccuracy)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// range(1): steps per replication (2 replications): 8640 the default problem (cache-resident),
// 864000 a history far beyond the caches.
void BM_EvaluatePlacementDatasheet(benchmark::State& state) {
  const long which = state.range(0);
  const auto steps = static_cast<std::size_t>(state.range(1));
  const HistoryCache cache(SimulationSetup(datasheet_flight(steps, which == 1 || which == 2)), 1);
  const std::vector<Tracker> trackers = datasheet_trackers(which);
  for (auto _ : state) benchmark::DoNotOptimize(cache.objective(trackers, kDatasheetObjective));
  state.SetLabel(kDatasheetLabels[which]);
  state.counters["tracker_steps_per_s"] = benchmark::Counter(
      3.0 * static_cast<double>(state.iterations() * steps * 2), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluatePlacementDatasheet)
    ->ArgsProduct({{0, 1, 2, 3}, {8640, 864000}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The same placements evaluated in full on the cached history, where the objective above
// counts sky alone: range(1) 0 every count (Sun, Earth, Moon, the joint measures and the
// outages: HistoryCache::evaluate), 1 with the breakdown by attitude mode as `evaluate`
// and the report print it (a tracker at a time, with each step's cause).
void BM_EvaluatePlacementDatasheetFull(benchmark::State& state) {
  const long which = state.range(0);
  const bool breakdown = state.range(1) != 0;
  const HistoryCache cache(SimulationSetup(datasheet_flight(8640, which == 1 || which == 2)), 1);
  const std::vector<Tracker> trackers = datasheet_trackers(which);
  for (auto _ : state)
    benchmark::DoNotOptimize(cache.evaluate(trackers, kDatasheetObjective, breakdown));
  state.SetLabel(std::string(kDatasheetLabels[which]) + (breakdown ? ", by mode" : ""));
  state.counters["tracker_steps_per_s"] = benchmark::Counter(
      3.0 * static_cast<double>(state.iterations() * 8640 * 2), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluatePlacementDatasheetFull)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
