// The Sun in body axes (simulation/sun_geometry.hpp) against closed forms: in nadir pointing
// the Sun's component along the orbit normal h = -Y_B is sin(beta) at every step, so its
// mean over the sunlit steps is the mean of sin(beta) computed from the inertial state and
// the Sun; a dawn-dusk orbit (beta above 60 deg) has the Sun on one Y face all sunlit time;
// the tallies are the same on any number of threads.
#include "stplace/simulation/sun_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "flight_fixture.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/orbit.hpp"

namespace stplace {
namespace {

TEST(SunInBody, TheOrbitNormalComponentIsSinBeta) {
  SimulationSetup f(testing::circular_setup(500, 97.4, 30));
  testing::nadir_only(f);
  f.duration_s = 12000;
  f.replications = 2;
  // sin(beta) from the inertial state and the Sun, step by step, over the sunlit steps.
  double sum_sin_beta = 0;
  std::size_t sunlit = 0;
  for (std::size_t rep = 0; rep < f.replications; ++rep) {
    Flight flight(f, rep);
    for (std::size_t k = 0; k < f.steps(); ++k) {
      const FlightStep s = flight.next();
      if (s.eclipse) continue;
      sum_sin_beta += std::sin(beta_angle(s.state_I, s.sun_I));
      ++sunlit;
    }
  }
  const SunInBody sun = sun_in_body(f, 2, {Vec3{0, -1, 0}});
  ASSERT_EQ(sun.all.sunlit_steps, sunlit);
  EXPECT_EQ(sun.replications, 2u);
  EXPECT_EQ(sun.steps, 2 * f.steps());
  EXPECT_NEAR(-sun.all.sum_B.y / static_cast<double>(sunlit), sum_sin_beta / sunlit, 1e-12);
  EXPECT_EQ(sun.by_mode[static_cast<std::size_t>(AttitudeMode::nadir)].sunlit_steps, sunlit);
  EXPECT_EQ(sun.earth_face(), 4);  // +Z_B, nadir
  // The same on one thread, bit for bit.
  const SunInBody one = sun_in_body(f, 1, {Vec3{0, -1, 0}});
  EXPECT_EQ(one.all.sum_B.y, sun.all.sum_B.y);
  EXPECT_EQ(one.all.lit, sun.all.lit);
  EXPECT_EQ(one.all.above, sun.all.above);
}

// A dawn-dusk orbit (LTAN 18:00 at the March equinox: the node 90 deg east of the Sun,
// beta near 90 - 7.6 deg): never eclipsed, the Sun always on the orbit normal's side.
TEST(SunInBody, ADawnDuskOrbitHasTheSunOnOneYFace) {
  SimulationSetup f(testing::circular_setup(700, 98.2, 90));
  testing::nadir_only(f);
  f.duration_s = 6000;
  const SunInBody sun = sun_in_body(f, 2, {Vec3{0, -1, 0}, Vec3{0, 1, 0}});
  ASSERT_GT(sun.all.sunlit_steps, 0u);
  const int side = sun.side_sun_face();
  EXPECT_TRUE(side == 2 || side == 3) << face_name(side);
  EXPECT_EQ(sun.cold_face(), side ^ 1);
  EXPECT_EQ(sun.all.lit_fraction(side), 1.0);
  EXPECT_EQ(sun.all.lit_fraction(side ^ 1), 0.0);
  // Above the horizon of the head on the Sun's Y face always, of the other never.
  EXPECT_EQ(sun.all.above_fraction(side == 3 ? 0 : 1), 1.0);
  EXPECT_EQ(sun.all.above_fraction(side == 3 ? 1 : 0), 0.0);
  // At most max_steps: the first replications, whole, or the first steps of the first.
  const SunInBody part = sun_in_body(f, 1, {}, 100);
  EXPECT_EQ(part.replications, 1u);
  EXPECT_EQ(part.steps, 100u);
}

}  // namespace
}  // namespace stplace
