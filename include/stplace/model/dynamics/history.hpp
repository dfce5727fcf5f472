#pragma once
// The attitude history: one replication's flight reduced to what the trackers' tests read,
// step by step (docs/model.md sections 7 and 9; docs/performance.md, "History build").
// It does not depend on where trackers are mounted: flown once, every placement is
// evaluated on it.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

/// Per-step geometry in body axes, structure of arrays, single precision:
/// all that a tracker test needs, for every step of one replication.
struct AttitudeHistory {
  std::size_t steps = 0;
  std::vector<float> sun_x, sun_y, sun_z;        ///< unit Sun direction in B
  std::vector<float> nadir_x, nadir_y, nadir_z;  ///< unit nadir direction in B
  std::vector<float> inv_radius_per_m;           ///< 1 / |r|, 1/m
  /// The Moon (empty unless setup.moon.enabled): unit direction from the satellite in B,
  /// (0, 0, 0) where it cannot blind (hidden by the Earth, or dimmer than every
  /// tracker's moon_min_illumination), and its illuminated fraction.
  std::vector<float> moon_x, moon_y, moon_z, moon_illumination;
  /// The relays (FlightSetup::relays): relay j's unit direction from the satellite in B
  /// at step k is element j * relay_stride + k of each; (0, 0, 0) where the Earth hides it.
  std::vector<float> relay_x, relay_y, relay_z;
  std::size_t relay_stride = 0;  ///< the steps allocated (a tile's capacity)
  /// The parts on drives (FlightSetup::parts): part p's tabulated angle index at step k is
  /// element p * part_stride + k (PartDrive::table_index). Empty without parts.
  std::vector<std::uint16_t> part_index;
  std::vector<float> part_angle_rad;  ///< the same steps' drive angles, rad (panels on parts)
  std::size_t part_stride = 0;        ///< the steps allocated (a tile's capacity)
  /// The devices' rays (FlightSetup::rays): ray r at step k is element r * part_stride + k,
  /// 1 where it meets the structure. Empty without rays.
  std::vector<std::uint8_t> ray_blocked;
  /// The attitude in J2000 axes for the star test (docs/model.md 21; empty without it):
  /// C_JB = P^T C_IL C_LB, P the precession at the replication's start (eraPmat06), 9
  /// doubles a step, column after column (a body vector e is e.x col0 + e.y col1 + e.z col2):
  /// element r of step k at r * star_stride + k (nine rows, so that the kernels load
  /// steps into lanes).
  std::vector<double> star_dcm;
  std::size_t star_stride = 0;  ///< the steps allocated (a tile's capacity)
  /// |omega_B|, the inertial body rate, rad/s (empty unless setup.body_rate).
  std::vector<float> rate_rad_s;
  /// 1 inside a slew (empty without attitude.slew).
  std::vector<std::uint8_t> slewing;
  std::vector<std::uint8_t>
      sun_can_blind;                  ///< 1 unless eclipse hides the Sun (per the eclipse rule)
  std::vector<std::uint8_t> eclipse;  ///< 1 in the physical shadow
  std::vector<AttitudeMode> mode;
};

/// Stores C_JB (AttitudeHistory::star_dcm) as step k of h: its columns into the nine rows.
void store_star_dcm(AttitudeHistory& h, std::size_t k, const Mat3& c_jb);

/// A history of `steps` steps, allocated, not yet filled.
AttitudeHistory allocate_history(std::size_t steps, bool with_moon = false, bool with_rate = false,
                                 bool with_slews = false, std::size_t relays = 0,
                                 std::size_t parts = 0, std::size_t rays = 0,
                                 bool with_stars = false);

}  // namespace stplace
