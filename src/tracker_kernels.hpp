#pragma once
// The tracker tests' kernels, shared by src/tracker.cpp (scalar and SSE2) and
// src/tracker_simd.cpp (AVX2, chosen at run time where the CPU has it). Every
// variant does the same IEEE single-precision operations in the same order,
// lane by lane (no FMA anywhere), so every variant makes the same decisions.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "stplace/tracker.hpp"

namespace stplace::kernels {

using stplace::TrackerTest;

// Steps [begin, end) one at a time: the reference form of the tests, and the
// tail of the SIMD loop. The SIMD loop below does the same IEEE operations in
// the same order, lane by lane, so both give the same flags bit for bit.
template <bool kCauses>
void tracker_scalar(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                    const TrackerTest& c, std::uint8_t* sky_out, std::uint8_t* cause_out,
                    TrackerCounts& counts) {
  for (std::size_t k = begin; k < end; ++k) {
    const float to_sun = c.ex * h.sun_x[k] + c.ey * h.sun_y[k] + c.ez * h.sun_z[k];
    const float to_nadir = c.ex * h.nadir_x[k] + c.ey * h.nadir_y[k] + c.ez * h.nadir_z[k];
    const float sin_rho = std::min(1.0f, c.limb_radius * h.inv_radius_per_m[k]);
    const float cos_rho = std::sqrt(std::max(0.0f, 1.0f - sin_rho * sin_rho));
    const float cos_limit = cos_rho * c.cos_extra - sin_rho * c.sin_extra;  // cos(rho_E + extra)
    const std::uint8_t blinded =
        static_cast<std::uint8_t>(to_sun >= c.cos_sun) & h.sun_can_blind[k];
    const std::uint8_t blocked = to_nadir > cos_limit;
    const std::uint8_t clear = static_cast<std::uint8_t>(1u ^ (blinded | blocked));
    counts.sun += blinded;
    counts.earth += blocked;
    counts.sky += clear;
    sky_out[k - begin] = clear;
    if constexpr (kCauses)
      cause_out[k - begin] = static_cast<std::uint8_t>(blinded | (blocked << 1));
  }
}

// The steps [k, end) of a tile [begin, end) that the fused SIMD kernels leave
// over (fewer than a vector), one step at a time: c_k into coverage, the
// counts, and with at_least not null the bit rows of those steps.
inline void fused_tail(const AttitudeHistory& h, std::size_t begin, std::size_t k, std::size_t end,
                       const TrackerTest* tests, std::size_t T, std::uint8_t* coverage,
                       TrackerCounts* counts, std::uint64_t* at_least) {
  for (std::size_t j = k; j < end; ++j) {
    std::uint8_t c_k = 0;
    for (std::size_t t = 0; t < T; ++t) {
      std::uint8_t clear = 0;
      tracker_scalar<false>(h, j, j + 1, tests[t], &clear, nullptr, counts[t]);
      c_k = static_cast<std::uint8_t>(c_k + clear);
    }
    coverage[j - begin] = c_k;
  }
  if (at_least) set_at_least_bits(coverage, k - begin, end - begin, T, at_least);
}

// One tile of steps laid out for the map kernel: the step data copied
// contiguously, padded to whole groups of sixteen (AVX-512's vector), with the Earth limit
// cos(rho_E + extra) and the Sun threshold (cos s where the Sun can blind, +inf where it cannot)
// worked out once for every direction. Padding steps can neither blind nor
// block, and are masked out.
struct MapTile {
  static constexpr std::size_t kCapacity = kTileSteps;
  alignas(64) float sx[kCapacity], sy[kCapacity], sz[kCapacity];
  alignas(64) float nx[kCapacity], ny[kCapacity], nz[kCapacity];
  alignas(64) float cos_limit[kCapacity], sun_threshold[kCapacity];
  alignas(64) std::int32_t mask[kCapacity];  // -1 where the gain mask is set
  std::size_t steps = 0, padded = 0;

  void fill(const AttitudeHistory& h, std::size_t begin, std::size_t end, const TrackerTest& c,
            const std::uint8_t* gain_mask) {
    steps = end - begin;
    padded = (steps + 15) / 16 * 16;
    const float inf = std::numeric_limits<float>::infinity();
    for (std::size_t j = 0; j < padded; ++j) {
      if (j >= steps) {
        sx[j] = sy[j] = sz[j] = nx[j] = ny[j] = nz[j] = 0.0f;
        cos_limit[j] = sun_threshold[j] = inf;
        mask[j] = 0;
        continue;
      }
      const std::size_t k = begin + j;
      sx[j] = h.sun_x[k], sy[j] = h.sun_y[k], sz[j] = h.sun_z[k];
      nx[j] = h.nadir_x[k], ny[j] = h.nadir_y[k], nz[j] = h.nadir_z[k];
      // tracker_scalar's expressions, so that every decision is evaluate_tracker's.
      const float sin_rho = std::min(1.0f, c.limb_radius * h.inv_radius_per_m[k]);
      const float cos_rho = std::sqrt(std::max(0.0f, 1.0f - sin_rho * sin_rho));
      cos_limit[j] = cos_rho * c.cos_extra - sin_rho * c.sin_extra;
      sun_threshold[j] = h.sun_can_blind[k] ? c.cos_sun : inf;  // e . S >= inf never holds
      mask[j] = gain_mask && gain_mask[k] ? -1 : 0;
    }
  }
};

/// AVX2 variants (src/tracker_simd.cpp); call only where simd_path() is avx2
/// or better.
/// Every tracker of a placement in one pass over steps [begin, end) (at most
/// 64 trackers; limit_as_previous[t]: tracker t has tracker t - 1's Earth
/// limit): adds counts[t], writes c_k to coverage[0 .. end - begin) and, with
/// at_least not null, its bit rows (zeroed by the caller; evaluate_trackers).
void trackers_avx2(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                   const TrackerTest* tests, const std::uint8_t* limit_as_previous, std::size_t T,
                   std::uint8_t* coverage, TrackerCounts* counts, bool sky_only,
                   std::uint64_t* at_least);
/// The same with AVX-512 (F, BW, VL); call only where simd_path() is avx512.
void trackers_avx512(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                     const TrackerTest* tests, const std::uint8_t* limit_as_previous, std::size_t T,
                     std::uint8_t* coverage, TrackerCounts* counts, bool sky_only,
                     std::uint64_t* at_least);
/// Every direction over one map tile: adds the counts of direction d to
/// sky[d], sun[d], earth[d] and masked[d] (masked only with `with_mask`).
void directions_avx2(const MapTile& tile, bool with_mask, const float* dir_x, const float* dir_y,
                     const float* dir_z, std::size_t directions, std::uint32_t* sky,
                     std::uint32_t* sun, std::uint32_t* earth, std::uint32_t* masked);
/// The same with AVX-512 (F); call only where simd_path() is avx512.
void directions_avx512(const MapTile& tile, bool with_mask, const float* dir_x, const float* dir_y,
                       const float* dir_z, std::size_t directions, std::uint32_t* sky,
                       std::uint32_t* sun, std::uint32_t* earth, std::uint32_t* masked);

}  // namespace stplace::kernels
