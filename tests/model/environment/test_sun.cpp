#include <gtest/gtest.h>

#include <cmath>

#include "stplace/model/constants.hpp"
#include "stplace/model/environment/sun.hpp"

using namespace stplace;

namespace {

// Apparent ecliptic longitude of a unit vector in the mean equator of date,
// with the almanac's obliquity (deg).
double ecliptic_longitude_deg(Vec3 s, double days) {
  const double eps = (23.439 - 4e-7 * days) * kDeg;
  const double y = std::cos(eps) * s.y + std::sin(eps) * s.z;
  double lambda = std::atan2(y, s.x) / kDeg;
  return lambda < 0 ? lambda + 360 : lambda;
}

double angle_difference_deg(double a, double b) {
  return std::abs(std::remainder(a - b, 360.0));
}

}  // namespace

TEST(Sun, AlmanacMatchesMeeusExample25b) {
  // Meeus, Astronomical Algorithms 2nd ed., Example 25.b (VSOP87, full theory):
  // 1992-10-13 00:00 TD: apparent RA 13h13m30.749s = 198.378121 deg,
  // declination -7 deg 47' 01.74" = -7.783817 deg. The almanac formula claims 0.01 deg.
  const Epoch e = parse_epoch("1992-10-13T00:00:00Z");
  const SunEphemeris sun(SunModel::almanac, e);
  const Vec3 s = sun.direction_I(e.days_since_j2000);
  EXPECT_NEAR(norm(s), 1.0, 1e-15);
  EXPECT_NEAR(right_ascension(s) / kDeg, 198.378121, 0.01);
  EXPECT_NEAR(declination(s) / kDeg, -7.783817, 0.01);
}

TEST(Sun, AlmanacLongitudeAtPublishedEquinoxesAndSolstices) {
  // Instants when the apparent solar longitude is 0, 90, 180, 270 deg.
  // 2022: JPL DE405 (neoprogrammics equinox/solstice table, UT);
  // 2026: timeanddate / USNO, UTC to the minute (1 min = 0.0007 deg of solar motion).
  struct Event {
    const char* utc;
    double longitude_deg;
  };
  const Event events[] = {
      {"2022-03-20T15:33:24Z", 0},   {"2022-06-21T09:13:50Z", 90},  {"2022-09-23T01:04:26Z", 180},
      {"2022-12-21T21:48:13Z", 270}, {"2026-03-20T14:46:00Z", 0},   {"2026-06-21T08:24:00Z", 90},
      {"2026-09-23T00:05:00Z", 180}, {"2026-12-21T20:50:00Z", 270},
  };
  for (const Event& ev : events) {
    const Epoch e = parse_epoch(ev.utc);
    const SunEphemeris sun(SunModel::almanac, e);
    const Vec3 s = sun.direction_I(e.days_since_j2000);
    EXPECT_LT(angle_difference_deg(ecliptic_longitude_deg(s, e.days_since_j2000), ev.longitude_deg),
              0.01)
        << ev.utc;
  }
  // At the June solstice the declination is the obliquity, 23.436 deg in 2026.
  const Epoch june = parse_epoch("2026-06-21T08:24:00Z");
  EXPECT_NEAR(
      declination(SunEphemeris(SunModel::almanac, june).direction_I(june.days_since_j2000)) / kDeg,
      23.436, 0.01);
}

TEST(Sun, PaperModelIsItsOwnFormula) {
  // docs/model.md section 3, `paper`: a = 2 pi N / 365 from 21 March 00:00 UTC, delta = 23.5 deg.
  const Epoch e = parse_epoch("2026-01-10T00:00:00Z");
  const SunEphemeris sun(SunModel::paper, e);
  const double march21 = days_since_j2000(2026, 3, 21, 0, 0, 0);
  const Vec3 s0 = sun.direction_I(march21);
  EXPECT_NEAR(s0.x, 1.0, 1e-15);
  EXPECT_NEAR(s0.y, 0.0, 1e-15);
  // 91.25 days later: a = 90 deg, S = (0, cos 23.5, sin 23.5).
  const Vec3 s1 = sun.direction_I(march21 + 91.25);
  EXPECT_NEAR(s1.x, 0.0, 1e-12);
  EXPECT_NEAR(s1.y, std::cos(23.5 * kDeg), 1e-12);
  EXPECT_NEAR(s1.z, std::sin(23.5 * kDeg), 1e-12);
  // Before 21 March N is negative: the formula runs backwards, not from the previous year.
  const double n = e.days_since_j2000 - march21;
  const double a = 2 * kPi * n / 365;
  const Vec3 s2 = sun.direction_I(e.days_since_j2000);
  EXPECT_NEAR(s2.x, std::cos(a), 1e-12);
  EXPECT_NEAR(s2.z, std::sin(a) * std::sin(23.5 * kDeg), 1e-12);
}

TEST(Sun, PaperModelDiffersFromAlmanacByAFewDegrees) {
  // docs/model.md (Validation): the paper's model is off by up to about 3.5 deg in 2026.
  const Epoch e = parse_epoch("2026-01-01T00:00:00Z");
  const SunEphemeris paper(SunModel::paper, e), almanac(SunModel::almanac, e);
  double worst = 0;
  for (int d = 0; d < 365; ++d) {
    const double days = e.days_since_j2000 + d;
    worst = std::max(worst, angle_between(paper.direction_I(days), almanac.direction_I(days)));
  }
  EXPECT_GT(worst / kDeg, 1.0);
  EXPECT_LT(worst / kDeg, 4.0);
}

TEST(Sun, AlmanacObliquityExpansionMatchesTheFormula) {
  // The second-order expansion of sin/cos(eps) about J2000 against std::sin/std::cos of the
  // formula's eps = 23.439 - 4e-7 n deg, at the ends of the formula's 1950..2050 range.
  for (double n : {-18262.0, -1.0, 0.0, 9576.5, 18262.0}) {
    const SunEphemeris sun(SunModel::almanac, parse_epoch("2026-03-21"));
    const double L = 280.460 + 0.9856474 * n;
    const double g = (357.528 + 0.9856003 * n) * kDeg;
    const double lambda = (L + 1.915 * std::sin(g) + 0.020 * std::sin(2 * g)) * kDeg;
    const double eps = (23.439 - 4e-7 * n) * kDeg;
    const Vec3 expected{std::cos(lambda), std::cos(eps) * std::sin(lambda),
                        std::sin(eps) * std::sin(lambda)};
    EXPECT_LT(norm(sun.direction_I(n) - expected), 1e-11) << n;
  }
}
