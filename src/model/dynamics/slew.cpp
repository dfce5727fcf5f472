#include "stplace/model/dynamics/slew.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stplace {
namespace {

Eigen::Matrix3d to_eigen(const Mat3& m) {
  Eigen::Matrix3d e;
  for (int c = 0; c < 3; ++c) e.col(c) << m.col[c].x, m.col[c].y, m.col[c].z;
  return e;
}

Mat3 from_eigen(const Eigen::Matrix3d& e) {
  Mat3 m;
  for (int c = 0; c < 3; ++c) m.col[c] = {e(0, c), e(1, c), e(2, c)};
  return m;
}

}  // namespace

SlewProfile::SlewProfile(double angle_rad, const SlewLimits& limits)
    : angle_(angle_rad), accel_(limits.max_accel_rad_s2), w_(limits.max_rate_rad_s) {
  if (!(limits.max_rate_rad_s > 0.0) || !(limits.max_accel_rad_s2 > 0.0))
    throw std::invalid_argument("slew limits: the rate and the acceleration must be > 0");
  if (!(angle_rad >= 0.0)) throw std::invalid_argument("slew angle must be >= 0 rad");
  if (angle_rad == 0.0) return;
  if (angle_rad >= w_ * w_ / accel_) {  // trapezoid: reaches w
    trapezoid_ = true;
    ramp_s_ = w_ / accel_;
    coast_s_ = angle_rad / w_ - ramp_s_;
    duration_ = angle_rad / w_ + ramp_s_;
    peak_ = w_;
  } else {  // triangle
    ramp_s_ = std::sqrt(angle_rad / accel_);
    duration_ = 2.0 * ramp_s_;
    peak_ = std::sqrt(angle_rad * accel_);
  }
}

double SlewProfile::angle_at(double tau_s) const {
  if (duration_ <= 0.0) return angle_;
  const double tau = std::clamp(tau_s, 0.0, duration_);
  if (tau < ramp_s_) return 0.5 * accel_ * tau * tau;
  if (tau < ramp_s_ + coast_s_) return 0.5 * accel_ * ramp_s_ * ramp_s_ + peak_ * (tau - ramp_s_);
  const double left = duration_ - tau;  // the deceleration mirrors the acceleration
  return angle_ - 0.5 * accel_ * left * left;
}

double SlewProfile::rate_at(double tau_s) const {
  if (duration_ <= 0.0 || tau_s <= 0.0 || tau_s >= duration_) return 0.0;
  if (tau_s < ramp_s_) return accel_ * tau_s;
  if (tau_s < ramp_s_ + coast_s_) return peak_;
  return accel_ * (duration_ - tau_s);
}

BodyRotation rotation_between(const Mat3& C0_LB, const Mat3& C1_LB) {
  const Eigen::AngleAxisd aa(to_eigen(C0_LB).transpose() * to_eigen(C1_LB));
  BodyRotation r;
  r.angle_rad = aa.angle();
  if (r.angle_rad > 0.0) r.axis_B = {aa.axis().x(), aa.axis().y(), aa.axis().z()};
  return r;
}

Mat3 rotated_about_body_axis(const Mat3& C0_LB, Vec3 axis_B, double theta_rad) {
  const Eigen::Vector3d a(axis_B.x, axis_B.y, axis_B.z);
  return from_eigen(to_eigen(C0_LB) * Eigen::AngleAxisd(theta_rad, a.normalized()).matrix());
}

EigenAxisSlew::EigenAxisSlew(const Mat3& C0_LB, Vec3 axis_B) : c0_(C0_LB) {
  axis_ = (1.0 / norm(axis_B)) * axis_B;
  const Vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const double a[3] = {axis_.x, axis_.y, axis_.z};
  for (int j = 0; j < 3; ++j) {  // [a]x e_j = a x e_j, [a]x^2 e_j = a a_j - e_j
    k1_.col[j] = apply(C0_LB, cross(axis_, e[j]));
    k2_.col[j] = apply(C0_LB, a[j] * axis_ - e[j]);
  }
}

Mat3 EigenAxisSlew::at(double theta_rad) const {
  const double s = std::sin(theta_rad), v = 1.0 - std::cos(theta_rad);
  Mat3 m;
  for (int j = 0; j < 3; ++j) m.col[j] = c0_.col[j] + s * k1_.col[j] + v * k2_.col[j];
  return m;
}

Vec3 body_rate_B(const Mat3& C_LB, Vec3 axis_B, double slew_rate_rad_s, double orbit_rate_rad_s) {
  return slew_rate_rad_s * axis_B + apply_transpose(C_LB, Vec3{0.0, -orbit_rate_rad_s, 0.0});
}

}  // namespace stplace
