// The Moon (docs/model.md section 11) against published positions and the 2026 eclipses.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stplace/model/constants.hpp"
#include "stplace/model/environment/moon.hpp"
#include "stplace/model/environment/sun.hpp"
#include "stplace/model/environment/time.hpp"

using namespace stplace;

namespace {

double days_at(int y, int mo, int d, int h, int mi) {
  return days_since_j2000(y, mo, d, h, mi, 0.0);
}

// Geocentric Sun-Moon elongation, deg, with the model's almanac Sun.
double elongation_deg(double days) {
  const SunEphemeris sun(SunModel::almanac, Epoch{days, 2026});
  return angle_between(moon_state_I(days).r_m, sun.direction_I(days)) / kDeg;
}

}  // namespace

// Meeus, Astronomical Algorithms (2nd ed., 1998), example 47.a: 1992 April 12, 0h TD.
// Geometric position referred to the mean ecliptic and equinox of date: longitude
// 133.162655 deg, latitude -3.229126 deg, distance 368409.7 km. eraMoon98 is the
// same truncated ELP-2000/82 series, so the agreement is far inside its 10" accuracy.
TEST(Moon, MeeusExample47a) {
  const double days = 2448724.5 - 2451545.0;  // JD 2448724.5, taken as TT
  const Vec3 r = moon_state_I(days).r_m;
  // Mean equator of date -> mean ecliptic of date: rotate about x by the mean
  // obliquity (IAU 2006: 84381.406" - 46.836769" T, T in Julian centuries).
  const double T = days / 36525.0;
  const double eps = (84381.406 - 46.836769 * T) / 3600.0 * kDeg;
  const Vec3 ecl{r.x, std::cos(eps) * r.y + std::sin(eps) * r.z,
                 -std::sin(eps) * r.y + std::cos(eps) * r.z};
  const double lon = std::atan2(ecl.y, ecl.x) / kDeg;
  const double lat = std::asin(ecl.z / norm(ecl)) / kDeg;
  EXPECT_NEAR(lon, 133.162655, 0.0005);
  EXPECT_NEAR(lat, -3.229126, 0.0005);
  EXPECT_NEAR(norm(r) / 1000.0, 368409.7, 1.0);
}

// The 2026 eclipses (any eclipse almanac): the Moon is new at a solar eclipse
// (geocentric elongation below 1.6 deg) and full at a lunar one (above 178.5 deg).
TEST(Moon, The2026EclipsesAreNewAndFullMoons) {
  const double solar[] = {days_at(2026, 2, 17, 12, 12), days_at(2026, 8, 12, 17, 46)};
  const double lunar[] = {days_at(2026, 3, 3, 11, 33), days_at(2026, 8, 28, 4, 13)};
  for (double d : solar) {
    EXPECT_LT(elongation_deg(d), 1.6);
    const SunEphemeris sun(SunModel::almanac, Epoch{d, 2026});
    EXPECT_LT(moon_illumination(moon_state_I(d).r_m, sun.direction_I(d)), 0.001);
  }
  for (double d : lunar) {
    EXPECT_GT(elongation_deg(d), 178.5);
    const SunEphemeris sun(SunModel::almanac, Epoch{d, 2026});
    EXPECT_GT(moon_illumination(moon_state_I(d).r_m, sun.direction_I(d)), 0.999);
  }
  // Half-way: first quarter 2026-02-24 12:27 UTC (USNO), elongation near 90 deg.
  EXPECT_NEAR(elongation_deg(days_at(2026, 2, 24, 12, 27)), 90.0, 1.5);
}

// The interpolated track against the exact series over a year, at instants that
// fall everywhere between the samples: within 0.005 deg (docs/model.md 11 allows that);
// the cubic Hermite form is far better.
TEST(Moon, InterpolatedTrackWithinFiveThousandthsOfADegreeOverAYear) {
  const double epoch = days_at(2026, 1, 1, 0, 0);
  const double year_s = 365.25 * kSecondsPerDay;
  const SunEphemeris sun(SunModel::almanac, Epoch{epoch, 2026});
  const MoonTrack track(epoch, 0.0, year_s, sun);
  double worst = 0, worst_k = 0;
  for (double t = 0; t <= year_s; t += 7919.0) {
    const double days = epoch + t / kSecondsPerDay;
    const Vec3 exact = moon_state_I(days).r_m;
    worst = std::max(worst, angle_between(track.position_I_m(t), exact) / kDeg);
    EXPECT_NEAR(norm(track.position_I_m(t)) / norm(exact), 1.0, 1e-7);
    worst_k = std::max(
        worst_k, std::abs(track.illumination(t) - moon_illumination(exact, sun.direction_I(days))));
  }
  // Linear over h = 3600 s: at most (psi' h)^2 / 16 = 7.4e-6 for the elongation's 15
  // deg/day at perigee (12.2 on average), k = (1 - cos psi) / 2.
  EXPECT_LT(worst_k, 1e-5);
  EXPECT_LT(worst, 0.005);
  // What cubic Hermite at 3600 s really gives (the issue measured 2.4e-5 deg), the
  // precession matrix held for a block of 8 samples (8 h, 50" a year: 1.2e-5 deg) with it.
  EXPECT_LT(worst, 5e-5);
  RecordProperty("worst_interpolation_error_deg", std::to_string(worst));
}

// at_many (the history build's blocks) against at() one time at a time, bit for bit:
// times in runs across several segments (steps of 7 s, so runs of 85 or 86), a run that
// ends inside a 64-time chunk, times before the window and after it (the first and last
// segments' extrapolation), and a single time.
TEST(Moon, ManyTimesAtOnceAreEachTimeAlone) {
  const double epoch = days_at(2026, 3, 1, 0, 0);
  const SunEphemeris sun(SunModel::almanac, Epoch{epoch, 2026});
  const MoonTrack track(epoch, 1000.0, 5000.0, sun);
  std::vector<double> t;
  for (double s = -2000.0; s < 9000.0; s += 7.0) t.push_back(s);
  const std::size_t n = t.size();
  std::vector<double> x(n), y(n), z(n), k(n);
  track.at_many(t.data(), n, x.data(), y.data(), z.data(), k.data());
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 r;
    double ki = 0;
    track.at(t[i], r, ki);
    ASSERT_EQ(x[i], r.x) << t[i];
    ASSERT_EQ(y[i], r.y) << t[i];
    ASSERT_EQ(z[i], r.z) << t[i];
    ASSERT_EQ(k[i], ki) << t[i];
  }
  double x1, y1, z1, k1;
  track.at_many(&t[400], 1, &x1, &y1, &z1, &k1);
  EXPECT_EQ(x1, x[400]);
  EXPECT_EQ(k1, k[400]);
}
