#pragma once
// Time (docs/model.md section 2). The clock of a simulation is the step index k;
// t_k = t0 + k * step_s is derived from it, so nothing drifts over a year.
// UTC is used as the time scale throughout (TT - UTC, about 69 s, moves the
// Sun by 0.0008 deg: below the model's accuracy).
#include <cstddef>
#include <string>
#include <string_view>

namespace stplace {

/// An instant, kept as days since J2000.0 (JD 2451545.0) on the UTC scale.
/// Days since J2000 keep ~1e-12 d resolution where a full Julian date keeps ~1e-10 d.
struct Epoch {
  double days_since_j2000 = 0.0;
  int year = 2000;  ///< civil year of the instant (UTC); the `paper` Sun model needs it

  double julian_date() const;
};

/// Days since J2000.0 of a UTC civil date and time, for the proleptic
/// Gregorian calendar (valid for years 1901..2099 as used here).
double days_since_j2000(int year, int month, int day, int hour, int minute, double second);

/// Parses ISO 8601 UTC "YYYY-MM-DDTHH:MM:SS[.fff](Z|+00:00)" or "YYYY-MM-DD".
/// Years 1901..2099. Throws std::invalid_argument with a readable reason.
Epoch parse_epoch(std::string_view text);

/// ISO 8601 text of an instant, to the millisecond, "Z" suffix.
std::string format_epoch(const Epoch& epoch, double offset_s = 0.0);

/// Greenwich mean sidereal angle (docs/model.md 4), rad in [0, 2 pi):
/// 280.46061837 deg + 360.98564736629 deg (JD - 2451545.0), JD on the UTC scale (UT1 taken
/// as UTC: 0.9 s at most, 0.004 deg). Only the Earth-fixed relays of section 17 use it.
double gmst_rad(double days_since_j2000);

/// K = floor(duration_s / step_s) with a 1e-9 tolerance, so 86400 / 0.1 gives 864000.
std::size_t step_count(double duration_s, double step_s);

}  // namespace stplace
