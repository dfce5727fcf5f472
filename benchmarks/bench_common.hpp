#pragma once
// The flight and trackers every benchmark measures: the default problem's
// 500 km SSO (LTAN 10:30, node 337.86 deg) with retargeting, and its three heads.
#include <cstddef>
#include <cstring>
#include <vector>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/tracker.hpp"

namespace stplace::bench {

inline FlightSetup default_flight(std::size_t steps, double step_s = 10) {
  FlightSetup f;
  f.epoch = parse_epoch("2026-03-21T00:00:00Z");
  const double r = f.constants.earth_radius_m + 500e3;
  f.elements = elements_from_radii(r, r);
  f.elements.inclination_rad = sun_synchronous_inclination(r, 0, f.constants);
  f.elements.raan_rad = 337.856 * kDeg;
  f.step_s = step_s;
  f.duration_s = static_cast<double>(steps) * step_s;
  f.replications = 2;
  return f;
}

inline std::vector<Tracker> three_trackers() {
  return {{"ST1", boresight_from_az_el(-90 * kDeg, 20 * kDeg), 35 * kDeg, 20 * kDeg, 0},
          {"ST2", boresight_from_az_el(-40 * kDeg, 40 * kDeg), 35 * kDeg, 20 * kDeg, 0},
          {"ST3", boresight_from_az_el(-140 * kDeg, 40 * kDeg), 35 * kDeg, 20 * kDeg, 0}};
}

// Streaming reads: sums over eight independent vector accumulators, so that the
// loop is bound by loads and not by the adds' latency. One template inlined into
// each instruction set's wrapper; the AVX2 one reads 32 bytes an instruction, as
// the AVX2 kernels do. (Measured here: faster than AVX-512 loads for one stream
// from DRAM, 43 against 30 GB/s best-of-10, so it is the reader the kernels are
// set against.)
using V4 = float __attribute__((vector_size(16)));
using V8 = float __attribute__((vector_size(32)));
template <typename V>
[[gnu::always_inline]] inline float sum_lanes(const float* data, std::size_t n) {
  constexpr std::size_t kLanes = sizeof(V) / sizeof(float), kAccumulators = 8;
  V acc[kAccumulators] = {};
  for (std::size_t i = 0; i + kLanes * kAccumulators <= n; i += kLanes * kAccumulators)
    for (std::size_t j = 0; j < kAccumulators; ++j) {
      V x;
      std::memcpy(&x, data + i + j * kLanes, sizeof(V));  // an unaligned vector load
      acc[j] += x;
    }
  V total = acc[0];
  for (std::size_t j = 1; j < kAccumulators; ++j) total += acc[j];
  float out = 0;
  for (std::size_t l = 0; l < kLanes; ++l) out += total[l];
  return out;
}
inline float sum_sse2(const float* data, std::size_t n) {
  return sum_lanes<V4>(data, n);
}
#if defined(__x86_64__)
__attribute__((target("avx2"))) inline float sum_avx2(const float* data, std::size_t n) {
  return sum_lanes<V8>(data, n);
}
#endif

inline bool have_avx2() {  // the kernels' own CPU check
  return best_simd_path() >= SimdPath::avx2;
}

/// The streaming read of BM_StreamingRead: AVX2 loads where the CPU has them.
inline float streaming_sum(const float* data, std::size_t n) {
#if defined(__x86_64__)
  if (have_avx2()) return sum_avx2(data, n);
#endif
  return sum_sse2(data, n);
}

}  // namespace stplace::bench
