// Rest-to-rest eigen-axis slews (docs/model.md 14) against closed forms worked by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/dynamics/slew.hpp"

namespace stplace {
namespace {

const SlewLimits kLimits{2.0 * kDeg, 0.5 * kDeg};  // w = 2 deg/s, a = 0.5 deg/s^2: w^2/a = 8 deg

// 60 deg >= 8 deg: accelerate 4 s (4 deg), coast 26 s at 2 deg/s (52 deg), decelerate 4 s
// (4 deg): T = 60/2 + 2/0.5 = 34 s.
TEST(Slew, TrapezoidDurationPeakAndMidpoint) {
  const SlewProfile p(60 * kDeg, kLimits);
  EXPECT_TRUE(p.reaches_rate_limit());
  EXPECT_NEAR(p.duration_s(), 34.0, 1e-12);
  EXPECT_NEAR(p.peak_rate_rad_s() / kDeg, 2.0, 1e-12);
  EXPECT_NEAR(p.angle_at(4.0) / kDeg, 4.0, 1e-12);    // end of the ramp: a t^2 / 2
  EXPECT_NEAR(p.angle_at(17.0) / kDeg, 30.0, 1e-12);  // the midpoint: half the angle
  EXPECT_NEAR(p.angle_at(30.0) / kDeg, 56.0, 1e-12);  // start of the braking
  EXPECT_NEAR(p.angle_at(34.0) / kDeg, 60.0, 1e-12);
  EXPECT_NEAR(p.rate_at(2.0) / kDeg, 1.0, 1e-12);
  EXPECT_NEAR(p.rate_at(17.0) / kDeg, 2.0, 1e-12);
  EXPECT_NEAR(p.rate_at(33.0) / kDeg, 0.5, 1e-12);
  EXPECT_EQ(p.rate_at(0.0), 0.0);
  EXPECT_EQ(p.rate_at(34.0), 0.0);
}

// 4 deg < 8 deg: T = 2 sqrt(4 / 0.5) = 2 sqrt(8) s, peak sqrt(4 * 0.5) = sqrt(2) deg/s.
TEST(Slew, TriangleDurationPeakAndMidpoint) {
  const SlewProfile p(4 * kDeg, kLimits);
  EXPECT_FALSE(p.reaches_rate_limit());
  EXPECT_NEAR(p.duration_s(), 2.0 * std::sqrt(8.0), 1e-12);
  EXPECT_NEAR(p.peak_rate_rad_s() / kDeg, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(p.angle_at(p.duration_s() / 2) / kDeg, 2.0, 1e-12);
  EXPECT_NEAR(p.rate_at(p.duration_s() / 2) / kDeg, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(p.angle_at(p.duration_s()) / kDeg, 4.0, 1e-12);
}

// At phi = w^2 / a the two shapes meet: T = 8/2 + 4 = 2 sqrt(8 / 0.5) = 8 s.
TEST(Slew, BothShapesAgreeAtTheBoundary) {
  const SlewProfile p(8 * kDeg, kLimits);
  EXPECT_NEAR(p.duration_s(), 8.0, 1e-12);
  EXPECT_NEAR(p.peak_rate_rad_s() / kDeg, 2.0, 1e-12);
  const SlewProfile below(8 * kDeg * (1 - 1e-12), kLimits);
  EXPECT_NEAR(below.duration_s(), 8.0, 1e-9);
}

// The rate is the angle's derivative everywhere (central differences), and the angle
// never decreases.
TEST(Slew, RateIsTheDerivativeOfTheAngle) {
  for (const double phi : {4.0, 60.0}) {
    const SlewProfile p(phi * kDeg, kLimits);
    double previous = 0;
    for (double tau = 0.05; tau < p.duration_s(); tau += 0.1) {
      const double h = 1e-5;
      const double numeric = (p.angle_at(tau + h) - p.angle_at(tau - h)) / (2 * h);
      EXPECT_NEAR(numeric, p.rate_at(tau), 1e-9) << phi << " deg at " << tau << " s";
      EXPECT_GE(p.angle_at(tau), previous);
      previous = p.angle_at(tau);
    }
  }
}

TEST(Slew, ZeroAngleTakesNoTimeAndBadLimitsAreRefused) {
  const SlewProfile p(0.0, kLimits);
  EXPECT_EQ(p.duration_s(), 0.0);
  EXPECT_EQ(p.angle_at(1.0), 0.0);
  EXPECT_EQ(p.rate_at(0.0), 0.0);
  EXPECT_THROW(SlewProfile(1.0, SlewLimits{0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(SlewProfile(1.0, SlewLimits{1.0, -1.0}), std::invalid_argument);
  EXPECT_THROW(SlewProfile(-1.0, kLimits), std::invalid_argument);
}

// A hand-built 30 deg turn about body x: C1 = C0 Rot_x(30 deg) with C0 = identity.
TEST(Slew, RotationBetweenAHandBuiltTurn) {
  const double c = std::cos(30 * kDeg), s = std::sin(30 * kDeg);
  Mat3 rot_x;
  rot_x.col[1] = {0, c, s};
  rot_x.col[2] = {0, -s, c};
  const BodyRotation r = rotation_between(Mat3{}, rot_x);
  EXPECT_NEAR(r.angle_rad / kDeg, 30.0, 1e-12);
  EXPECT_NEAR(r.axis_B.x, 1.0, 1e-12);
  EXPECT_NEAR(r.axis_B.y, 0.0, 1e-12);
  EXPECT_NEAR(r.axis_B.z, 0.0, 1e-12);
}

// A retarget between two imaging attitudes: the full angle lands on the target, half the
// angle leaves half the turn on either side, about the same body axis.
TEST(Slew, EigenAxisSlewLandsOnTheTargetAndHalvesAtTheMidpoint) {
  const Mat3 C0 = dcm_LB_imaging(20 * kDeg, -10 * kDeg);
  const Mat3 C1 = dcm_LB_imaging(-15 * kDeg, 25 * kDeg);
  const BodyRotation r = rotation_between(C0, C1);
  ASSERT_GT(r.angle_rad, 0.5);
  const Mat3 end = rotated_about_body_axis(C0, r.axis_B, r.angle_rad);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(norm(end.col[c] - C1.col[c]), 0.0, 1e-12);
  const Mat3 half = rotated_about_body_axis(C0, r.axis_B, r.angle_rad / 2);
  const BodyRotation first = rotation_between(C0, half), second = rotation_between(half, C1);
  EXPECT_NEAR(first.angle_rad, r.angle_rad / 2, 1e-12);
  EXPECT_NEAR(second.angle_rad, r.angle_rad / 2, 1e-12);
  EXPECT_NEAR(dot(first.axis_B, r.axis_B), 1.0, 1e-12);
  EXPECT_NEAR(dot(second.axis_B, r.axis_B), 1.0, 1e-12);
}

// The flight's Rodrigues form against Eigen's angle-axis (rotated_about_body_axis) along
// a whole slew, and a hand case: a quarter turn about body z takes body x to body y.
TEST(Slew, RodriguesAlongTheSlewEqualsEigensAngleAxis) {
  const Mat3 C0 = dcm_LB_imaging(10 * kDeg, -20 * kDeg);
  const BodyRotation r = rotation_between(C0, dcm_LB_imaging(-15 * kDeg, 25 * kDeg));
  const EigenAxisSlew path(C0, 3.0 * r.axis_B);  // any length: the axis is normalised
  for (int i = 0; i <= 20; ++i) {
    const double theta = r.angle_rad * i / 20.0;
    const Mat3 a = path.at(theta), b = rotated_about_body_axis(C0, r.axis_B, theta);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(norm(a.col[c] - b.col[c]), 0.0, 1e-15) << i;
  }
  const Mat3 quarter = EigenAxisSlew(Mat3{}, {0, 0, 1}).at(kPi / 2);
  EXPECT_NEAR(norm(quarter.col[0] - Vec3{0, 1, 0}), 0.0, 1e-15);
  EXPECT_NEAR(norm(quarter.col[1] - Vec3{-1, 0, 0}), 0.0, 1e-15);
  EXPECT_NEAR(norm(quarter.col[2] - Vec3{0, 0, 1}), 0.0, 1e-15);
}

// Nadir hold (C = identity): the body turns with L about -y at the orbit rate; a slew
// about body z adds its rate on z.
TEST(Slew, BodyRateOfHoldAndSlew) {
  const double n = 1.1e-3;  // rad/s, about a 95 min orbit
  const Vec3 hold = body_rate_B(Mat3{}, {0, 0, 1}, 0.0, n);
  EXPECT_NEAR(hold.x, 0.0, 1e-15);
  EXPECT_NEAR(hold.y, -n, 1e-15);
  EXPECT_NEAR(hold.z, 0.0, 1e-15);
  const Vec3 slewing = body_rate_B(Mat3{}, {0, 0, 1}, 1.0 * kDeg, n);
  EXPECT_NEAR(slewing.z, 1.0 * kDeg, 1e-15);
  EXPECT_NEAR(norm(slewing), std::hypot(n, 1.0 * kDeg), 1e-15);
}

}  // namespace
}  // namespace stplace
