// Yaw steering (docs/model.md 19): the yaw-steered frame against the closed form of a
// circular orbit and the published values, against a finite-difference ground track over a
// rotating sphere, zero without the Earth's rotation, and the attitudes that refer to it.
#include <gtest/gtest.h>

#include <cmath>

#include "flight_fixture.hpp"
#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/dynamics/flight.hpp"

namespace stplace {
namespace {

FlightSetup yaw_setup(double altitude_km, double inclination_deg) {
  FlightSetup f = testing::circular_setup(altitude_km, inclination_deg);
  f.attitude.yaw_steering = true;
  f.replications = 1;
  f.j2 = J2Switches{false, false, false};  // Keplerian: the closed form's and the difference's
  return f;
}

// psi = atan2(-omega_E sin i cos u, n - omega_E cos i) for a circular Keplerian orbit, u the
// argument of latitude (KNOWN_VALUES: w = v - omega_E x r resolved in L).
double closed_form_yaw_rad(const FlightSetup& f, double u_rad) {
  const double a = f.elements.semi_major_axis_m, i = f.elements.inclination_rad;
  const double n = std::sqrt(f.constants.mu_m3_s2 / (a * a * a));
  const double w = f.attitude.earth_rotation_rad_s;
  return std::atan2(-w * std::sin(i) * std::cos(u_rad), n - w * std::cos(i));
}

TEST(Yaw, ACircularOrbitHasTheClosedFormAndThePublishedValues) {
  // Sun-synchronous inclinations of 500, 694 and 786 km; the yaw at the ascending node
  // (t = 0, u = 0) and the largest over a day at 10 s.
  const double cases[3][4] = {{500, 97.4018, -3.706826, 3.7068},
                              {694, 98.1635, -3.852469, 3.8525},
                              {786, 98.5441, -3.921315, 3.9213}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c[0]);
    FlightSetup f = yaw_setup(c[0], c[1]);
    Flight flight(f, 0);
    const double n = std::sqrt(f.constants.mu_m3_s2 / std::pow(f.elements.semi_major_axis_m, 3));
    double largest = 0;
    for (std::size_t k = 0; k < f.steps(); ++k) {
      const FlightStep s = flight.next();
      const double u = n * s.t_s;  // argument of latitude from the node, no J2
      ASSERT_NEAR(s.yaw_rad, closed_form_yaw_rad(f, u), 1e-11) << k;
      if (k == 0) EXPECT_NEAR(s.yaw_rad / kDeg, c[2], 5e-7);
      largest = std::max(largest, std::abs(s.yaw_rad / kDeg));
    }
    EXPECT_NEAR(largest, c[3], 1e-4);
  }
}

// x_Y is the direction in which the sub-satellite point moves over the rotating Earth:
// d/dt of r/|r| in a frame turning with the Earth, by a central difference (to 1e-9 deg), turned
// back to inertial axes and projected on L's horizontal plane. Circular and 400 x 2000 km.
TEST(Yaw, XYFollowsTheGroundTrackOverARotatingSphere) {
  for (const double apogee_km : {786.0, 2000.0}) {
    SCOPED_TRACE(apogee_km);
    FlightSetup f = yaw_setup(786, 98.5441);
    const double R = f.constants.earth_radius_m;
    if (apogee_km > 786) {
      f.elements = elements_from_radii(R + 400 * kKm, R + apogee_km * kKm);
      f.elements.inclination_rad = 63.4 * kDeg;
      f.elements.arg_perigee_rad = 30 * kDeg;
    }
    const Orbit orbit(f.elements, f.constants, f.j2);
    const double w = f.attitude.earth_rotation_rad_s;
    // The unit position in Earth-fixed axes (a turn of -w t about z_I).
    const auto fixed_unit = [&](double t) {
      const Vec3 r = normalized(orbit.state_I(t).r_m);
      const double c = std::cos(w * t), s = std::sin(w * t);
      return Vec3{c * r.x + s * r.y, -s * r.x + c * r.y, r.z};
    };
    double worst = 0;
    for (double t = 0; t < 6000; t += 97) {
      const double h = 0.1;  // the five-point central difference: error O(h^4)
      const Vec3 d = (1.0 / (12 * h)) * (8.0 * (fixed_unit(t + h) - fixed_unit(t - h)) -
                                         (fixed_unit(t + 2 * h) - fixed_unit(t - 2 * h)));
      const double c = std::cos(w * t), s = std::sin(w * t);
      const Vec3 d_I{c * d.x - s * d.y, s * d.x + c * d.y, d.z};
      const StateVector st = orbit.state_I(t);
      const Mat3 il = dcm_IL(st);
      const std::array<double, 2> cs = yaw_steering_cs(st, il, w);
      const Vec3 x_Y_I = cs[0] * il.col[0] + cs[1] * il.col[1];
      const Vec3 track = normalized(d_I);  // the angle by atan2: acos loses it near 0
      worst = std::max(worst, std::atan2(norm(cross(track, x_Y_I)), dot(track, x_Y_I)));
    }
    EXPECT_LT(worst / kDeg, 1e-9);
  }
}

TEST(Yaw, WithoutTheEarthsRotationThereIsNoYaw) {
  for (const double apogee_km : {786.0, 2000.0}) {
    FlightSetup f = yaw_setup(786, 98.5441);
    if (apogee_km > 786)
      f.elements = elements_from_radii(f.constants.earth_radius_m + 400 * kKm,
                                       f.constants.earth_radius_m + apogee_km * kKm);
    f.attitude.earth_rotation_rad_s = 0;
    f.duration_s = 20000;
    Flight flight(f, 0);
    for (std::size_t k = 0; k < f.steps(); ++k)
      ASSERT_LT(std::abs(flight.next().yaw_rad / kDeg), 1e-12) << k;
  }
}

// Imaging draws refer to Y (dcm_LB = dcm_LY Ry(pitch) Rx(roll)), eclipse and nadir fly Y
// itself, sun pointing keeps its TRIAD: the same steps as the flight without yaw steering.
TEST(Yaw, TheAttitudesReferToTheYawSteeredFrame) {
  FlightSetup f = yaw_setup(500, 97.4018);
  f.duration_s = 30000;
  FlightSetup plain = f;
  plain.attitude.yaw_steering = false;
  Flight steered(f, 3), unsteered(plain, 3);
  std::size_t seen[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < f.steps(); ++k) {
    const FlightStep a = steered.next(), b = unsteered.next();
    ASSERT_EQ(a.mode, b.mode) << k;
    const Mat3 ly =
        dcm_LY(yaw_steering_cs(a.state_I, dcm_IL(a.state_I), f.attitude.earth_rotation_rad_s));
    const Mat3 want = a.mode == AttitudeMode::sun_pointing ? b.dcm_LB
                      : a.mode == AttitudeMode::imaging
                          ? multiply(ly, dcm_LB_imaging(a.pitch_rad, a.roll_rad))
                          : ly;
    for (int c = 0; c < 3; ++c)
      ASSERT_LT(norm(a.dcm_LB.col[c] - want.col[c]), 1e-15) << k << " column " << c;
    ++seen[static_cast<int>(a.mode)];
  }
  EXPECT_GT(seen[static_cast<int>(AttitudeMode::imaging)], 100u);
  EXPECT_GT(seen[static_cast<int>(AttitudeMode::eclipse)], 100u);
  EXPECT_GT(seen[static_cast<int>(AttitudeMode::sun_pointing)], 100u);
}

}  // namespace
}  // namespace stplace
