#include <gtest/gtest.h>

#include <cmath>

#include "stplace/model/dynamics/attitude.hpp"

using namespace stplace;

namespace {

void expect_rotation(const Mat3& m) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(norm(m.col[i]), 1.0, 1e-12);
    for (int j = i + 1; j < 3; ++j) EXPECT_NEAR(dot(m.col[i], m.col[j]), 0.0, 1e-12);
  }
  EXPECT_NEAR(dot(cross(m.col[0], m.col[1]), m.col[2]), 1.0, 1e-12);  // right-handed
}

void expect_vec(Vec3 a, Vec3 b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

}  // namespace

TEST(Attitude, LvlhAxes) {
  // docs/model.md section 5: z_L nadir, y_L = -h/|h|, x_L = y_L x z_L (the velocity on a circle).
  const StateVector s{{7000e3, 0, 0}, {0, 5000, 5000}};
  const Mat3 IL = dcm_IL(s);
  expect_rotation(IL);
  expect_vec(IL.col[2], {-1, 0, 0}, 1e-15);
  expect_vec(IL.col[0], normalized(s.v_m_s), 1e-15);
  expect_vec(IL.col[1], -1.0 * normalized(cross(s.r_m, s.v_m_s)), 1e-15);
}

TEST(Attitude, ImagingBoresightFormula) {
  // docs/model.md 6.1: the boresight +Z_B in L is (sin t cos g, -sin g, cos t cos g).
  for (double t : {-0.4, 0.0, 0.25}) {
    for (double g : {-0.3, 0.0, 0.5}) {
      const Mat3 m = dcm_LB_imaging(t, g);
      expect_rotation(m);
      expect_vec(m.col[2], {std::sin(t) * std::cos(g), -std::sin(g), std::cos(t) * std::cos(g)},
                 1e-15);
    }
  }
  // Pitch alone is a rotation about y: +X_B tilts towards -Z_L (active Ry).
  expect_vec(dcm_LB_imaging(0.3, 0).col[0], {std::cos(0.3), 0, -std::sin(0.3)}, 1e-15);
}

TEST(Attitude, SunPointingTurnsThePanelOntoTheSunAndKeepsTheSecondaryNearAlongTrack) {
  const Vec3 panel{0, 0, -1}, secondary{1, 0, 0};
  for (Vec3 sun : {Vec3{0.3, -0.5, 0.8}, Vec3{-0.2, 0.9, -0.1}, Vec3{0.0, 0.0, 1.0}}) {
    sun = normalized(sun);
    const Mat3 m = dcm_LB_sun_pointing(sun, panel, secondary);
    expect_rotation(m);
    expect_vec(apply(m, panel), sun, 1e-12);
    // No rotation about the Sun line brings the secondary closer to x_L (brute force).
    const double achieved = dot(apply(m, secondary), {1, 0, 0});
    for (int k = 0; k < 3600; ++k) {
      const double phi = 2 * kPi * k / 3600;
      // Rodrigues: rotate apply(m, secondary) about sun by phi.
      const Vec3 q = apply(m, secondary);
      const Vec3 r = std::cos(phi) * q + std::sin(phi) * cross(sun, q) +
                     (1 - std::cos(phi)) * dot(sun, q) * sun;
      EXPECT_LE(dot(r, {1, 0, 0}), achieved + 1e-12);
    }
  }
}

TEST(Attitude, SunAlongTrackFallsBackToCrossTrack) {
  // docs/model.md 6.3: S parallel to x_L uses y_L instead. The result must be a valid rotation.
  const Mat3 m = dcm_LB_sun_pointing({1, 0, 0}, {0, 0, -1}, {1, 0, 0});
  expect_rotation(m);
  expect_vec(apply(m, {0, 0, -1}), {1, 0, 0}, 1e-12);
  // The secondary then lies in the plane of S and y_L, as close to y_L as possible.
  expect_vec(apply(m, {1, 0, 0}), {0, 1, 0}, 1e-12);
}

TEST(Attitude, ImagingZoneTest) {
  // r_hat . S >= sin(h_min): the Sun 10 deg above the sub-satellite horizon is the limit.
  const Vec3 r{1, 0, 0};
  const double h = 10 * kDeg;
  EXPECT_TRUE(in_imaging_zone(r, {std::cos(79.9 * kDeg), std::sin(79.9 * kDeg), 0}, h));
  EXPECT_FALSE(in_imaging_zone(r, {std::cos(80.1 * kDeg), std::sin(80.1 * kDeg), 0}, h));
  EXPECT_EQ(mode_name(AttitudeMode::sun_pointing), "sun_pointing");
}
