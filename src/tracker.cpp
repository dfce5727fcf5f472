#include "stplace/tracker.hpp"

#include <algorithm>
#include <cmath>

namespace stplace {

Vec3 boresight_from_az_el(double az, double el) {
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}

void az_el_from_boresight(Vec3 e, double& az, double& el) {
  az = std::atan2(e.y, e.x);
  el = std::atan2(-e.z, std::hypot(e.x, e.y));
}

namespace {

// The tests of one tracker on steps [begin, end): one pass, no branches, so
// that the compiler vectorises it (float lanes, byte outputs).
template <bool kCauses>
TrackerCounts tracker_kernel(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                             const Tracker& tracker, double earth_radius_m,
                             std::uint8_t* __restrict sky_out, std::uint8_t* __restrict cause_out) {
  const auto ex = static_cast<float>(tracker.boresight_B.x);
  const auto ey = static_cast<float>(tracker.boresight_B.y);
  const auto ez = static_cast<float>(tracker.boresight_B.z);
  const auto cos_sun = static_cast<float>(std::cos(tracker.sun_half_angle_rad));
  const auto cos_extra = static_cast<float>(std::cos(tracker.earth_extra_rad));
  const auto sin_extra = static_cast<float>(std::sin(tracker.earth_extra_rad));
  const auto limb_radius = static_cast<float>(earth_radius_m + tracker.atmosphere_m);
  const float* __restrict sx = h.sun_x.data() + begin;
  const float* __restrict sy = h.sun_y.data() + begin;
  const float* __restrict sz = h.sun_z.data() + begin;
  const float* __restrict nx = h.nadir_x.data() + begin;
  const float* __restrict ny = h.nadir_y.data() + begin;
  const float* __restrict nz = h.nadir_z.data() + begin;
  const float* __restrict inv_r = h.inv_radius_per_m.data() + begin;
  const std::uint8_t* __restrict can_blind = h.sun_can_blind.data() + begin;
  const std::size_t n = end - begin;

  std::uint32_t sky = 0, sun = 0, earth = 0;  // n <= 2^32 - 1: callers go tile by tile
  for (std::size_t k = 0; k < n; ++k) {
    const float to_sun = ex * sx[k] + ey * sy[k] + ez * sz[k];
    const float to_nadir = ex * nx[k] + ey * ny[k] + ez * nz[k];
    const float sin_rho = std::min(1.0f, limb_radius * inv_r[k]);
    const float cos_rho = std::sqrt(std::max(0.0f, 1.0f - sin_rho * sin_rho));
    const float cos_limit = cos_rho * cos_extra - sin_rho * sin_extra;  // cos(rho_E + extra)
    const std::uint8_t blinded = static_cast<std::uint8_t>(to_sun >= cos_sun) & can_blind[k];
    const std::uint8_t blocked = to_nadir > cos_limit;
    const std::uint8_t clear = static_cast<std::uint8_t>(1u ^ (blinded | blocked));
    sun += blinded;
    earth += blocked;
    sky += clear;
    sky_out[k] = clear;
    if constexpr (kCauses) cause_out[k] = static_cast<std::uint8_t>(blinded | (blocked << 1));
  }
  return {sky, sun, earth};
}

}  // namespace

TrackerCounts evaluate_tracker(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                               const Tracker& tracker, double earth_radius_m, std::uint8_t* sky_out,
                               std::uint8_t* cause_out) {
  if (cause_out)
    return tracker_kernel<true>(h, begin, end, tracker, earth_radius_m, sky_out, cause_out);
  return tracker_kernel<false>(h, begin, end, tracker, earth_radius_m, sky_out, nullptr);
}

TrackerCounts evaluate_tracker(const AttitudeHistory& h, const Tracker& tracker,
                               double earth_radius_m, std::uint8_t* sky_out,
                               std::uint8_t* cause_out) {
  TrackerCounts total;
  std::uint8_t scratch[kTileSteps];
  for (std::size_t begin = 0; begin < h.steps; begin += kTileSteps) {
    const std::size_t end = std::min(h.steps, begin + kTileSteps);
    const TrackerCounts c = evaluate_tracker(h, begin, end, tracker, earth_radius_m,
                                             sky_out ? sky_out + begin : scratch,
                                             cause_out ? cause_out + begin : nullptr);
    total.sky += c.sky;
    total.sun += c.sun;
    total.earth += c.earth;
  }
  return total;
}

void evaluate_directions(const AttitudeHistory& h, const Tracker& tracker, double earth_radius_m,
                         std::span<const float> dir_x, std::span<const float> dir_y,
                         std::span<const float> dir_z, const std::uint8_t* mask, std::uint32_t* sky,
                         std::uint32_t* sun, std::uint32_t* earth, std::uint32_t* masked) {
  const auto cos_sun = static_cast<float>(std::cos(tracker.sun_half_angle_rad));
  const auto cos_extra = static_cast<float>(std::cos(tracker.earth_extra_rad));
  const auto sin_extra = static_cast<float>(std::sin(tracker.earth_extra_rad));
  const auto limb_radius = static_cast<float>(earth_radius_m + tracker.atmosphere_m);
  const std::size_t n = dir_x.size();
  const float* ex = dir_x.data();
  const float* ey = dir_y.data();
  const float* ez = dir_z.data();
  // Tiles of directions small enough for L1: each tile streams the history once.
  constexpr std::size_t kTile = 256;
  for (std::size_t start = 0; start < n; start += kTile) {
    const std::size_t end = std::min(n, start + kTile);
    for (std::size_t k = 0; k < h.steps; ++k) {
      const float sx = h.sun_x[k], sy = h.sun_y[k], sz = h.sun_z[k];
      const float nx = h.nadir_x[k], ny = h.nadir_y[k], nz = h.nadir_z[k];
      const float sin_rho = std::min(1.0f, limb_radius * h.inv_radius_per_m[k]);
      const float cos_rho = std::sqrt(std::max(0.0f, 1.0f - sin_rho * sin_rho));
      const float cos_limit = cos_rho * cos_extra - sin_rho * sin_extra;
      const std::uint32_t can_blind = h.sun_can_blind[k];
      const std::uint32_t in_mask = mask ? mask[k] : 0u;
      for (std::size_t d = start; d < end; ++d) {
        const float to_sun = ex[d] * sx + ey[d] * sy + ez[d] * sz;
        const float to_nadir = ex[d] * nx + ey[d] * ny + ez[d] * nz;
        const std::uint32_t blinded = static_cast<std::uint32_t>(to_sun >= cos_sun) & can_blind;
        const std::uint32_t blocked = to_nadir > cos_limit;
        const std::uint32_t clear = 1u ^ (blinded | blocked);
        sun[d] += blinded;
        earth[d] += blocked;
        sky[d] += clear;
        masked[d] += clear & in_mask;
      }
    }
  }
}

}  // namespace stplace
