// A part on a drive (docs/model.md 20): the sun-tracking angle against the published
// values, the hold in eclipse and along the axis, zero in sun pointing, the nearest
// tabulated angle, and Rodrigues' turn.
#include <gtest/gtest.h>

#include <cmath>

#include "flight_fixture.hpp"
#include "stplace/model/dynamics/drive.hpp"
#include "stplace/model/dynamics/flight.hpp"

namespace stplace {
namespace {

PartDrive wing_drive(Vec3 normal0 = {0, 0, -1}) {
  PartDrive d;
  d.name = "WING";
  d.axis_B = {0, 1, 0};
  d.normal0_B = normal0;
  return d;
}

// KNOWN_VALUES: axis +Y_B, n0 = (0, 0, -1); the panel factor |S - (S . a) a|.
TEST(Drive, TheSunTrackingAngleHasThePublishedValues) {
  const PartDrive d = wing_drive();
  const struct {
    Vec3 sun;
    double phi_deg, factor;
  } cases[] = {{{1, 0.5, -1}, -45, 0.942809},
               {{-1, 0, 0}, 90, 1},
               {{0.3, -0.2, -0.9}, -18.434949, 0.978492},
               {{0, 0.6, 0.8}, 180, 0.8}};
  for (const auto& c : cases) {
    const Vec3 s = normalized(c.sun);
    const std::optional<double> phi = sun_tracking_angle_rad(d, s);
    ASSERT_TRUE(phi);
    EXPECT_NEAR(std::abs(*phi / kDeg), std::abs(c.phi_deg), 1e-6) << c.phi_deg;
    if (std::abs(c.phi_deg) < 179) EXPECT_NEAR(*phi / kDeg, c.phi_deg, 1e-6);
    EXPECT_NEAR(norm(s - dot(s, d.axis_B) * d.axis_B), c.factor, 1e-6);
    // The turned normal points at the Sun's projection.
    const Vec3 turned = rotate_about(d.normal0_B, d.axis_B, *phi);
    const Vec3 projection = normalized(s - dot(s, d.axis_B) * d.axis_B);
    EXPECT_LT(norm(turned - projection), 1e-12);
  }
  EXPECT_FALSE(sun_tracking_angle_rad(d, {0, 1, 0}));  // along the axis: the drive holds
}

TEST(Drive, TheNearestTabulatedAngle) {
  const PartDrive d = wing_drive();
  EXPECT_EQ(d.table_index(0.0), 0);
  EXPECT_EQ(d.table_index(0.12 * kDeg), 0);
  EXPECT_EQ(d.table_index(0.13 * kDeg), 1);
  EXPECT_EQ(d.table_index(-0.13 * kDeg), kDriveTableSize - 1);
  EXPECT_EQ(d.table_index(180 * kDeg), kDriveTableSize / 2);
  EXPECT_EQ(d.table_index(-180 * kDeg), kDriveTableSize / 2);
  EXPECT_NEAR(d.table_angle_rad(d.table_index(-45 * kDeg)), 315 * kDeg, 1e-12);
  PartDrive fixed = d;
  fixed.fixed_rad = 37 * kDeg;
  EXPECT_EQ(fixed.table_size(), 1u);
  EXPECT_EQ(fixed.table_index(1.0), 0);
  EXPECT_EQ(fixed.table_angle_rad(0), 37 * kDeg);
}

// Over a flight: 0 before the first sunlit step, held through each eclipse, 0 at every
// sun-pointing step (the panel normal -Z_B is turned onto the Sun exactly) and 90 deg with
// n0 = +X_B; a fixed law never moves.
TEST(Drive, AFlightTurnsTheDriveAsTheLawSays) {
  for (const Vec3 n0 : {Vec3{0, 0, -1}, Vec3{1, 0, 0}}) {
    FlightSetup f = testing::circular_setup(500, 97.4, 40);
    f.duration_s = 30000;
    f.parts = {wing_drive(n0)};
    Flight flight(f, 1);
    double previous = 0;
    bool sunlit_seen = false;
    std::size_t sun_pointing = 0, eclipse = 0;
    for (std::size_t k = 0; k < f.steps(); ++k) {
      const FlightStep s = flight.next();
      ASSERT_EQ(s.part_angle_rad.size(), 1u);
      const double phi = s.part_angle_rad[0];
      if (s.eclipse) {
        ASSERT_EQ(phi, previous) << k;
        ++eclipse;
      } else {
        sunlit_seen = true;
      }
      if (!sunlit_seen) ASSERT_EQ(phi, 0.0) << k;
      if (s.mode == AttitudeMode::sun_pointing) {
        ASSERT_NEAR(std::remainder(phi - (n0.x > 0 ? 90 * kDeg : 0.0), 2 * kPi), 0.0, 1e-9) << k;
        ++sun_pointing;
      }
      previous = phi;
    }
    EXPECT_GT(sun_pointing, 100u);
    EXPECT_GT(eclipse, 100u);
  }
  FlightSetup f = testing::circular_setup(500, 97.4, 40);
  f.duration_s = 6000;
  PartDrive fixed = wing_drive();
  fixed.fixed_rad = 30 * kDeg;
  f.parts = {fixed};
  Flight flight(f, 0);
  for (std::size_t k = 0; k < f.steps(); ++k) ASSERT_EQ(flight.next().part_angle_rad[0], 30 * kDeg);
}

}  // namespace
}  // namespace stplace
