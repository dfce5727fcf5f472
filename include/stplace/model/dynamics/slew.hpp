#pragma once
// Rest-to-rest eigen-axis slews (docs/model.md section 14): the bang-coast-bang
// profile of the angle turned, the rotation between two attitudes as an angle
// about a body axis, the attitudes along the slew, and the body rate; the
// flight (flight.hpp) flies them, tested here against closed forms.
#include "stplace/model/vec3.hpp"

namespace stplace {

/// The attitude control's limits: the largest body rate and angular acceleration
/// a slew may use, rad/s and rad/s^2 (both > 0).
struct SlewLimits {
  double max_rate_rad_s = 0, max_accel_rad_s2 = 0;
};

/// The angle theta(tau) turned tau seconds after a rest-to-rest slew through `angle_rad`
/// began. With w the rate limit and a the acceleration limit: when the angle is at least
/// w^2 / a the slew accelerates for w / a, coasts at w and decelerates for w / a,
/// T = angle / w + w / a (trapezoid); otherwise it never reaches w: T = 2 sqrt(angle / a),
/// peak rate sqrt(angle a) (triangle).
class SlewProfile {
 public:
  SlewProfile() = default;
  SlewProfile(double angle_rad, const SlewLimits& limits);

  double angle_rad() const { return angle_; }
  /// T, s: 0 for a zero angle.
  double duration_s() const { return duration_; }
  /// The highest rate reached, rad/s: w (trapezoid) or sqrt(angle a) (triangle).
  double peak_rate_rad_s() const { return peak_; }
  /// Whether the slew coasts at the rate limit.
  bool reaches_rate_limit() const { return trapezoid_; }
  /// theta(tau), rad, for tau in [0, T] (clamped outside): 0 at 0, angle at T.
  double angle_at(double tau_s) const;
  /// theta'(tau), rad/s: 0 at both ends, the peak in the middle.
  double rate_at(double tau_s) const;

 private:
  double angle_ = 0, duration_ = 0, peak_ = 0, accel_ = 0, w_ = 0;
  bool trapezoid_ = false;
  double ramp_s_ = 0, coast_s_ = 0;  ///< the acceleration's and the coast's durations
};

/// The rotation from attitude C0 to attitude C1 (both B -> L, the attitude's
/// direction-cosine matrices) as an angle in [0, pi] about a unit axis in body
/// axes: C1 = C0 Rot_axis(angle). Any unit axis when the angle is 0.
struct BodyRotation {
  Vec3 axis_B{1, 0, 0};
  double angle_rad = 0;
};
BodyRotation rotation_between(const Mat3& C0_LB, const Mat3& C1_LB);

/// C0 Rot_axis(theta): the attitude theta along the eigen-axis slew from C0 (B -> L).
Mat3 rotated_about_body_axis(const Mat3& C0_LB, Vec3 axis_B, double theta_rad);

/// The attitudes along one eigen-axis slew from C0 (B -> L) about a fixed unit body
/// axis a, for many angles: C0 Rot_a(theta) = C0 + sin(theta) C0 [a]x +
/// (1 - cos theta) C0 [a]x^2 (Rodrigues), the two products taken once a slew, so
/// that a step of the slew costs a sine, a cosine and eighteen multiply-adds.
/// The same attitudes as rotated_about_body_axis, to rounding.
class EigenAxisSlew {
 public:
  EigenAxisSlew() = default;
  EigenAxisSlew(const Mat3& C0_LB, Vec3 axis_B);
  /// The attitude theta along the slew (B -> L).
  Mat3 at(double theta_rad) const;
  /// The slew's unit axis in body axes.
  Vec3 axis_B() const { return axis_; }

 private:
  Mat3 c0_, k1_, k2_;  ///< C0, C0 [a]x, C0 [a]x^2
  Vec3 axis_{1, 0, 0};
};

/// The inertial body rate in body axes, rad/s, of attitude C (B -> L) turning at
/// slew_rate about axis_B relative to L, which itself turns about the orbit normal at
/// orbit_rate_rad_s (|h| / |r|^2): omega_B = slew_rate a + C^T (0, -orbit_rate, 0).
Vec3 body_rate_B(const Mat3& C_LB, Vec3 axis_B, double slew_rate_rad_s, double orbit_rate_rad_s);

}  // namespace stplace
