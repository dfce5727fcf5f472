// Tabulated orbits and attitudes (ephemeris.hpp): interpolation against its error bound,
// rotations against hand-computed ones, the frames against published precession.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/ephemeris.hpp"
#include "stplace/model/dynamics/orbit.hpp"

namespace stplace {
namespace {

// A circular orbit in the x-y plane: x = R cos(w t), y = R sin(w t). Every derivative of
// a component is bounded by R w^k, so the interpolation error has a closed-form bound.
constexpr double kR = 6878137.0, kW = 2.0 * kPi / 5677.0;

OrbitSegment circle(double h_s, std::size_t n, Interpolation method, int degree) {
  OrbitSegment s;
  s.method = method;
  s.degree = degree;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * h_s;
    s.records.push_back({t,
                         {kR * std::cos(kW * t), kR * std::sin(kW * t), 0},
                         {-kR * kW * std::sin(kW * t), kR * kW * std::cos(kW * t), 0}});
  }
  return s;
}

double factorial(int n) {
  return n <= 1 ? 1.0 : n * factorial(n - 1);
}

// |f - p| <= max|f^(n+1)| / (n+1)! prod |t - t_i| (Lagrange through n+1 nodes), and with
// doubled nodes (Hermite) the product of squares over (2m)!.
TEST(OrbitEphemeris, LagrangeErrorWithinItsBoundAndOfOrderEight) {
  const double h = 60;
  const OrbitEphemeris e({circle(h, 200, Interpolation::lagrange, 7)});
  double worst_ratio = 0, worst_error = 0;
  for (int k = 10; k < 190; ++k) {
    const double t = (k + 0.5) * h;  // midway: where the error is largest
    const StateVector s = e.state_I(t);
    const double error = norm(s.r_m - Vec3{kR * std::cos(kW * t), kR * std::sin(kW * t), 0});
    // The 8 nodes centred on t: k-3 .. k+4.
    double product = 1;
    for (int i = k - 3; i <= k + 4; ++i) product *= std::abs(t - i * h);
    const double bound = std::sqrt(2.0) * kR * std::pow(kW, 8) / factorial(8) * product;
    EXPECT_LE(error, bound) << t;
    worst_ratio = std::max(worst_ratio, error / bound);
    worst_error = std::max(worst_error, error);
  }
  EXPECT_GT(worst_ratio, 0.3);   // the bound is nearly reached: the test can fail
  EXPECT_LT(worst_error, 1e-3);  // below a millimetre at 60 s spacing
  // Order 8: half the spacing, 2^8 = 256 times less error (the worst over the same span;
  // 300 s against 150 s, so that both stay far above the rounding of 7e6 m positions).
  const auto worst_over = [](double spacing) {
    const OrbitEphemeris table(
        {circle(spacing, static_cast<std::size_t>(60000 / spacing), Interpolation::lagrange, 7)});
    double worst = 0;
    for (double t = 3000 + spacing / 2; t < 57000; t += spacing)
      worst = std::max(worst, norm(table.state_I(t).r_m -
                                   Vec3{kR * std::cos(kW * t), kR * std::sin(kW * t), 0}));
    return worst;
  };
  EXPECT_NEAR(std::log2(worst_over(300) / worst_over(150)), 8.0, 0.2);
}

TEST(OrbitEphemeris, HermiteUsesVelocitiesAndStaysWithinItsBound) {
  const double h = 120;
  const OrbitEphemeris e({circle(h, 100, Interpolation::hermite, 7)});  // 4 records
  for (int k = 5; k < 90; ++k) {
    const double t = (k + 0.37) * h;
    const StateVector s = e.state_I(t);
    const Vec3 r{kR * std::cos(kW * t), kR * std::sin(kW * t), 0};
    const Vec3 v{-kR * kW * std::sin(kW * t), kR * kW * std::cos(kW * t), 0};
    double product = 1;
    for (int i = k - 1; i <= k + 2; ++i) product *= (t - i * h) * (t - i * h);
    const double bound = std::sqrt(2.0) * kR * std::pow(kW, 8) / factorial(8) * product;
    EXPECT_LE(norm(s.r_m - r), bound) << t;
    EXPECT_LT(norm(s.v_m_s - v), 1e-5);  // the derivative of the same polynomial, m/s
  }
  // At a record it returns the record.
  const StateVector at = e.state_I(20 * h);
  EXPECT_NEAR(at.r_m.x, kR * std::cos(kW * 20 * h), 1e-6);
  EXPECT_NEAR(at.v_m_s.y, kR * kW * std::cos(kW * 20 * h), 1e-9);
}

TEST(OrbitEphemeris, CoverageAcrossSegmentsAndGaps) {
  OrbitSegment a = circle(60, 11, Interpolation::lagrange, 3);  // 0 .. 600 s
  OrbitSegment b = circle(60, 11, Interpolation::lagrange, 3);
  for (OrbitRecord& r : b.records) r.t_s += 600;  // 600 .. 1200 s: touches a
  OrbitSegment c = circle(60, 11, Interpolation::lagrange, 3);
  for (OrbitRecord& r : c.records) r.t_s += 1500;  // 1500 .. 2100 s: a gap before it
  const OrbitEphemeris e({c, a, b});
  EXPECT_TRUE(e.covers(0, 1200));
  EXPECT_TRUE(e.covers(100, 1100));
  EXPECT_FALSE(e.covers(100, 1300));
  EXPECT_FALSE(e.covers(-1, 100));
  EXPECT_TRUE(e.covers(1500, 2100));
  EXPECT_EQ(e.start_s(), 0);
  EXPECT_EQ(e.stop_s(), 2100);
  EXPECT_THROW(e.state_I(1300), std::out_of_range);
}

Mat3 rotation_z(double a) {
  Mat3 m;
  m.col[0] = {std::cos(a), std::sin(a), 0};
  m.col[1] = {-std::sin(a), std::cos(a), 0};
  return m;
}

TEST(Quaternion, MatrixRoundTripAndHandValues) {
  // A rotation by 90 deg about z: q = (cos 45, 0, 0, sin 45).
  const Quaternion q = quaternion_of(rotation_z(kPi / 2));
  EXPECT_NEAR(q.w, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(q.z, std::sqrt(0.5), 1e-15);
  const Vec3 x_rotated = apply(matrix_of(q), {1, 0, 0});
  EXPECT_NEAR(x_rotated.y, 1.0, 1e-15);
  // An arbitrary rotation survives matrix -> quaternion -> matrix.
  const Quaternion r = slerp({1, 0, 0, 0}, {0.5, 0.5, -0.5, 0.5}, 0.7);
  const Mat3 m = matrix_of(r), back = matrix_of(quaternion_of(m));
  for (int j = 0; j < 3; ++j) EXPECT_LT(norm(m.col[j] - back.col[j]), 1e-14);
  // The product composes as the matrices do.
  const Quaternion a = quaternion_of(rotation_z(0.3)), b = r;
  const Mat3 ab = matrix_of(a * b), expected = multiply(matrix_of(a), matrix_of(b));
  for (int j = 0; j < 3; ++j) EXPECT_LT(norm(ab.col[j] - expected.col[j]), 1e-14);
}

TEST(Quaternion, SlerpTurnsAtAConstantRateTheShorterWay) {
  const Quaternion a = quaternion_of(rotation_z(0.2)), b = quaternion_of(rotation_z(1.0));
  const Mat3 mid = matrix_of(slerp(a, b, 0.25));
  EXPECT_NEAR(std::atan2(mid.col[0].y, mid.col[0].x), 0.4, 1e-14);
  // -b is the same rotation: the same path.
  const Mat3 mid2 = matrix_of(slerp(a, {-b.w, -b.x, -b.y, -b.z}, 0.25));
  EXPECT_NEAR(std::atan2(mid2.col[0].y, mid2.col[0].x), 0.4, 1e-14);
}

TEST(AttitudeEphemeris, SlerpAndTheIntervalsRateInBodyAxes) {
  // The body turns about its own z by 0.8 rad in 40 s: 0.02 rad/s about +z_B.
  const AttitudeEphemeris e({{0, quaternion_of(rotation_z(0.1))},
                             {40, quaternion_of(rotation_z(0.9))},
                             {50, quaternion_of(rotation_z(0.9))}});
  Vec3 rate;
  const Mat3 m = e.dcm_IB(10, &rate);
  EXPECT_NEAR(std::atan2(m.col[0].y, m.col[0].x), 0.3, 1e-14);
  EXPECT_NEAR(rate.z, 0.02, 1e-15);
  EXPECT_NEAR(rate.x, 0.0, 1e-15);
  e.dcm_IB(45, &rate);
  EXPECT_NEAR(norm(rate), 0.0, 1e-15);  // holding
  EXPECT_TRUE(e.covers(0, 50));
  EXPECT_FALSE(e.covers(0, 50.5));
}

TEST(Frames, PrecessionMovesThePoleByThetaA) {
  EXPECT_LT(norm(apply(eme2000_to_I(0.0), {1, 2, 3}) - Vec3{1, 2, 3}), 1e-12);
  // IAU 2006 (Capitaine et al. 2003, as in ERFA): the mean pole of date is theta_A =
  // 2004.191903" T - 0.4294934" T^2 from the J2000 pole, T in Julian centuries.
  const double days = 9574.5;  // 2026-03-21
  const double T = days / 36525.0;
  const double theta_a = (2004.191903 * T - 0.4294934 * T * T) / 3600.0 * kDeg;
  const Mat3 p = eme2000_to_I(days);
  const Vec3 pole_of_date_in_j2000 = apply_transpose(p, {0, 0, 1});
  EXPECT_NEAR(angle_between(pole_of_date_in_j2000, {0, 0, 1}), theta_a, 1e-8);  // 2 mas
  // GCRF differs from EME2000 by the frame bias, about 23 milliarcseconds.
  const Vec3 x_gcrf = apply(gcrf_to_I(days), {1, 0, 0}), x_eme = apply(p, {1, 0, 0});
  const double bias_mas = angle_between(x_gcrf, x_eme) / kDeg * 3.6e6;
  EXPECT_GT(bias_mas, 10);
  EXPECT_LT(bias_mas, 30);
}

TEST(Frames, LeapSeconds) {
  EXPECT_EQ(tai_minus_utc_s(9574.5), 37.0);  // since 2017-01-01 (IERS Bulletin C)
  EXPECT_EQ(tai_minus_utc_s(-365.5), 32.0);  // 1999-01-01 .. 2005-12-31
}

TEST(OrbitElements, FromStateRecoversTheElements) {
  OrbitElements el;
  el.semi_major_axis_m = 7000e3;
  el.eccentricity = 0.05;
  el.inclination_rad = 63.4 * kDeg;
  el.raan_rad = 120 * kDeg;
  el.arg_perigee_rad = 270 * kDeg;
  el.mean_anomaly_rad = 40 * kDeg;
  const Constants c;
  const Orbit orbit(el, c, {false, false, false});
  const OrbitElements back = elements_from_state(orbit.state_I(0.0), c.mu_m3_s2);
  EXPECT_NEAR(back.semi_major_axis_m, el.semi_major_axis_m, 1e-3);
  EXPECT_NEAR(back.eccentricity, el.eccentricity, 1e-12);
  EXPECT_NEAR(back.inclination_rad, el.inclination_rad, 1e-12);
  EXPECT_NEAR(back.raan_rad, el.raan_rad, 1e-12);
  EXPECT_NEAR(back.arg_perigee_rad, el.arg_perigee_rad, 1e-10);
  EXPECT_NEAR(back.mean_anomaly_rad, el.mean_anomaly_rad, 1e-10);
  // Circular: the argument of latitude goes into the mean anomaly.
  el.eccentricity = 0;
  const Orbit round(el, c, {false, false, false});
  const OrbitElements b2 = elements_from_state(round.state_I(0.0), c.mu_m3_s2);
  EXPECT_EQ(b2.eccentricity, 0.0);
  EXPECT_NEAR(b2.mean_anomaly_rad, std::fmod(el.arg_perigee_rad + el.mean_anomaly_rad, 2 * kPi),
              1e-9);
  EXPECT_THROW(elements_from_state({{7000e3, 0, 0}, {0, 20000, 0}}, c.mu_m3_s2),
               std::invalid_argument);
}

}  // namespace
}  // namespace stplace
