#pragma once
// Attitude modes and the attitude they command (docs/model.md sections 5 and 6).
//
// Frames: I inertial; L orbital nadir-pointing (z_L = -r/|r| nadir,
// y_L = -h/|h| minus the orbit normal, x_L = y_L x z_L along-track);
// B body, equal to L in the reference attitude (+Z_B the telescope boresight
// at nadir). dcm_LB's columns are the body axes written in L, so
// v_L = dcm_LB v_B and v_B = dcm_LB^T v_L.
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/dynamics/slew.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

enum class AttitudeMode : std::uint8_t { imaging, eclipse, sun_pointing, nadir };

/// "imaging", "eclipse", "sun_pointing" or "nadir".
std::string_view mode_name(AttitudeMode mode);

/// The operations profile (problem file `attitude`).
struct AttitudeProfile {
  bool imaging = true;                       ///< false: never in the imaging mode
  double min_sun_elevation_rad = 10 * kDeg;  ///< h_min: imaging when r_hat . S >= sin(h_min)
  double max_off_nadir_rad = 30 * kDeg;      ///< rho_max of the retarget draw; 0 = pure nadir
  double retarget_interval_s = 60;           ///< 0 draws only on entry to the imaging zone
  bool sun_pointing = true;                  ///< false: nadir outside imaging and eclipse
  Vec3 panel_normal_B{0, 0, -1};             ///< unit; turned exactly onto the Sun
  Vec3 secondary_B{1, 0, 0};                 ///< unit; brought closest to x_L
  /// Finite rest-to-rest slews between commanded attitudes (docs/model.md 14); absent: every
  /// change of command is instantaneous, as before.
  std::optional<SlewLimits> slew;
  /// Yaw steering (docs/model.md 19): imaging, eclipse and nadir refer to the yaw-steered
  /// frame Y instead of L; `earth_rotation_rad_s` is the Earth's rate about z_I.
  bool yaw_steering = false;
  double earth_rotation_rad_s = 7.2921150e-5;
};

/// The L frame's axes written in I, from the inertial state.
/// Inline: it runs every step of every flight.
inline Mat3 dcm_IL(const StateVector& state_I) {
  const Vec3 z = -1.0 * normalized(state_I.r_m);
  const Vec3 y = -1.0 * normalized(cross(state_I.r_m, state_I.v_m_s));
  Mat3 m;
  m.col[0] = cross(y, z);
  m.col[1] = y;
  m.col[2] = z;
  return m;
}

/// The yaw-steered frame Y (docs/model.md 19) as {cos psi, sin psi}, psi the angle from x_L
/// to x_Y about z_L (nadir): x_Y is the direction of w = v - omega_E z_I x r (the velocity
/// over the Earth turning at omega_E rad/s about z_I) in L's horizontal plane, so that the
/// along-track body axis follows the ground track. {1, 0} (x_Y = x_L) where that projection
/// vanishes. dcm_il: L's axes in I (dcm_IL). Inline: every step of a yaw-steered flight,
/// in the step form and the block form alike (the same bits).
inline std::array<double, 2> yaw_steering_cs(const StateVector& state_I, const Mat3& dcm_il,
                                             double earth_rotation_rad_s) {
  const Vec3 r = state_I.r_m;
  const Vec3 w = state_I.v_m_s - Vec3{-earth_rotation_rad_s * r.y, earth_rotation_rad_s * r.x, 0};
  const double x = dot(dcm_il.col[0], w), y = dot(dcm_il.col[1], w);
  const double h = std::sqrt(x * x + y * y);
  const bool along = h > 0.0;
  return {along ? x / h : 1.0, along ? y / h : 0.0};
}

/// dcm_LY of the yaw-steered frame, {cos psi, sin psi} from yaw_steering_cs: a turn about
/// z_L, columns x_Y = (c, s, 0), y_Y = z_L x x_Y = (-s, c, 0), z_Y = z_L.
inline Mat3 dcm_LY(const std::array<double, 2>& cs) {
  Mat3 m;
  m.col[0] = {cs[0], cs[1], 0.0};
  m.col[1] = {-cs[1], cs[0], 0.0};
  m.col[2] = {0.0, 0.0, 1.0};
  return m;
}

/// Imaging attitude: dcm_LB = Ry(pitch) Rx(roll), active rotations (docs/model.md 6.1).
Mat3 dcm_LB_imaging(double pitch_rad, double roll_rad);

/// Sun-pointing attitude by TRIAD (docs/model.md 6.3): panel_normal_B onto sun_L
/// exactly, secondary_B as close as possible to x_L (y_L when the Sun is
/// along x_L). Both body vectors unit and not parallel; sun_L unit.
Mat3 dcm_LB_sun_pointing(Vec3 sun_L, Vec3 panel_normal_B, Vec3 secondary_B);
/// The body half of that TRIAD, constant for a profile: columns panel_normal_B,
/// unit(panel_normal_B x secondary_B) and their cross product, in B.
Mat3 sun_pointing_body_triad(Vec3 panel_normal_B, Vec3 secondary_B);
/// dcm_LB_sun_pointing with the body triad computed once (the flight's form,
/// inline because it runs every sun-pointing step): triad_L(sun_L, x_L) triad_B^T.
inline Mat3 dcm_LB_sun_pointing(Vec3 sun_L, const Mat3& body_triad) {
  const Vec3 a = normalized(sun_L);
  // x_L, or y_L when the Sun is along x_L; a select, not a branch, so that the history
  // build's vector pass (flight.cpp) runs this same function over many steps at once.
  const bool along_x = !(norm(cross(a, Vec3{1, 0, 0})) < 1e-9);
  const Vec3 along{along_x ? 1.0 : 0.0, along_x ? 0.0 : 1.0, 0.0};
  const Vec3 b = normalized(cross(a, along));
  const Vec3 c = cross(a, b);
  const Mat3& t = body_triad;
  Mat3 m;
  m.col[0] = t.col[0].x * a + t.col[1].x * b + t.col[2].x * c;
  m.col[1] = t.col[0].y * a + t.col[1].y * b + t.col[2].y * c;
  m.col[2] = t.col[0].z * a + t.col[1].z * b + t.col[2].z * c;
  return m;
}

/// The imaging-zone test: the sub-satellite point sees the Sun at least
/// h_min above its horizon (spherical Earth): r_hat . S >= sin(h_min).
inline bool in_imaging_zone(Vec3 r_hat_I, Vec3 sun_I, double min_sun_elevation_rad) {
  return dot(r_hat_I, sun_I) >= std::sin(min_sun_elevation_rad);
}

}  // namespace stplace
