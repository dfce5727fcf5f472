#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "flight_fixture.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/tracker.hpp"

using namespace stplace;
using stplace::testing::circular_setup;
using stplace::testing::nadir_only;

TEST(Tracker, AzimuthElevationConvention) {
  // docs/model.md section 7: az from +X_B towards +Y_B, el towards -Z_B (zenith).
  auto near = [](Vec3 a, Vec3 b) { return norm(a - b) < 1e-15; };
  EXPECT_TRUE(near(boresight_from_az_el(0, 0), {1, 0, 0}));
  EXPECT_TRUE(near(boresight_from_az_el(kPi / 2, 0), {0, 1, 0}));
  EXPECT_TRUE(near(boresight_from_az_el(0, kPi / 2), {0, 0, -1}));
  for (double az : {-170.0, -90.0, 0.0, 45.0, 135.0, 180.0}) {
    for (double el : {-80.0, -10.0, 0.0, 30.0, 89.0}) {
      double a2, e2;
      az_el_from_boresight(boresight_from_az_el(az * kDeg, el * kDeg), a2, e2);
      EXPECT_NEAR(std::remainder(a2 / kDeg - az, 360.0), 0, 1e-9);
      EXPECT_NEAR(e2 / kDeg, el, 1e-9);
    }
  }
}

TEST(Tracker, OrbitNormalTrackerSeesTheSunAtNinetyMinusBeta) {
  // Analytic case: in nadir pointing a tracker along the orbit normal h = -y_L,
  // i.e. body (0, -1, 0), sees the Sun at 90 deg - beta at every step.
  FlightSetup f = circular_setup(500, 97.4, 30);
  nadir_only(f);
  f.duration_s = 3 * 86400;
  f.step_s = 60;
  Flight flight(f, 0);
  const Vec3 e{0, -1, 0};
  double worst = 0;
  for (std::size_t k = 0; k < f.steps(); ++k) {
    const FlightStep s = flight.next();
    const double beta = beta_angle(s.state_I, s.sun_I);
    worst = std::max(worst, std::abs(angle_between(e, s.sun_B) - (kPi / 2 - beta)));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Tracker, ZenithNeverEarthBlockedNadirAlways) {
  // In nadir and in imaging (at most ~31 deg off nadir) the zenith is 180 deg from nadir,
  // beyond rho_E + extra = 88 deg; the nadir tracker always sees the Earth. (Sun pointing
  // is excluded: it can turn the zenith face towards a Sun low over the limb.)
  for (bool retargeting : {false, true}) {
    FlightSetup f = circular_setup(500, 97.4);
    nadir_only(f);
    f.attitude.imaging = retargeting;
    const AttitudeHistory h = build_history(f, 0);
    Tracker zenith{"Z", {0, 0, -1}, 35 * kDeg, 20 * kDeg, 0};
    Tracker nadir{"N", {0, 0, 1}, 35 * kDeg, 20 * kDeg, 0};
    const TrackerCounts z = evaluate_tracker(h, zenith, f.constants.earth_radius_m, nullptr);
    const TrackerCounts n = evaluate_tracker(h, nadir, f.constants.earth_radius_m, nullptr);
    EXPECT_EQ(z.earth, 0u);
    EXPECT_EQ(n.earth, h.steps);
    EXPECT_EQ(n.sky, 0u);
  }
}

namespace {

// A one-step history with chosen body-frame Sun and nadir, at distance r.
AttitudeHistory one_step(Vec3 sun_B, Vec3 nadir_B, double r_m, bool can_blind = true) {
  AttitudeHistory h = allocate_history(1);
  h.sun_x[0] = float(sun_B.x), h.sun_y[0] = float(sun_B.y), h.sun_z[0] = float(sun_B.z);
  h.nadir_x[0] = float(nadir_B.x), h.nadir_y[0] = float(nadir_B.y), h.nadir_z[0] = float(nadir_B.z);
  h.inv_radius_per_m[0] = float(1.0 / r_m);
  h.sun_can_blind[0] = can_blind;
  return h;
}

Vec3 at_angle_from_x(double angle_rad) {
  return {std::cos(angle_rad), std::sin(angle_rad), 0};
}

}  // namespace

TEST(Tracker, ThresholdsOnBothSides) {
  const double R = 6378137.0, r = R + 500e3;
  const double rho = std::asin(R / r);  // 68.02 deg
  const Tracker t{"T", {1, 0, 0}, 35 * kDeg, 20 * kDeg, 0};
  const Vec3 far_nadir = at_angle_from_x(kPi);  // Earth behind the tracker
  const Vec3 far_sun = at_angle_from_x(-kPi / 2);
  // Sun 34.9 deg off the boresight: blinded; 35.1 deg: not.
  EXPECT_EQ(
      evaluate_tracker(one_step(at_angle_from_x(34.9 * kDeg), far_nadir, r), t, R, nullptr).sun,
      1u);
  EXPECT_EQ(
      evaluate_tracker(one_step(at_angle_from_x(35.1 * kDeg), far_nadir, r), t, R, nullptr).sun,
      0u);
  // Eclipse hides the Sun (default rule): not blinded.
  EXPECT_EQ(
      evaluate_tracker(one_step(at_angle_from_x(10 * kDeg), far_nadir, r, false), t, R, nullptr)
          .sun,
      0u);
  // Nadir at rho + 20 deg - 0.1 deg: blocked; + 0.1 deg: clear.
  const double limit = rho + 20 * kDeg;
  EXPECT_EQ(
      evaluate_tracker(one_step(far_sun, at_angle_from_x(limit - 0.1 * kDeg), r), t, R, nullptr)
          .earth,
      1u);
  EXPECT_EQ(
      evaluate_tracker(one_step(far_sun, at_angle_from_x(limit + 0.1 * kDeg), r), t, R, nullptr)
          .earth,
      0u);
  // The same with a 100 km atmosphere: rho grows to asin((R + 100 km) / r).
  Tracker with_air = t;
  with_air.atmosphere_m = 100e3;
  const double limit_air = std::asin((R + 100e3) / r) + 20 * kDeg;
  EXPECT_GT(limit_air, limit + 1.0 * kDeg);
  EXPECT_EQ(evaluate_tracker(one_step(far_sun, at_angle_from_x(limit_air - 0.1 * kDeg), r),
                             with_air, R, nullptr)
                .earth,
            1u);
  EXPECT_EQ(evaluate_tracker(one_step(far_sun, at_angle_from_x(limit_air + 0.1 * kDeg), r),
                             with_air, R, nullptr)
                .earth,
            0u);
  // Both at once: counted in both causes, and not as sky (the union, not the sum).
  std::uint8_t sky = 7, cause = 7;
  const TrackerCounts both = evaluate_tracker(
      one_step(at_angle_from_x(5 * kDeg), at_angle_from_x(10 * kDeg), r), t, R, &sky, &cause);
  EXPECT_EQ(both.sun + both.earth, 2u);
  EXPECT_EQ(both.sky, 0u);
  EXPECT_EQ(sky, 0);
  EXPECT_EQ(cause, 3);
}

TEST(Tracker, AtmosphereAboveTheSatelliteBlocksHalfTheSky) {
  // An atmosphere shell above the satellite: sin rho clamps to 1, rho = 90 deg.
  const double R = 6378137.0, r = R + 80e3;
  Tracker t{"T", {1, 0, 0}, 35 * kDeg, 0, 100e3};
  EXPECT_EQ(
      evaluate_tracker(one_step({0, 1, 0}, at_angle_from_x(89.9 * kDeg), r), t, R, nullptr).earth,
      1u);
  EXPECT_EQ(
      evaluate_tracker(one_step({0, 1, 0}, at_angle_from_x(90.1 * kDeg), r), t, R, nullptr).earth,
      0u);
}
