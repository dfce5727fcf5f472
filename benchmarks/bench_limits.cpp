// The machine's own limits, measured in the same run as stplace's kernels, so each
// kernel can be stated as a fraction of the limit it is bound by; and a deliberately
// naive baseline, so the gain of each technique is visible. Run: scripts/bench.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "stplace/flight.hpp"
#include "stplace/orbit.hpp"
#include "stplace/tracker.hpp"

#include "bench_common.hpp"

using namespace stplace;

namespace {

// Streaming read bandwidth over an array as large as a one-day, 10 s, 16-replication
// history (8640 x 16 steps x 32 bytes = 4.4 MB), and as large as a 1 s one (44 MB).
void BM_StreamingRead(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0)) / sizeof(float);
  std::vector<float> data(n, 1.0f);
  for (auto _ : state) {
    // Eight independent sums: the loop is bound by loads, not by the add latency.
    float s[8] = {};
    for (std::size_t i = 0; i + 8 <= n; i += 8)
      for (int j = 0; j < 8; ++j) s[j] += data[i + static_cast<std::size_t>(j)];
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_StreamingRead)->Arg(8640 * 16 * 32)->Arg(86400 * 16 * 32);

// Peak single-precision arithmetic on this build's instruction set (baseline x86-64:
// SSE2, 4 floats a vector, no FMA): many independent multiply-add chains.
void BM_PeakFlops(benchmark::State& state) {
  constexpr int kLanes = 64;
  float a[kLanes], b[kLanes];
  for (int i = 0; i < kLanes; ++i) a[i] = 1.0f + 1e-7f * static_cast<float>(i), b[i] = 0.0f;
  const float m = 0.999999f, c = 1e-7f;
  const int rounds = 1000;
  for (auto _ : state) {
    for (int r = 0; r < rounds; ++r)
      for (int i = 0; i < kLanes; ++i) b[i] = b[i] * m + a[i] * c;
    benchmark::DoNotOptimize(b);
  }
  // Two multiplies and one add per lane per round.
  state.counters["flops"] = benchmark::Counter(
      3.0 * kLanes * rounds * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PeakFlops);

// The naive way: no cached history, double precision, one tracker at a time, the
// attitude recomputed per evaluation, no threads, acos angles.
void BM_NaiveEvaluation(benchmark::State& state) {
  FlightSetup f = bench::default_flight(8640);
  f.replications = 1;
  std::vector<Vec3> trackers;
  for (const Tracker& t : bench::three_trackers()) trackers.push_back(t.boresight_B);
  for (auto _ : state) {
    std::size_t sky = 0;
    for (const Vec3& e : trackers) {
      Flight flight(f, 0);
      for (std::size_t k = 0; k < f.steps(); ++k) {
        const FlightStep s = flight.next();
        const double rho = std::asin(f.constants.earth_radius_m / norm(s.state_I.r_m));
        const bool sun = std::acos(dot(e, s.sun_B)) <= 35 * kDeg && !s.eclipse;
        const bool earth = std::acos(dot(e, s.nadir_B)) < rho + 20 * kDeg;
        sky += !sun && !earth;
      }
    }
    benchmark::DoNotOptimize(sky);
  }
  state.counters["tracker_steps_per_s"] = benchmark::Counter(
      3.0 * 8640 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NaiveEvaluation)->Unit(benchmark::kMillisecond);

// The map kernel: 256 directions per pass over one replication's cached history.
void BM_MapKernel(benchmark::State& state) {
  const FlightSetup f = bench::default_flight(8640);
  const AttitudeHistory h = build_history(f, 0);
  const std::size_t D = static_cast<std::size_t>(state.range(0));
  std::vector<float> x(D), y(D), z(D);
  for (std::size_t d = 0; d < D; ++d) {
    const Vec3 e = boresight_from_az_el(static_cast<double>(d) * 0.7, 0.3);
    x[d] = static_cast<float>(e.x), y[d] = static_cast<float>(e.y), z[d] = static_cast<float>(e.z);
  }
  std::vector<std::uint32_t> sky(D), sun(D), earth(D), masked(D);
  const Tracker t{"T", {1, 0, 0}, 35 * kDeg, 20 * kDeg, 0};
  for (auto _ : state) {
    evaluate_directions(h, t, f.constants.earth_radius_m, x, y, z, nullptr, sky.data(), sun.data(),
                        earth.data(), masked.data());
    benchmark::DoNotOptimize(sky.data());
  }
  state.counters["direction_steps_per_s"] =
      benchmark::Counter(static_cast<double>(D) * 8640.0 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MapKernel)->Arg(256)->Arg(4096);

}  // namespace

BENCHMARK_MAIN();
