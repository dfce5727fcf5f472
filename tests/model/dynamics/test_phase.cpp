#include <gtest/gtest.h>

#include <cmath>

#include "flight_fixture.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/phase.hpp"

using namespace stplace;

// The stepper against the exact angle (long double) over a year of 1 s steps
// at LEO mean motion (the fastest angle stplace steps): the error stays within
// the rounding of the angle itself (as for direct trigonometry of a double
// theta_0 + k delta) and does not grow with the distance from the anchor.
TEST(Phase, MatchesExactTrigonometryWithoutDrift) {
  const double theta0 = 1.234, delta = 2.0 * kPi / 5676.98;  // 500 km orbit, 1 s steps
  PhaseStepper p(theta0, delta);
  double worst_ratio = 0;
  for (std::size_t k = 0; k < 31'557'600; k += (k < 100'000 ? 1 : 997)) {
    double c, s;
    p.at(k, c, s);
    const long double theta = static_cast<long double>(theta0) +
                              static_cast<long double>(k) * static_cast<long double>(delta);
    const double error = static_cast<double>(
        std::max(std::fabs(c - std::cos(theta)), std::fabs(s - std::sin(theta))));
    const double theta_ulp =
        std::nextafter(static_cast<double>(theta), 1e300) - static_cast<double>(theta);
    worst_ratio = std::max(worst_ratio, error / (theta_ulp + 2e-16));
  }
  EXPECT_LT(worst_ratio, 4.0);
}

TEST(Phase, RandomOrderGivesTheSameValues) {
  PhaseStepper in_order(0.3, 1e-3), jumping(0.3, 1e-3);
  double c1 = 0, s1 = 0, c2, s2;
  for (std::size_t k = 0; k < 1000; ++k) in_order.at(k, c1, s1);
  jumping.at(5, c2, s2);
  jumping.at(999, c2, s2);
  EXPECT_EQ(c1, c2);
  EXPECT_EQ(s1, s2);
  jumping.at(63, c2, s2);
  in_order.at(63, c1, s1);
  EXPECT_EQ(c1, c2);
  EXPECT_EQ(s1, s2);
}

TEST(Phase, ABlockIsTheStepsOneByOne) {
  PhaseStepper one(0.3, 1e-3), whole(0.3, 1e-3);
  double c[PhaseStepper::kAnchorEvery], s[PhaseStepper::kAnchorEvery];
  for (std::size_t anchor : {std::size_t{0}, std::size_t{64}, std::size_t{640000}}) {
    whole.block(anchor, c, s);
    for (std::size_t j = 0; j < PhaseStepper::kAnchorEvery; ++j) {
      double cj, sj;
      one.at(anchor + j, cj, sj);
      ASSERT_EQ(c[j], cj) << anchor + j;
      ASSERT_EQ(s[j], sj) << anchor + j;
    }
  }
}

// The flight's geometry in vector blocks (the default for a circular orbit) against the
// same formulas one step at a time: every field the history and the timeline read, bit
// for bit, with each Sun model and shadow model, over a window that does not end on a
// block's edge, with the imaging retargets, sun pointing and the J2 drift on.
TEST(Phase, AFlightInBlocksIsTheFlightStepByStep) {
  for (const SunModel sun : {SunModel::almanac, SunModel::paper})
    for (const EclipseModel eclipse : {EclipseModel::cylindrical, EclipseModel::conical}) {
      FlightSetup f = stplace::testing::circular_setup(500, 97.4, 40);
      f.j2 = J2Switches{true, true, true};
      f.sun_model = sun;
      f.eclipse = eclipse;
      f.duration_s = 12345 * f.step_s;  // not a multiple of the block
      f.body_rate = true;
      Flight blocks(f, 1), steps(f, 1, false, /*in_blocks=*/false);
      for (std::size_t k = 0; k < f.steps(); ++k) {
        const FlightStep a = blocks.next(), b = steps.next();
        const auto same = [&](Vec3 x, Vec3 y, const char* what) {
          ASSERT_TRUE(x.x == y.x && x.y == y.y && x.z == y.z) << what << " at step " << k;
        };
        ASSERT_EQ(a.t_s, b.t_s) << k;
        same(a.state_I.r_m, b.state_I.r_m, "r");
        same(a.state_I.v_m_s, b.state_I.v_m_s, "v");
        ASSERT_EQ(a.inv_r_per_m, b.inv_r_per_m) << k;
        same(a.sun_I, b.sun_I, "sun_I");
        ASSERT_EQ(a.sun_fraction, b.sun_fraction) << k;
        ASSERT_EQ(a.mode, b.mode) << k;
        same(a.sun_B, b.sun_B, "sun_B");
        same(a.nadir_B, b.nadir_B, "nadir_B");
        same(a.rate_B, b.rate_B, "rate_B");
      }
    }
}

// The history build flies a block's steps in passes (Flight::fly_block_into: the imaging
// test, the mode logic and the draws, the sun-pointing attitude, the body-frame columns,
// the Moon) and never makes a FlightStep; recorded step by step from Flight::next it goes
// through the per-step form. Every column of the two histories, bit for bit, over the
// profiles and models that choose different paths (sun pointing or nadir, no imaging, both
// Sun and shadow models, a dim-Moon limit, Sun blinding in eclipse, the body rate, slews
// quick and slow: from and to sun pointing, and long enough to skip retargets; yaw steering
// with and without slews; two parts' drive angles), and in
// tiles whose edges fall inside blocks.
TEST(Phase, TheHistoryIsTheFlightRecordedStepByStep) {
  for (int variant = 0; variant < 10; ++variant) {
    SCOPED_TRACE(variant);
    FlightSetup f = stplace::testing::circular_setup(500, 97.4, 40);
    f.moon.enabled = variant != 3;
    f.eclipse = variant % 2 == 0 ? EclipseModel::conical : EclipseModel::cylindrical;
    f.duration_s = 20000 * f.step_s;
    if (variant == 1) f.attitude.sun_pointing = false;
    if (variant == 2)
      f.attitude.imaging = false,
      f.moon.min_illumination = 0.15;  // a waxing crescent: dim, then not
    if (variant == 3) f.sun_model = SunModel::paper, f.sun_blinding_in_eclipse = true;
    if (variant == 4)
      f.attitude.retarget_interval_s = 0, f.j2 = J2Switches{true, true, true}, f.body_rate = true;
    if (variant == 5) f.attitude.slew = SlewLimits{2.0 * kDeg, 0.5 * kDeg}, f.body_rate = true;
    if (variant == 6)
      f.attitude.slew = SlewLimits{0.2 * kDeg, 0.01 * kDeg}, f.attitude.sun_pointing = false,
      f.step_s = 3;
    if (variant == 7)  // docs/model.md 19, and 21's attitude in J2000 axes
      f.attitude.yaw_steering = true, f.body_rate = true, f.star_attitude = true;
    if (variant == 8)
      f.attitude.yaw_steering = true, f.attitude.slew = SlewLimits{1.0 * kDeg, 0.2 * kDeg},
      f.body_rate = true;
    if (variant == 9) {  // two parts on drives (docs/model.md 20)
      PartDrive wing;
      wing.axis_B = {0, 1, 0};
      PartDrive tilted;
      tilted.axis_B = normalized(Vec3{1, 0, 1});
      tilted.normal0_B = normalized(Vec3{1, 0, -1});
      f.parts = {wing, tilted};
      f.star_attitude = true;
    }
    const AttitudeHistory built = build_history(f, 2);
    AttitudeHistory stepped = allocate_history(f.steps(), f);
    Flight flight(f, 2);
    for (std::size_t k = 0; k < f.steps(); ++k) record_step(stepped, k, flight.next(), f);
    AttitudeHistory tiled = allocate_history(f.steps(), f);
    std::size_t at = 0;
    fly_in_tiles(f, 2, 1000, [&](const AttitudeHistory& tile) {
      for (std::size_t k = 0; k < tile.steps; ++k, ++at) {
        tiled.sun_x[at] = tile.sun_x[k];
        tiled.nadir_y[at] = tile.nadir_y[k];
        tiled.mode[at] = tile.mode[k];
        if (f.moon.enabled) tiled.moon_z[at] = tile.moon_z[k];
      }
    });
    ASSERT_EQ(at, f.steps());
    std::size_t visible = 0, dim = 0, modes[4] = {0, 0, 0, 0}, slewing = 0;
    for (std::size_t k = 0; k < f.steps(); ++k) {
      if (f.body_rate) {
        ASSERT_EQ(built.rate_rad_s[k], stepped.rate_rad_s[k]) << k;
      }
      if (f.attitude.slew) {
        ASSERT_EQ(built.slewing[k], stepped.slewing[k]) << k;
        slewing += built.slewing[k];
      }
      ASSERT_EQ(built.sun_x[k], stepped.sun_x[k]) << k;
      ASSERT_EQ(built.sun_y[k], stepped.sun_y[k]) << k;
      ASSERT_EQ(built.sun_z[k], stepped.sun_z[k]) << k;
      ASSERT_EQ(built.nadir_x[k], stepped.nadir_x[k]) << k;
      ASSERT_EQ(built.nadir_y[k], stepped.nadir_y[k]) << k;
      ASSERT_EQ(built.nadir_z[k], stepped.nadir_z[k]) << k;
      ASSERT_EQ(built.inv_radius_per_m[k], stepped.inv_radius_per_m[k]) << k;
      ASSERT_EQ(built.eclipse[k], stepped.eclipse[k]) << k;
      ASSERT_EQ(built.sun_can_blind[k], stepped.sun_can_blind[k]) << k;
      ASSERT_EQ(built.mode[k], stepped.mode[k]) << k;
      if (f.star_attitude)
        for (std::size_t c = 0; c < 9; ++c)
          ASSERT_EQ(built.star_dcm[9 * k + c], stepped.star_dcm[9 * k + c]) << c << " step " << k;
      for (std::size_t p = 0; p < f.parts.size(); ++p)
        ASSERT_EQ(built.part_index[p * built.part_stride + k],
                  stepped.part_index[p * stepped.part_stride + k])
            << "part " << p << " step " << k;
      ASSERT_EQ(tiled.sun_x[k], built.sun_x[k]) << k;
      ASSERT_EQ(tiled.nadir_y[k], built.nadir_y[k]) << k;
      ASSERT_EQ(tiled.mode[k], built.mode[k]) << k;
      ++modes[static_cast<int>(built.mode[k])];
      if (!f.moon.enabled) continue;
      ASSERT_EQ(built.moon_x[k], stepped.moon_x[k]) << k;
      ASSERT_EQ(built.moon_y[k], stepped.moon_y[k]) << k;
      ASSERT_EQ(built.moon_z[k], stepped.moon_z[k]) << k;
      ASSERT_EQ(built.moon_illumination[k], stepped.moon_illumination[k]) << k;
      ASSERT_EQ(tiled.moon_z[k], built.moon_z[k]) << k;
      visible += built.moon_x[k] != 0.0f;
      dim += built.moon_illumination[k] < f.moon.min_illumination;
    }
    // Each variant flies the modes it should (imaging, eclipse, sun pointing, nadir).
    EXPECT_EQ(modes[0] > 0, f.attitude.imaging);
    EXPECT_GT(modes[1], 0u);
    EXPECT_EQ(modes[2] > 0, f.attitude.sun_pointing);
    EXPECT_EQ(modes[3] > 0, !f.attitude.sun_pointing);
    if (f.moon.enabled) {
      EXPECT_GT(visible, f.steps() / 20);  // the Moon is in the columns
    }
    if (f.attitude.slew) {  // the slews take some of the time, not all of it
      EXPECT_GT(slewing, f.steps() / 100);
      EXPECT_LT(slewing, f.steps() / 2);
    }
    if (variant == 2) {  // the dim-Moon limit blanks some steps, not all
      EXPECT_GT(dim, f.steps() / 10);
      EXPECT_LT(dim, f.steps() * 9 / 10);
    }
  }
}
