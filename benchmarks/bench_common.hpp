#pragma once
// The flight and trackers every benchmark measures: the default problem's
// 500 km SSO (LTAN 10:30, node 337.86 deg) with retargeting, and its three heads.
#include <cstddef>
#include <vector>

#include "stplace/flight.hpp"
#include "stplace/orbit.hpp"
#include "stplace/tracker.hpp"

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

// Sums of eight independent lanes: bound by loads, not by the add latency. The
// AVX2 copy reads 32 bytes an instruction, as the AVX2 kernels do.
inline float sum_sse2(const float* data, std::size_t n) {
  float s[8] = {};
  for (std::size_t i = 0; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) s[j] += data[i + static_cast<std::size_t>(j)];
  return s[0] + s[1] + s[2] + s[3] + s[4] + s[5] + s[6] + s[7];
}
#if defined(__x86_64__)
__attribute__((target("avx2"))) inline float sum_avx2(const float* data, std::size_t n) {
  float s[16] = {};
  for (std::size_t i = 0; i + 16 <= n; i += 16)
    for (int j = 0; j < 16; ++j) s[j] += data[i + static_cast<std::size_t>(j)];
  float total = 0;
  for (float x : s) total += x;
  return total;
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
