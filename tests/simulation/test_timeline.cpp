// The timeline's data (simulation/timeline.hpp) against closed forms: in pure nadir pointing
// a tracker along the orbit normal sees the Sun at 90 deg - beta and a zenith tracker sits
// 180 deg - asin(R_E / r) above the limb at every step; the attitude maps body nadir onto
// -r_hat; the verdicts are evaluate_tracker's.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flight_fixture.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/simulation/timeline.hpp"

namespace stplace {
namespace {

TEST(Timeline, NadirPointingAnglesAreTheClosedForms) {
  SimulationSetup f(testing::circular_setup(500, 97.4, 30));
  testing::nadir_only(f);
  f.duration_s = 6000;
  Tracker normal, zenith;
  normal.name = "N";
  normal.boresight_B = {0, -1, 0};  // -y_L = the orbit normal h / |h|
  zenith.name = "Z";
  zenith.boresight_B = {0, 0, -1};  // -z_L: away from nadir
  Timeline timeline(f, {normal, zenith}, {});
  const std::vector<Tracker> trackers{normal, zenith};
  AttitudeHistory h = build_history(f, 0);
  std::vector<std::uint8_t> sky(h.steps);
  evaluate_tracker(h, trackers[0], f.constants.earth_radius_m, sky.data());
  for (std::size_t k = 0; k < timeline.steps(); ++k) {
    const TimelineStep& st = timeline.next();
    const FlightStep& s = st.flight;
    const double beta = beta_angle(s.state_I, s.sun_I);
    ASSERT_NEAR(st.views[0].sun_rad, kPi / 2 - beta, 1e-9) << k;
    const double rho = std::asin(f.constants.earth_radius_m / norm(s.state_I.r_m));
    ASSERT_NEAR(st.views[1].limb_rad, kPi - rho, 1e-9) << k;
    const Vec3 nadir_I = apply(st.dcm_IB, s.nadir_B);
    ASSERT_NEAR(dot(nadir_I, normalized(s.state_I.r_m)), -1.0, 1e-12) << k;
    ASSERT_EQ(st.trackers[0].sky, sky[k]) << k;
    ASSERT_EQ(st.trackers[1].cause & 2, 0) << k;  // the zenith is never Earth-blocked
  }
}

}  // namespace
}  // namespace stplace
