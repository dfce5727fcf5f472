#include <gtest/gtest.h>

#include <cmath>

#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/environment/sun.hpp"

using namespace stplace;

namespace {

const Constants kC;  // docs/model.md section 1 defaults
const double kR = kC.earth_radius_m;

OrbitElements circular(double altitude_km, double inclination_deg) {
  OrbitElements e = elements_from_radii(kR + altitude_km * kKm, kR + altitude_km * kKm);
  e.inclination_rad = inclination_deg * kDeg;
  return e;
}

}  // namespace

TEST(Kepler, ResidualBelow1e12ForEveryEccentricity) {
  // docs/model.md section 4: E - e sin E = M solved to 1e-12 rad for every e in [0, 0.99].
  double worst = 0;
  for (double e : {0.0, 1e-6, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95, 0.98, 0.99}) {
    for (int j = -200; j <= 200; ++j) {
      const double M = j * 0.05 + 1e-3;  // beyond +-2 pi too
      const double E = solve_kepler(M, e);
      worst = std::max(worst, std::abs(E - e * std::sin(E) - M));
    }
  }
  EXPECT_LT(worst, 1e-12);
  // Hard corners: M near 0 with e = 0.99, and exactly pi.
  for (double M : {1e-9, -1e-9, 1e-4, kPi, -kPi}) {
    const double E = solve_kepler(M, 0.99);
    EXPECT_LT(std::abs(E - 0.99 * std::sin(E) - M), 1e-12) << M;
  }
}

TEST(Orbit, SunSynchronousInclinations) {
  // docs/model.md (Validation) (Vallado, secular J2 rates): 97.40 deg at 500 km, 98.16 deg at 694
  // km, 98.21 deg for a = 7083.1 km.
  EXPECT_NEAR(sun_synchronous_inclination(kR + 500e3, 0, kC) / kDeg, 97.40, 0.005);
  EXPECT_NEAR(sun_synchronous_inclination(kR + 694e3, 0, kC) / kDeg, 98.16, 0.005);
  EXPECT_NEAR(sun_synchronous_inclination(7083.1e3, 0, kC) / kDeg, 98.21, 0.005);
  // Above about 5975 km altitude no inclination is fast enough.
  EXPECT_LT(sun_synchronous_inclination(kR + 7000e3, 0, kC), 0);
}

TEST(Orbit, SunSynchronousNodeRateIsOneTurnPerTropicalYear) {
  // 360 deg / 365.2422 d = 0.98565 deg/day (definition).
  OrbitElements e = circular(500, 0);
  e.inclination_rad = sun_synchronous_inclination(e.semi_major_axis_m, 0, kC);
  const SecularRates r = secular_rates(e, kC, {});
  EXPECT_NEAR(r.raan_rad_s / kDeg * 86400, 0.98565, 1e-5);
  // Argument-of-perigee rate at 500 km SSO: -3.51 deg/day (docs/model.md (Validation)).
  EXPECT_NEAR(r.arg_perigee_rad_s / kDeg * 86400, -3.51, 0.005);
}

TEST(Orbit, Periods) {
  // Keplerian period of a 500 km circular orbit: 94.62 min (2 pi sqrt(a^3/mu)).
  const Orbit o500(circular(500, 97.4), kC, {});
  EXPECT_NEAR(o500.keplerian_period_s() / 60, 94.62, 0.005);
  // SPOT-6/7 class, 694 km SSO: nodal period 98.77 min (Airbus sheet: 98.79 min).
  OrbitElements e694 = circular(694, 0);
  e694.inclination_rad = sun_synchronous_inclination(e694.semi_major_axis_m, 0, kC);
  EXPECT_NEAR(Orbit(e694, kC, {}).nodal_period_s() / 60, 98.77, 0.02);
  // a = 7083.1 km SSO: period 98.88 min (public SSO calculators quote the Keplerian period).
  OrbitElements e7083 = elements_from_radii(7083.1e3, 7083.1e3);
  e7083.inclination_rad = sun_synchronous_inclination(7083.1e3, 0, kC);
  EXPECT_NEAR(Orbit(e7083, kC, {}).keplerian_period_s() / 60, 98.88, 0.01);
}

TEST(Orbit, StateIsOnTheEllipseWithTheRightEnergyAndMomentum) {
  OrbitElements e = elements_from_radii(kR + 300e3, kR + 1500e3);
  e.inclination_rad = 63.4 * kDeg;
  e.raan_rad = 40 * kDeg;
  e.arg_perigee_rad = 270 * kDeg;
  const Orbit o(e, kC, {false, false, false});
  const double a = e.semi_major_axis_m, ecc = e.eccentricity;
  for (double t = 0; t < 6000; t += 97) {
    const StateVector s = o.state_I(t);
    const double r = norm(s.r_m), v = norm(s.v_m_s);
    // Vis-viva and the angular momentum sqrt(mu p), both independent of the anomaly.
    EXPECT_NEAR(v * v / 2 - kC.mu_m3_s2 / r, -kC.mu_m3_s2 / (2 * a), 1e-6 * kC.mu_m3_s2 / a);
    EXPECT_NEAR(norm(cross(s.r_m, s.v_m_s)), std::sqrt(kC.mu_m3_s2 * a * (1 - ecc * ecc)), 1e-3);
    // The orbit normal has the inclination asked.
    EXPECT_NEAR(std::acos(normalized(cross(s.r_m, s.v_m_s)).z), e.inclination_rad, 1e-12);
  }
  // Perigee at t = 0 (M = 0): r = a (1 - e), over the southern hemisphere (argp 270 deg).
  const StateVector p = o.state_I(0);
  EXPECT_NEAR(norm(p.r_m), kR + 300e3, 1e-3);
  EXPECT_LT(p.r_m.z, 0);
}

TEST(Orbit, NodeDriftsAtTheJ2RateAndCanBeSwitchedOff) {
  const OrbitElements e = circular(500, 51.6);
  const Orbit drifting(e, kC, {}), fixed(e, kC, {false, false, false});
  const double day = 86400;
  auto node_of = [](const StateVector& s) {
    const Vec3 h = cross(s.r_m, s.v_m_s);
    return std::atan2(h.x, -h.y);
  };
  const double expected = -1.5 * std::sqrt(kC.mu_m3_s2 / std::pow(e.semi_major_axis_m, 3)) * kC.j2 *
                          std::pow(kR / e.semi_major_axis_m, 2) * std::cos(51.6 * kDeg) * day;
  EXPECT_NEAR(
      std::remainder(node_of(drifting.state_I(day)) - node_of(drifting.state_I(0)), 2 * kPi),
      expected, 1e-9);
  EXPECT_NEAR(std::remainder(node_of(fixed.state_I(day)) - node_of(fixed.state_I(0)), 2 * kPi), 0,
              1e-12);
  // The mean-motion correction changes dM/dt only.
  const Orbit no_mm(e, kC, {true, true, false});
  EXPECT_DOUBLE_EQ(no_mm.rates().mean_anomaly_rad_s, no_mm.mean_motion_rad_s());
  EXPECT_GT(drifting.rates().mean_anomaly_rad_s, drifting.mean_motion_rad_s());  // 3cos^2 i - 1 > 0
}

TEST(Geometry, EarthAngularRadius) {
  // docs/model.md (Validation): asin(R/(R+h)) = 68.02 deg at 500 km, 64.40 deg at 694 km
  // (atan2(R, R+h) = 42.8 deg is the known wrong answer).
  EXPECT_NEAR(angular_radius(kR, kR + 500e3) / kDeg, 68.02, 0.005);
  EXPECT_NEAR(angular_radius(kR, kR + 694e3) / kDeg, 64.40, 0.005);
  EXPECT_DOUBLE_EQ(angular_radius(kR + 100e3, kR + 50e3), kPi / 2);  // inside the atmosphere shell
}

TEST(Eclipse, ClosedFormFractionsFromKnownValues) {
  // docs/model.md (Validation) table (cylindrical shadow, circular orbit).
  struct Row {
    double h_km, beta_deg, fraction;
  };
  for (const Row& row :
       {Row{400, 0, 0.3901}, Row{500, 0, 0.3779}, Row{500, 15, 0.3733}, Row{500, 30, 0.3577},
        Row{500, 45, 0.3224}, Row{500, 60, 0.2307}, Row{500, 65, 0.1537}, Row{500, 68.1, 0.0},
        Row{600, 0, 0.3670}, Row{800, 0, 0.3483}})
    EXPECT_NEAR(circular_eclipse_fraction(row.h_km * kKm, row.beta_deg * kDeg, kR), row.fraction,
                5e-5)
        << row.h_km << " km, beta " << row.beta_deg;
}

TEST(Eclipse, SampledShadowMatchesTheClosedForm) {
  // Fly a circular orbit with a fixed Sun at beta above its plane and count shadow samples:
  // an independent check of in_cylindrical_shadow against the closed form.
  for (double beta_deg : {0.0, 30.0, 60.0, 65.0, 70.0}) {
    OrbitElements e = circular(500, 90);
    const Orbit o(e, kC, {false, false, false});
    // Orbit normal for i = 90, node 0 is -y; put the Sun at beta towards it.
    const Vec3 n = normalized(cross(o.state_I(0).r_m, o.state_I(0).v_m_s));
    const Vec3 in_plane = normalized(o.state_I(0).r_m);
    const double b = beta_deg * kDeg;
    const Vec3 sun = std::cos(b) * in_plane + std::sin(b) * n;
    EXPECT_NEAR(beta_angle(o.state_I(0), sun), b, 1e-12);
    const int samples = 200000;
    int shadow = 0;
    for (int j = 0; j < samples; ++j)
      shadow += in_cylindrical_shadow(o.state_I(o.keplerian_period_s() * j / samples).r_m, sun, kR);
    EXPECT_NEAR(double(shadow) / samples, circular_eclipse_fraction(500e3, b, kR), 2e-5)
        << beta_deg;
  }
}

TEST(Orbit, CircularShortcutAgreesWithTheGeneralPath) {
  // The e = 0 path (argument of latitude) against the Kepler path at e = 1e-12.
  OrbitElements e0 = circular(500, 97.4);
  e0.raan_rad = 1.0;
  e0.arg_perigee_rad = 0.7;
  e0.mean_anomaly_rad = 2.0;
  OrbitElements e1 = e0;
  e1.eccentricity = 1e-12;
  const Orbit a(e0, kC, {}), b(e1, kC, {});
  for (double t : {0.0, 1234.5, 86400.0, 3e7}) {
    EXPECT_LT(norm(a.state_I(t).r_m - b.state_I(t).r_m), 1e-3) << t;
    EXPECT_LT(norm(a.state_I(t).v_m_s - b.state_I(t).v_m_s), 1e-6) << t;
  }
}
