#include "stplace/model/environment/time.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "stplace/model/constants.hpp"

namespace stplace {
namespace {

// Days from 1970-01-01 to a proleptic Gregorian date (the era-based civil
// calendar algorithm: 400-year eras of 146097 days).
long days_from_civil(long y, long m, long d) {
  y -= m <= 2 ? 1 : 0;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const long yoe = y - era * 400;
  const long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

void civil_from_days(long z, long& y, long& m, long& d) {
  z += 719468;
  const long era = (z >= 0 ? z : z - 146096) / 146097;
  const long doe = z - era * 146097;
  const long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const long mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp < 10 ? mp + 3 : mp - 9;
  y = yoe + era * 400 + (m <= 2 ? 1 : 0);
}

constexpr long kJ2000DayFrom1970 = 10957;  // 2000-01-01

bool is_leap(long y) {
  return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

int days_in_month(long y, long m) {
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && is_leap(y) ? 29 : kDays[m - 1];
}

// Reads exactly `width` digits at text[pos].
int read_digits(std::string_view text, std::size_t pos, std::size_t width, const char* field) {
  int value = 0;
  if (pos + width > text.size()) throw std::invalid_argument(std::string("missing ") + field);
  const auto* first = text.data() + pos;
  const auto [end, ec] = std::from_chars(first, first + width, value);
  if (ec != std::errc() || end != first + width)
    throw std::invalid_argument(std::string("bad ") + field);
  return value;
}

void expect_char(std::string_view text, std::size_t pos, char c) {
  if (pos >= text.size() || text[pos] != c)
    throw std::invalid_argument(std::string("expected '") + c + "' at character " +
                                std::to_string(pos + 1));
}

}  // namespace

double Epoch::julian_date() const {
  return kJ2000JulianDate + days_since_j2000;
}

double days_since_j2000(int year, int month, int day, int hour, int minute, double second) {
  const long days = days_from_civil(year, month, day) - kJ2000DayFrom1970;
  return static_cast<double>(days) - 0.5 +
         (hour * 3600.0 + minute * 60.0 + second) / kSecondsPerDay;
}

Epoch parse_epoch(std::string_view text) {
  const std::string_view form = "expected ISO 8601 UTC like 2026-03-21T00:00:00Z";
  try {
    const int year = read_digits(text, 0, 4, "year");
    expect_char(text, 4, '-');
    const int month = read_digits(text, 5, 2, "month");
    expect_char(text, 7, '-');
    const int day = read_digits(text, 8, 2, "day");
    int hour = 0, minute = 0;
    double second = 0;
    if (text.size() > 10) {
      if (text[10] != 'T' && text[10] != ' ') expect_char(text, 10, 'T');
      hour = read_digits(text, 11, 2, "hour");
      expect_char(text, 13, ':');
      minute = read_digits(text, 14, 2, "minute");
      expect_char(text, 16, ':');
      second = read_digits(text, 17, 2, "second");
      std::size_t pos = 19;
      if (pos < text.size() && text[pos] == '.') {
        double scale = 0.1;
        ++pos;
        const std::size_t start = pos;
        while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') {
          second += (text[pos] - '0') * scale;
          scale *= 0.1;
          ++pos;
        }
        if (pos == start) throw std::invalid_argument("no digits after the decimal point");
      }
      const std::string_view zone = text.substr(pos);
      if (zone != "Z" && zone != "+00:00")
        throw std::invalid_argument("the time zone must be Z (UTC)");
    }
    if (year < 1901 || year > 2099) throw std::invalid_argument("year must be 1901..2099");
    if (month < 1 || month > 12) throw std::invalid_argument("month must be 1..12");
    if (day < 1 || day > days_in_month(year, month))
      throw std::invalid_argument("day out of range for the month");
    if (hour > 23 || minute > 59 || second >= 60.0)
      throw std::invalid_argument("time of day out of range (leap seconds are not accepted)");
    return Epoch{days_since_j2000(year, month, day, hour, minute, second), year};
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + "; " + std::string(form));
  }
}

std::string format_epoch(const Epoch& epoch, double offset_s) {
  const double days = epoch.days_since_j2000 + 0.5 + offset_s / kSecondsPerDay;
  long whole = static_cast<long>(std::floor(days));
  double ms = std::round((days - static_cast<double>(whole)) * kSecondsPerDay * 1000.0);
  if (ms >= kSecondsPerDay * 1000.0) {
    ms -= kSecondsPerDay * 1000.0;
    ++whole;
  }
  long y, m, d;
  civil_from_days(whole + kJ2000DayFrom1970, y, m, d);
  const long total_ms = static_cast<long>(ms);
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%04ld-%02ld-%02ldT%02ld:%02ld:%02ld.%03ldZ", y, m, d,
                total_ms / 3600000, total_ms / 60000 % 60, total_ms / 1000 % 60, total_ms % 1000);
  return buffer;
}

double gmst_rad(double days_since_j2000) {
  // The day's whole turns dropped first: 360.98564736629 d deg is 3.5e6 deg in 2026, whose
  // rounding (5e-10 deg) is far below the formula's own accuracy.
  const double whole = std::floor(days_since_j2000);
  const double deg = std::fmod(
      280.46061837 + 0.98564736629 * whole + 360.98564736629 * (days_since_j2000 - whole), 360.0);
  return (deg < 0 ? deg + 360.0 : deg) * kDeg;
}

std::size_t step_count(double duration_s, double step_s) {
  return static_cast<std::size_t>(std::floor(duration_s / step_s + 1e-9));
}

}  // namespace stplace
