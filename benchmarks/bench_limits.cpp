// The machine's own limits, measured in the same run as stplace's kernels, so each
// kernel can be stated as a fraction of the limit it is bound by; and a deliberately
// naive baseline, so the gain of each technique is visible. Run: scripts/bench.
#include <cmath>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/tracker.hpp"

using namespace stplace;

namespace {

using bench::have_avx2;
using bench::sum_avx2;
using bench::sum_sse2;

// Streaming read bandwidth over arrays as large as the histories the kernels read:
// BM_EvaluatePlacement's (2 x 8640, 2 x 864000 and 2 x 3153600 steps x 31 bytes:
// cache-resident, about the L3 size, and far beyond it), the default problem's
// (8640 x 16 steps) and a 1 s one's; range(1) 1 = AVX2 loads. With two
// threads each reads its own array: the machine's total.
void BM_StreamingRead(benchmark::State& state) {
  const bool avx2 = state.range(1) == 1;
  if (avx2 && !have_avx2()) {
    state.SkipWithError("no AVX2");
    return;
  }
  const std::size_t n = static_cast<std::size_t>(state.range(0)) / sizeof(float);
  std::vector<float> data(n, 1.0f);
  for (auto _ : state) {
#if defined(__x86_64__)
    benchmark::DoNotOptimize(avx2 ? sum_avx2(data.data(), n) : sum_sse2(data.data(), n));
#else
    benchmark::DoNotOptimize(sum_sse2(data.data(), n));
#endif
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
  state.SetLabel(avx2 ? "avx2" : "sse2");
}
BENCHMARK(BM_StreamingRead)
    ->ArgsProduct({{2 * 8640 * 31, 8640 * 16 * 31, 2 * 864000 * 31, 86400 * 16 * 31,
                    2 * 3153600 * 31},
                   {0, 1}})
    ->Threads(1)
    ->Threads(2)
    ->UseRealTime();

// Peak single-precision arithmetic, no FMA (as in stplace's kernels): kChains
// independent multiply chains and as many independent add chains, interleaved
// and held in registers, so that every multiply and add unit has work every
// cycle and none waits on a result (kChains >= latency x units of each kind).
// Every operation counts one FLOP a lane. Inlined into each instruction set's
// wrapper below, so the same source compiles to SSE2, AVX2 and AVX-512.
// (The earlier version, a = a * m + x * c, counted x * c, which the compiler
// hoists out of the loop, and waited on each chain's multiply-add latency.)
template <typename V, int kChains>
[[gnu::always_inline]] inline float peak_chains(int rounds) {
  constexpr int kLanes = static_cast<int>(sizeof(V) / sizeof(float));
  V x;
  for (int i = 0; i < kLanes; ++i) x[i] = 1.0f + 0.01f * static_cast<float>(i);
  V mul[kChains], add[kChains];
  for (int i = 0; i < kChains; ++i) {
    mul[i] = x + static_cast<float>(i);
    add[i] = x - static_cast<float>(i);
  }
  const V m = x * 0.0f + 0.999999f, c = x * 0.0f + 1e-7f;
  for (int r = 0; r < rounds; ++r)
    for (int i = 0; i < kChains; ++i) {
      mul[i] = mul[i] * m;
      add[i] = add[i] + c;
    }
  V total = mul[0] + add[0];
  for (int i = 1; i < kChains; ++i) total += mul[i] + add[i];
  float out = 0;
  for (int i = 0; i < kLanes; ++i) out += total[i];
  return out;
}
using bench::V4;
using bench::V8;
using V16 = float __attribute__((vector_size(64)));
constexpr int kChains16 = 7;   ///< 14 chains + 2 constants in SSE2's and AVX2's 16 registers
constexpr int kChains32 = 14;  ///< AVX-512 has 32 registers
float peak_sse2(int rounds) {
  return peak_chains<V4, kChains16>(rounds);
}
#if defined(__x86_64__)
__attribute__((target("avx2"))) float peak_avx2(int rounds) {
  return peak_chains<V8, kChains16>(rounds);
}
// The same 256-bit operations with AVX-512VL's 32 registers, so that twice the
// chains cover the units' latency (on this project's Zen machines seven chains a
// kind left them waiting: 90 against 112 GFLOP/s); used where the CPU has them.
__attribute__((target("avx2,avx512f,avx512vl"))) float peak_avx2_wide(int rounds) {
  return peak_chains<V8, kChains32>(rounds);
}
// Where the CPU splits 512-bit operations into two 256-bit halves (AMD Zen 4)
// this peak is AVX2's; on CPUs with full-width units, twice that.
__attribute__((target("avx512f"))) float peak_avx512(int rounds) {
  return peak_chains<V16, kChains32>(rounds);
}
#endif

// range(0): 0 SSE2, 1 AVX2 (256-bit operations), 2 AVX-512 (as SimdPath minus one).
void BM_PeakFlops(benchmark::State& state) {
  const auto path = static_cast<SimdPath>(state.range(0) + 1);
  if (best_simd_path() < path) {
    state.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  const int rounds = 10000;
  const bool wide = best_simd_path() == SimdPath::avx512;  // 32 registers for the AVX2 chains
  for (auto _ : state) {
#if defined(__x86_64__)
    benchmark::DoNotOptimize(path == SimdPath::avx512 ? peak_avx512(rounds)
                             : path != SimdPath::avx2 ? peak_sse2(rounds)
                             : wide                   ? peak_avx2_wide(rounds)
                                                      : peak_avx2(rounds));
#else
    benchmark::DoNotOptimize(peak_sse2(rounds));
#endif
  }
  const double lanes = path == SimdPath::avx512 ? 16 : path == SimdPath::avx2 ? 8 : 4;
  const double chains =
      path == SimdPath::avx512 || (path == SimdPath::avx2 && wide) ? kChains32 : kChains16;
  state.counters["flops"] =
      benchmark::Counter(2 * chains * lanes * rounds * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.SetLabel(std::string(simd_path_name(path)) +
                 (path == SimdPath::avx2 && wide ? ", 32 registers" : ""));
}
BENCHMARK(BM_PeakFlops)->Arg(0)->Arg(1)->Arg(2);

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
  const auto path = static_cast<SimdPath>(state.range(1));
  if (set_simd_path(path) != path) {
    state.SkipWithError("this CPU lacks the SIMD path");
    return;
  }
  state.SetLabel(std::string(simd_path_name(path)));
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
    evaluate_directions(h, t, f.constants.earth_radius_m, {x, y, z}, nullptr,
                        {sky.data(), sun.data(), earth.data(), masked.data()});
    benchmark::DoNotOptimize(sky.data());
  }
  state.counters["direction_steps_per_s"] =
      benchmark::Counter(static_cast<double>(D) * 8640.0 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  // Per direction-step: 6 multiplies, 4 adds, 2 compares (the rest is integer work).
  state.counters["flops"] = benchmark::Counter(
      12.0 * static_cast<double>(D) * 8640.0 * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MapKernel)->ArgsProduct({{256, 4096}, {0, 1, 2, 3}});

}  // namespace

BENCHMARK_MAIN();
