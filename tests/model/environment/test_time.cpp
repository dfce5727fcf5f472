#include <gtest/gtest.h>

#include <stdexcept>

#include "stplace/model/environment/time.hpp"

using namespace stplace;

TEST(Time, J2000IsNoonOfFirstJanuary2000) {
  // J2000.0 = 2000-01-01T12:00 (JD 2451545.0), by definition.
  EXPECT_DOUBLE_EQ(days_since_j2000(2000, 1, 1, 12, 0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(parse_epoch("2000-01-01T12:00:00Z").julian_date(), 2451545.0);
}

TEST(Time, JulianDatesOfKnownInstants) {
  // Meeus, Astronomical Algorithms, ch. 7: 1957-10-04.81 = JD 2436116.31;
  // 1987-06-19 12:00 = JD 2446966.0; 1988-01-27 00:00 = JD 2447187.5.
  EXPECT_NEAR(days_since_j2000(1957, 10, 4, 0, 0, 0.81 * 86400) + 2451545.0, 2436116.31, 1e-9);
  EXPECT_DOUBLE_EQ(days_since_j2000(1987, 6, 19, 12, 0, 0) + 2451545.0, 2446966.0);
  EXPECT_DOUBLE_EQ(days_since_j2000(1988, 1, 27, 0, 0, 0) + 2451545.0, 2447187.5);
  // The default epoch, 2026-03-21T00:00Z: JD 2461120.5.
  EXPECT_DOUBLE_EQ(parse_epoch("2026-03-21T00:00:00Z").julian_date(), 2461120.5);
}

TEST(Time, ParsesFractionalSecondsAndDateOnly) {
  const Epoch a = parse_epoch("2026-03-21T06:00:30.5Z");
  EXPECT_NEAR(a.days_since_j2000 - parse_epoch("2026-03-21").days_since_j2000,
              (6 * 3600 + 30.5) / 86400.0, 1e-12);
  EXPECT_EQ(a.year, 2026);
  EXPECT_EQ(parse_epoch("2026-03-21T00:00:00+00:00").days_since_j2000,
            parse_epoch("2026-03-21T00:00:00Z").days_since_j2000);
}

TEST(Time, RejectsMalformedInstants) {
  for (const char* bad :
       {"", "2026", "2026-13-01T00:00:00Z", "2026-02-29T00:00:00Z", "2026-03-21T24:00:00Z",
        "2026-03-21T00:00:00", "2026-03-21T00:00:00+01:00", "1800-01-01T00:00:00Z",
        "2026-03-21T00:00:60Z", "2026-3-21", "x026-03-21"})
    EXPECT_THROW(parse_epoch(bad), std::invalid_argument) << bad;
  EXPECT_NO_THROW(parse_epoch("2024-02-29T00:00:00Z"));  // a leap day
}

TEST(Time, FormatRoundTrips) {
  const Epoch e = parse_epoch("2026-03-21T00:00:00Z");
  EXPECT_EQ(format_epoch(e), "2026-03-21T00:00:00.000Z");
  EXPECT_EQ(format_epoch(e, 86400.0 * 365 + 3661.25), "2027-03-21T01:01:01.250Z");
}

TEST(Time, StepCountHasTolerance) {
  // docs/model.md section 2: 86400 / 0.1 gives 864000, not 863999.
  EXPECT_EQ(step_count(86400, 0.1), 864000u);
  EXPECT_EQ(step_count(86400, 10), 8640u);
  EXPECT_EQ(step_count(95, 10), 9u);
  EXPECT_EQ(step_count(10, 10), 1u);
}
