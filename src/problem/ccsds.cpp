// CCSDS OEM and AEM, KVN form (CCSDS 502.0-B-2, 504.0-B-1): a line is a comment, a
// KEYWORD = value, a block marker (META_START, DATA_START, ...) or a data line.
#include "stplace/problem/ccsds.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "stplace/core/error.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/problem/files.hpp"

namespace stplace {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// Reports "FILE line N: message" under the problem key that named the file.
struct Reader {
  std::string name, key_path;
  std::vector<std::string> lines;
  std::size_t at = 0;  // the next line

  [[noreturn]] void fail(std::size_t line, const std::string& message) const {
    throw InputError(key_path,
                     name + (line ? " line " + std::to_string(line) : "") + ": " + message);
  }
  // The next line that is not empty and not a COMMENT; false at the end.
  bool next(std::string& line, std::size_t& number) {
    while (at < lines.size()) {
      line = trim(lines[at++]);
      number = at;
      if (line.empty() || line.rfind("COMMENT", 0) == 0) continue;
      return true;
    }
    return false;
  }
  void back() { --at; }
  /// The number of the last line read (1-based), comments and blank lines included.
  std::size_t line_number() const { return at; }
};

bool key_value(const std::string& line, std::string& key, std::string& value) {
  const auto eq = line.find('=');
  if (eq == std::string::npos) return false;
  key = upper(trim(line.substr(0, eq)));
  value = trim(line.substr(eq + 1));
  return !key.empty() && key.find(' ') == std::string::npos;
}

// A CCSDS ASCII time's fields, "YYYY-MM-DDThh:mm:ss[.d...][Z]" or
// "YYYY-DDDThh:mm:ss[.d...][Z]": digits where the format has digits (no sign, no
// exponent, no hexadecimal float), a real date of the Gregorian calendar, seconds below
// 60 or, on the last minute of a day that ends in a leap second, below 61 (checked by the
// caller, which knows the time system).
struct TimeLabel {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0;
};

bool digits(const std::string& t, std::size_t at, std::size_t n, int& value) {
  if (at + n > t.size()) return false;
  value = 0;
  for (std::size_t i = at; i < at + n; ++i) {
    if (t[i] < '0' || t[i] > '9') return false;
    value = value * 10 + (t[i] - '0');
  }
  return true;
}

int days_in_month(int year, int month) {
  static const int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  return month == 2 && leap ? 29 : kDays[month - 1];
}

bool parse_label(std::string t, TimeLabel& x) {
  if (!t.empty() && (t.back() == 'Z' || t.back() == 'z')) t.pop_back();
  if (!digits(t, 0, 4, x.year) || t.size() < 5 || t[4] != '-') return false;
  std::size_t at = 0;
  if (t.size() > 10 && t[7] == '-' && t[10] == 'T') {  // calendar date
    if (!digits(t, 5, 2, x.month) || !digits(t, 8, 2, x.day)) return false;
    if (x.month < 1 || x.month > 12 || x.day < 1 || x.day > days_in_month(x.year, x.month))
      return false;
    at = 11;
  } else if (t.size() > 8 && t[8] == 'T') {  // day of the year
    int doy = 0;
    if (!digits(t, 5, 3, doy)) return false;
    const bool leap = days_in_month(x.year, 2) == 29;
    if (doy < 1 || doy > (leap ? 366 : 365)) return false;
    for (x.month = 1; doy > days_in_month(x.year, x.month); ++x.month)
      doy -= days_in_month(x.year, x.month);
    x.day = doy;
    at = 9;
  } else {
    return false;
  }
  int sec = 0;
  if (!digits(t, at, 2, x.hour) || t.size() < at + 8 || t[at + 2] != ':' ||
      !digits(t, at + 3, 2, x.minute) || t[at + 5] != ':' || !digits(t, at + 6, 2, sec))
    return false;
  std::size_t end = at + 8;
  double fraction = 0, scale = 0.1;
  if (end < t.size()) {
    if (t[end] != '.' || end + 1 == t.size()) return false;
    for (std::size_t i = end + 1; i < t.size(); ++i, scale /= 10) {
      if (t[i] < '0' || t[i] > '9') return false;
      fraction += (t[i] - '0') * scale;
    }
  }
  x.second = sec + fraction;
  return x.year >= 1901 && x.year <= 2099 && x.hour <= 23 && x.minute <= 59 && sec <= 60;
}

// Whether the UTC day of `x` ends in a leap second (TAI - UTC one more the next day).
bool ends_in_leap_second(const TimeLabel& x) {
  const double day = days_since_j2000(x.year, x.month, x.day, 0, 0, 0.0);
  return tai_minus_utc_s(day + 1.0) - tai_minus_utc_s(day) == 1.0;
}

// TAI - (the file's time scale), s, at a label of that scale: for UTC, TAI - UTC of the
// label's own day (its leap second, 23:59:60, still counts with the old offset).
double tai_minus_scale_s(const std::string& system, const TimeLabel& x) {
  if (system == "UTC")
    return tai_minus_utc_s(days_since_j2000(x.year, x.month, x.day, 0, 0, 0.0) + 0.5);
  if (system == "TAI") return 0.0;
  if (system == "GPS") return 19.0;
  return -32.184;  // TT, and TDB within 2 ms
}

void check_time_system(const Reader& r, std::size_t line, const std::string& v) {
  if (v != "UTC" && v != "TAI" && v != "TT" && v != "GPS" && v != "TDB")
    r.fail(line, "TIME_SYSTEM = " + v + ": expected UTC, TAI, TT, GPS or TDB");
}

// The rotation from an inertial frame's name into I, or false.
bool inertial_frame(const std::string& frame) {
  return frame == "EME2000" || frame == "GCRF" || frame == "ICRF" || frame == "J2000";
}
Mat3 frame_to_I(const std::string& frame, double days) {
  return frame == "EME2000" || frame == "J2000" ? eme2000_to_I(days) : gcrf_to_I(days);
}

double number(const Reader& r, std::size_t line, const std::string& token, const char* what) {
  char* end = nullptr;
  const double x = std::strtod(token.c_str(), &end);
  if (token.empty() || *end != '\0' || !std::isfinite(x))
    r.fail(line, std::string("expected a number for ") + what + ", got \"" + token + "\"");
  return x;
}

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  std::string token;
  while (in >> token) out.push_back(token);
  return out;
}

Reader reader_of(const std::string& text, const std::string& name, const std::string& key_path) {
  Reader r{name, key_path, {}, 0};
  // A UTF-8 byte-order mark (some Windows tools write one) is not part of the first line.
  std::istringstream in(text.rfind("\xEF\xBB\xBF", 0) == 0 ? text.substr(3) : text);
  std::string line;
  while (std::getline(in, line)) r.lines.push_back(line);
  return r;
}

void read_header(Reader& r, const char* version_key) {
  std::string line, key, value;
  std::size_t n = 0;
  if (!r.next(line, n) || !key_value(line, key, value) || key != version_key)
    r.fail(n, std::string("expected the first line to be ") + version_key +
                  " = ... (is this a CCSDS " + (version_key[6] == 'O' ? "OEM" : "AEM") +
                  " in KVN form?)");
  while (r.next(line, n)) {
    if (upper(line) == "META_START") {
      r.back();
      return;
    }
    if (!key_value(line, key, value)) r.fail(n, "expected KEYWORD = value or META_START");
  }
  r.fail(n, "no META_START: the file has no segment");
}

struct Meta {
  std::vector<std::pair<std::string, std::string>> items;
  std::vector<std::size_t> lines;
  std::size_t start_line = 0;
  std::string get(const std::string& key) const {
    for (const auto& [k, v] : items)
      if (k == key) return v;
    return "";
  }
  std::size_t line_of(const std::string& key) const {
    for (std::size_t i = 0; i < items.size(); ++i)
      if (items[i].first == key) return lines[i];
    return start_line;
  }
};

Meta read_meta(Reader& r) {
  std::string line, key, value;
  std::size_t n = 0;
  r.next(line, n);  // META_START
  Meta m;
  m.start_line = n;
  while (r.next(line, n)) {
    if (upper(line) == "META_STOP") return m;
    if (!key_value(line, key, value)) r.fail(n, "expected KEYWORD = value or META_STOP");
    m.items.emplace_back(key, value);
    m.lines.push_back(n);
  }
  r.fail(n, "META_START without META_STOP");
}

std::string require(const Reader& r, const Meta& m, const std::string& key) {
  const std::string v = m.get(key);
  if (v.empty()) r.fail(m.start_line, "the segment's metadata has no " + key);
  return v;
}

// Every segment of a message, OEM or AEM: its META_START .. META_STOP block to
// each(meta), which then reads the segment's data lines. Returns the last line's number.
template <class Each>
std::size_t for_each_segment(Reader& r, Each each) {
  std::string line;
  std::size_t n = 0;
  while (r.next(line, n)) {
    if (upper(line) != "META_START") r.fail(n, "expected META_START, got \"" + line + "\"");
    r.back();
    each(read_meta(r));
  }
  return r.line_number();
}

// A data line's epoch (its first field) as SI seconds after the problem's epoch (a UTC
// label): the file's label on its TIME_SYSTEM brought to TAI, less TAI - UTC at the
// epoch. Without a leap second between them this is the labels' difference; across one
// (a UTC file over 2016-12-31T23:59:60) it counts the leap second, so epochs increase.
double record_time_s(const Reader& r, std::size_t n, const std::string& field, const Epoch& epoch,
                     const std::string& system) {
  TimeLabel x;
  if (!parse_label(field, x))
    r.fail(n,
           "expected an epoch like 2026-03-21T00:00:00.000 or 2026-080T00:00:00 (a date "
           "of the calendar, decimal seconds), got \"" +
               field + "\"");
  if (x.second >= 60.0 &&
      !(system == "UTC" && x.hour == 23 && x.minute == 59 && ends_in_leap_second(x)))
    r.fail(n, field +
                  ": second 60 exists only in UTC, in the last minute of a day that ends in "
                  "a leap second (such as 2016-12-31)" +
                  (system == "UTC" ? std::string() : "; this segment's TIME_SYSTEM is " + system));
  const double label_s =
      (days_since_j2000(x.year, x.month, x.day, 0, 0, 0.0) - epoch.days_since_j2000) *
          kSecondsPerDay +
      x.hour * 3600.0 + x.minute * 60.0 + x.second;
  return label_s + (tai_minus_scale_s(system, x) - tai_minus_utc_s(epoch.days_since_j2000));
}

// An OEM segment's interpolation (INTERPOLATION, INTERPOLATION_DEGREE; absent: Hermite
// of degree 5), with a note for each default taken.
void read_interpolation(const Reader& r, const Meta& m, const std::string& name, OrbitSegment& seg,
                        std::vector<std::string>& notes) {
  const std::string method = upper(m.get("INTERPOLATION"));
  const std::string degree = m.get("INTERPOLATION_DEGREE");
  if (method.empty()) {
    seg.method = Interpolation::hermite;
    seg.degree = 5;
    notes.push_back(name + ": segment at line " + std::to_string(m.start_line) +
                    " names no INTERPOLATION: Hermite of degree 5 (3 records, positions "
                    "and velocities)");
  } else if (method == "LAGRANGE") {
    seg.method = Interpolation::lagrange;
  } else if (method == "HERMITE") {
    seg.method = Interpolation::hermite;
  } else if (method == "LINEAR") {
    seg.method = Interpolation::linear;
    seg.degree = 1;
  } else {
    r.fail(m.line_of("INTERPOLATION"),
           "INTERPOLATION = " + method + ": expected LAGRANGE, HERMITE or LINEAR");
  }
  if (!degree.empty() && seg.method != Interpolation::linear) {
    char* end = nullptr;
    const long d = std::strtol(degree.c_str(), &end, 10);
    if (*end != '\0' || d < 1 || d > 31)
      r.fail(m.line_of("INTERPOLATION_DEGREE"),
             "INTERPOLATION_DEGREE = " + degree + ": expected a whole number in [1, 31]");
    seg.degree = static_cast<int>(d);
  } else if (!method.empty() && seg.method != Interpolation::linear) {
    seg.degree = 5;
    notes.push_back(name + ": segment at line " + std::to_string(m.start_line) +
                    " names no INTERPOLATION_DEGREE: degree 5");
  }
}

// Bounds on an OEM record, km and km/s: above the Earth's polar radius, inside the
// Earth's sphere of influence, slower than the escape speed at its radius (stplace flies
// bound Earth orbits).
constexpr double kSurfaceKm = 6356.752;
constexpr double kFarthestKm = 2.0e6;

void check_record(const Reader& r, std::size_t n, Vec3 p_km, Vec3 v_km_s) {
  const Constants earth;
  const double radius = norm(p_km), speed = norm(v_km_s);
  if (radius < kSurfaceKm)
    r.fail(n, "the position is " + std::to_string(radius) +
                  " km from the Earth's centre, inside the Earth (positions are in km; the "
                  "surface is 6356.752 km at the poles)");
  if (radius > kFarthestKm)
    r.fail(n, "the position is " + std::to_string(radius) +
                  " km from the Earth's centre, beyond 2e6 km, outside the Earth's sphere of "
                  "influence (positions are in km)");
  // A radial or near-radial state (a zero velocity, a lost component) is no orbit: its
  // osculating perigee, p / (1 + e) with p = h^2 / mu, falls inside the Earth.
  const double mu_km3_s2 = earth.mu_m3_s2 / (kKm * kKm * kKm);
  const double h = norm(cross(p_km, v_km_s));
  const double energy = 0.5 * speed * speed - mu_km3_s2 / radius;
  const double e = std::sqrt(std::max(0.0, 1.0 + 2.0 * energy * h * h / (mu_km3_s2 * mu_km3_s2)));
  const double perigee = h * h / mu_km3_s2 / (1.0 + e);
  if (perigee < kSurfaceKm) {
    char text[48];
    std::snprintf(text, sizeof text, "%.6g", speed);
    r.fail(n, std::string("the velocity (") + text +
                  " km/s) makes no orbit about the Earth from this position: its perigee would "
                  "be " +
                  std::to_string(perigee) +
                  " km from the centre, inside the Earth (a zero or "
                  "lost velocity component? velocities are in km/s)");
  }
  const double escape = std::sqrt(2.0 * earth.mu_m3_s2 / (radius * kKm)) / kKm;
  if (!(speed < escape))
    r.fail(n, "the speed is " + std::to_string(speed) + " km/s, at least the escape speed " +
                  std::to_string(escape) + " km/s at " + std::to_string(radius) +
                  " km: not a bound Earth orbit (velocities are in km/s)");
}

// A record against its predecessor in the segment: the two-body motion from the earlier
// state over dt must reach the later one within what the forces a two-body orbit leaves
// out can do (twice the largest J2 acceleration, at the surface, a dt^2 / 2 each), the
// digits of a file (0.1 km, 0.01 km/s) and a velocity that is the mean elements' own
// (a few m/s from dr/dt, as stplace writes it): tol_r = 0.1 km + 0.01 km/s dt +
// a_max dt^2, tol_v = 0.01 km/s + 2 a_max dt. A typo in one number, a zero velocity or
// a velocity in m/s is refused with both tolerances named.
void check_neighbours(const Reader& r, std::size_t n, const OrbitRecord& before,
                      const OrbitRecord& after) {
  const Constants earth;
  const double dt = after.t_s - before.t_s;
  const double a_max =
      3.0 * earth.j2 * earth.mu_m3_s2 / (earth.earth_radius_m * earth.earth_radius_m) / kKm;
  const double tol_r = 0.1 + 0.01 * dt + a_max * dt * dt, tol_v = 0.01 + 2.0 * a_max * dt;
  StateVector predicted;
  try {
    const OrbitElements e = elements_from_state({before.r_m, before.v_m_s}, earth.mu_m3_s2);
    predicted = Orbit(e, earth, J2Switches{false, false, false}).state_I(dt);
  } catch (const std::invalid_argument&) {
    return;  // unbound: check_record refused it already
  }
  const double dr = norm(predicted.r_m - after.r_m) / kKm,
               dv = norm(predicted.v_m_s - after.v_m_s) / kKm;
  if (dr > tol_r || dv > tol_v) {
    char text[400];
    std::snprintf(text, sizeof text,
                  "the record does not follow from the one before it: two-body motion over "
                  "%.6g s from that state reaches a position %.4g km and a velocity %.4g km/s "
                  "from this one, beyond the tolerances %.4g km and %.4g km/s (a typo, a "
                  "velocity in m/s, or a manoeuvre inside a segment: start a new segment there)",
                  dt, dr, dv, tol_r, tol_v);
    r.fail(n, text);
  }
}

// The segments together, in the file's order (each starting at line lines[k]): each
// later than the one before; where two overlap they must be the same orbit (1 km,
// 0.01 km/s, the earlier interpolated at the later one's records); a gap between them is
// noted (a flight across it is refused by the coverage check). And the interpolation
// between every two records is finite and above the surface.
void check_segments(const Reader& r, const std::vector<OrbitSegment>& segments,
                    const std::vector<std::size_t>& lines, const Epoch& epoch,
                    std::vector<std::string>& notes) {
  // Each segment as an ephemeris of its own, made once: for its midpoints, then as the
  // earlier one of the next overlap.
  std::unique_ptr<const OrbitEphemeris> earlier, alone;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    earlier = std::move(alone);
    alone = std::make_unique<const OrbitEphemeris>(std::vector<OrbitSegment>{segments[k]});
    const std::vector<OrbitRecord>& rec = segments[k].records;
    for (std::size_t i = 0; i + 1 < rec.size(); ++i) {
      const double t = 0.5 * (rec[i].t_s + rec[i + 1].t_s);
      const StateVector s = alone->state_I(t);
      const double radius = norm(s.r_m) / kKm;
      if (!std::isfinite(radius) || !std::isfinite(norm(s.v_m_s)) || radius < kSurfaceKm)
        r.fail(lines[k], "the segment's interpolation between its records at " +
                             format_epoch(epoch, rec[i].t_s) + " and " +
                             format_epoch(epoch, rec[i + 1].t_s) + " gives " +
                             (std::isfinite(radius) ? std::to_string(radius) + " km from the centre"
                                                    : std::string("a non-finite state")) +
                             ": records too far apart for its degree");
    }
    if (k == 0) continue;
    const OrbitSegment& before = segments[k - 1];
    const double stop = before.records.back().t_s, start = rec.front().t_s;
    if (start < before.records.front().t_s)
      r.fail(lines[k], "the segment starts before the one at line " + std::to_string(lines[k - 1]) +
                           ": segments must follow each other in time");
    if (start > stop) {
      notes.push_back(r.name + ": the segments at lines " + std::to_string(lines[k - 1]) + " and " +
                      std::to_string(lines[k]) + " leave a gap from " + format_epoch(epoch, stop) +
                      " to " + format_epoch(epoch, start) + "; a flight across it is refused");
      continue;
    }
    for (const OrbitRecord& x : rec) {
      if (x.t_s > stop) break;
      const StateVector s = earlier->state_I(x.t_s);
      const double dr = norm(s.r_m - x.r_m) / kKm, dv = norm(s.v_m_s - x.v_m_s) / kKm;
      if (dr > 1.0 || dv > 0.01)
        r.fail(lines[k], "the segment overlaps the one at line " + std::to_string(lines[k - 1]) +
                             " with another orbit: at " + format_epoch(epoch, x.t_s) +
                             " they are " + std::to_string(dr) + " km and " + std::to_string(dv) +
                             " km/s apart (more than 1 km or 0.01 km/s)");
    }
  }
}

// An OEM segment's data lines, up to the next segment (a covariance block skipped): each
// record read, checked (check_record, check_neighbours) and rotated into I.
void read_oem_data(Reader& r, std::size_t& n, const std::string& frame, const std::string& system,
                   const Epoch& epoch, OrbitSegment& seg) {
  std::string line;
  // Data lines up to the next segment or covariance block (which is skipped).
  while (r.next(line, n)) {
    const std::string word = upper(line);
    if (word == "META_START") {
      r.back();
      break;
    }
    if (word == "COVARIANCE_START") {
      const std::size_t start = n;
      bool stopped = false;
      while (!stopped && r.next(line, n)) stopped = upper(line) == "COVARIANCE_STOP";
      if (!stopped)
        r.fail(start,
               "COVARIANCE_START without COVARIANCE_STOP: the rest of the file would "
               "be read as covariance");
      continue;
    }
    const std::vector<std::string> f = split(line);
    if (f.size() != 7 && f.size() != 10)
      r.fail(n,
             "expected an epoch and 6 numbers (x y z in km, x_dot y_dot z_dot in km/s; 9 "
             "with accelerations), got " +
                 std::to_string(f.size()) + " fields");
    const double t = record_time_s(r, n, f[0], epoch, system);
    const Vec3 p{number(r, n, f[1], "X"), number(r, n, f[2], "Y"), number(r, n, f[3], "Z")};
    const Vec3 v{number(r, n, f[4], "X_DOT"), number(r, n, f[5], "Y_DOT"),
                 number(r, n, f[6], "Z_DOT")};
    if (!seg.records.empty() && t <= seg.records.back().t_s)
      r.fail(n, "epochs must increase within a segment; " + f[0] + " does not");
    check_record(r, n, p, v);
    const Mat3 to_I = frame_to_I(frame, epoch.days_since_j2000 + t / kSecondsPerDay);
    seg.records.push_back({t, apply(to_I, kKm * p), apply(to_I, kKm * v)});
    if (seg.records.size() > 1)
      check_neighbours(r, n, seg.records[seg.records.size() - 2], seg.records.back());
  }
}

}  // namespace

OemContents parse_oem(const std::string& text, const std::string& name, const Epoch& epoch,
                      const std::string& key_path) {
  Reader r = reader_of(text, name, key_path);
  read_header(r, "CCSDS_OEM_VERS");
  OemContents out;
  std::vector<OrbitSegment> segments;
  std::vector<std::size_t> lines;
  const std::size_t last = for_each_segment(r, [&](const Meta& m) {
    lines.push_back(m.start_line);
    std::size_t n = m.start_line;
    const std::string center = upper(require(r, m, "CENTER_NAME"));
    if (center != "EARTH")
      r.fail(m.line_of("CENTER_NAME"), "CENTER_NAME = " + center +
                                           ": stplace flies Earth orbits "
                                           "(expected EARTH)");
    const std::string frame = upper(require(r, m, "REF_FRAME"));
    if (!inertial_frame(frame))
      r.fail(m.line_of("REF_FRAME"),
             "REF_FRAME = " + frame +
                 ": expected EME2000, GCRF or ICRF (an Earth-fixed or "
                 "true-of-date frame needs Earth orientation data stplace does not model)");
    const std::string system = upper(require(r, m, "TIME_SYSTEM"));
    check_time_system(r, m.line_of("TIME_SYSTEM"), system);
    if (!m.get("REF_FRAME_EPOCH").empty())
      r.fail(m.line_of("REF_FRAME_EPOCH"),
             "REF_FRAME_EPOCH: only the frames' own epochs are "
             "supported; remove it");
    OrbitSegment seg;
    read_interpolation(r, m, name, seg, out.notes);
    read_oem_data(r, n, frame, system, epoch, seg);
    if (seg.records.empty()) r.fail(m.start_line, "the segment has no data lines");
    const std::size_t needed = seg.method == Interpolation::hermite
                                   ? static_cast<std::size_t>((seg.degree + 2) / 2)
                                   : static_cast<std::size_t>(seg.degree + 1);
    if (seg.records.size() < needed)
      r.fail(m.start_line, "the segment has " + std::to_string(seg.records.size()) +
                               " records; its interpolation needs at least " +
                               std::to_string(needed));
    out.records += seg.records.size();
    if (out.object_name.empty()) out.object_name = m.get("OBJECT_NAME");
    out.ref_frame = frame;
    out.time_system = system;
    segments.push_back(std::move(seg));
  });
  if (segments.empty()) r.fail(last, "no segment");
  check_segments(r, segments, lines, epoch, out.notes);
  out.ephemeris = std::make_shared<const OrbitEphemeris>(std::move(segments));
  return out;
}

namespace {
// The file's text; a missing or unreadable file is an error of the key that named it.
std::string message_text(const std::string& path, std::size_t max_bytes,
                         const std::string& key_path) {
  try {
    return read_input_file(path, max_bytes);
  } catch (const InputError& e) {
    throw InputError(key_path, e.what());
  }
}
}  // namespace

OemContents read_oem(const std::string& path, const Epoch& epoch, std::size_t max_bytes,
                     const std::string& key_path) {
  const std::string text = message_text(path, max_bytes, key_path);
  OemContents out = parse_oem(text, path, epoch, key_path);
  out.sha256 = sha256_hex(text);
  return out;
}

// An AEM segment's metadata: one inertial and one body frame, the direction, the time
// system, the quaternions' type and order (an interpolation other than slerp noted).
struct AemMeta {
  std::string a, b;  ///< REF_FRAME_A, REF_FRAME_B
  bool a_inertial = false, b_inertial = false;
  std::string dir, system, type, order;
  std::size_t fields = 0;  ///< a data line's fields: the epoch and the numbers of `type`
};

AemMeta read_aem_meta(Reader& r, const Meta& m, const std::string& name,
                      std::vector<std::string>& notes) {
  AemMeta x;
  x.a = upper(require(r, m, "REF_FRAME_A"));
  x.b = upper(require(r, m, "REF_FRAME_B"));
  const std::string &a = x.a, &b = x.b;
  x.a_inertial = inertial_frame(a);
  x.b_inertial = inertial_frame(b);
  if (x.a_inertial == x.b_inertial)
    r.fail(m.line_of("REF_FRAME_A"),
           "REF_FRAME_A = " + a + ", REF_FRAME_B = " + b +
               ": expected one inertial frame "
               "(EME2000, GCRF or ICRF) and one spacecraft body frame (SC_BODY_1, ...)");
  const std::string& body = x.a_inertial ? b : a;
  if (body.rfind("SC_BODY", 0) != 0)
    r.fail(m.line_of(x.a_inertial ? "REF_FRAME_B" : "REF_FRAME_A"),
           (x.a_inertial ? "REF_FRAME_B = " : "REF_FRAME_A = ") + body +
               ": expected the spacecraft's body frame, SC_BODY_1 (stplace's body axes); an "
               "Earth-fixed (ITRF), orbital (LVLH, RTN) or instrument frame is not the body");
  x.dir = upper(require(r, m, "ATTITUDE_DIR"));
  if (x.dir != "A2B" && x.dir != "B2A")
    r.fail(m.line_of("ATTITUDE_DIR"), "ATTITUDE_DIR = " + x.dir + ": expected A2B or B2A");
  x.system = upper(require(r, m, "TIME_SYSTEM"));
  check_time_system(r, m.line_of("TIME_SYSTEM"), x.system);
  x.type = upper(require(r, m, "ATTITUDE_TYPE"));
  if (x.type != "QUATERNION" && x.type != "QUATERNION/DERIVATIVE" && x.type != "QUATERNION/RATE")
    r.fail(m.line_of("ATTITUDE_TYPE"), "ATTITUDE_TYPE = " + x.type +
                                           ": stplace reads quaternions (QUATERNION, "
                                           "QUATERNION/DERIVATIVE, QUATERNION/RATE)");
  x.order = upper(m.get("QUATERNION_TYPE"));
  if (x.order != "FIRST" && x.order != "LAST")
    r.fail(m.line_of("QUATERNION_TYPE"),
           "QUATERNION_TYPE = " + (x.order.empty() ? std::string("(missing)") : x.order) +
               ": expected FIRST (scalar first: QC Q1 Q2 Q3) or LAST (Q1 Q2 Q3 QC)");
  const std::string method = upper(m.get("INTERPOLATION_METHOD"));
  if (!method.empty() && method != "LINEAR" && method != "SLERP")
    notes.push_back(name + ": INTERPOLATION_METHOD = " + method + " at line " +
                    std::to_string(m.line_of("INTERPOLATION_METHOD")) +
                    ": stplace interpolates attitudes by slerp");
  x.fields = x.type == "QUATERNION" ? 5 : x.type == "QUATERNION/RATE" ? 8 : 9;
  return x;
}

// An AEM segment's data, DATA_START to DATA_STOP, after its metadata: each record's
// rotation body -> I, appended to `records` (a segment's first record on its predecessor's
// last epoch replaces it).
void read_aem_data(Reader& r, const Meta& m, const AemMeta& x, const Epoch& epoch,
                   std::vector<AttitudeRecord>& records) {
  std::string line;
  std::size_t n = m.start_line;
  std::string l2;
  if (!r.next(l2, n) || upper(l2) != "DATA_START") r.fail(n, "expected DATA_START after META_STOP");
  bool stopped = false;
  while (r.next(line, n)) {
    if (upper(line) == "DATA_STOP") {
      stopped = true;
      break;
    }
    const std::vector<std::string> f = split(line);
    if (f.size() != x.fields)
      r.fail(n, "expected an epoch and " + std::to_string(x.fields - 1) + " numbers for " + x.type +
                    ", got " + std::to_string(f.size()) + " fields");
    const double t = record_time_s(r, n, f[0], epoch, x.system);
    double c[4];
    for (int k = 0; k < 4; ++k)
      c[k] = number(r, n, f[static_cast<std::size_t>(k + 1)], "a quaternion component");
    Quaternion q = x.order == "FIRST" ? Quaternion{c[0], c[1], c[2], c[3]}
                                      : Quaternion{c[3], c[0], c[1], c[2]};
    const double norm_q = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (std::abs(norm_q - 1.0) > 1e-3)
      r.fail(n, "the quaternion's norm is " + std::to_string(norm_q) + ", expected 1");
    // A2B: q turns A's axes onto B's, R(q) holds B's axes in A; B2A the inverse.
    if (x.dir == "B2A") q = conjugate(q);
    if (x.b_inertial) q = conjugate(q);  // A is the body: the rotation body -> inertial is q*
    const std::string& inertial = x.a_inertial ? x.a : x.b;
    const Mat3 to_I = frame_to_I(inertial, epoch.days_since_j2000 + t / kSecondsPerDay);
    const Quaternion q_ib = quaternion_of(multiply(to_I, matrix_of(q)));
    if (!records.empty() && t < records.back().t_s)
      r.fail(n, "epochs must not decrease; " + f[0] + " does");
    if (!records.empty() && t == records.back().t_s) {  // a join, or a line given twice
      const Quaternion& q0 = records.back().q_IB;
      const double dot4 = std::abs(q0.w * q_ib.w + q0.x * q_ib.x + q0.y * q_ib.y + q0.z * q_ib.z);
      const double angle_deg = 2.0 * std::acos(std::min(1.0, dot4)) / kDeg;
      if (angle_deg > 1e-3)
        r.fail(n, "a second record at " + f[0] + ", " + std::to_string(angle_deg) +
                      " deg from the attitude the first one gives: an epoch has one attitude");
      records.pop_back();
    }
    records.push_back({t, q_ib});
  }
  if (!stopped) r.fail(n, "DATA_START without DATA_STOP");
}

AemContents parse_aem(const std::string& text, const std::string& name, const Epoch& epoch,
                      const std::string& key_path) {
  Reader r = reader_of(text, name, key_path);
  read_header(r, "CCSDS_AEM_VERS");
  AemContents out;
  std::vector<AttitudeRecord> records;
  const std::size_t last = for_each_segment(r, [&](const Meta& m) {
    const AemMeta x = read_aem_meta(r, m, name, out.notes);
    read_aem_data(r, m, x, epoch, records);
    if (out.object_name.empty()) out.object_name = m.get("OBJECT_NAME");
    out.inertial_frame = x.a_inertial ? x.a : x.b;
    out.body_frame = x.a_inertial ? x.b : x.a;
    out.time_system = x.system;
  });
  if (records.empty()) r.fail(last, "no attitude records");
  out.records = records.size();
  out.ephemeris = std::make_shared<const AttitudeEphemeris>(std::move(records));
  return out;
}

AemContents read_aem(const std::string& path, const Epoch& epoch, std::size_t max_bytes,
                     const std::string& key_path) {
  const std::string text = message_text(path, max_bytes, key_path);
  AemContents out = parse_aem(text, path, epoch, key_path);
  out.sha256 = sha256_hex(text);
  return out;
}

namespace {

// "2026-03-21T00:00:10.000": the epoch's text without the Z.
std::string ccsds_time(const Epoch& epoch, double t_s) {
  std::string s = format_epoch(epoch, t_s);
  if (!s.empty() && s.back() == 'Z') s.pop_back();
  return s;
}

std::string header(const char* version_key, const char* version, const std::string& comment) {
  std::ostringstream o;
  o << version_key << " = " << version << "\n"
    << "CREATION_DATE = 2000-01-01T00:00:00\n"  // fixed: the same flight, the same bytes
    << "ORIGINATOR = stplace\n";
  if (!comment.empty()) o << "COMMENT " << comment << "\n";
  return o.str();
}

}  // namespace

std::string oem_text(const std::vector<OrbitRecord>& records, const Epoch& epoch,
                     const std::string& object_name, const std::string& comment) {
  std::ostringstream o;
  o << header("CCSDS_OEM_VERS", "2.0", comment) << "\nMETA_START\n"
    << "OBJECT_NAME = " << (object_name.empty() ? "SATELLITE" : object_name) << "\n"
    << "OBJECT_ID = 0000-000A\n"
    << "CENTER_NAME = EARTH\nREF_FRAME = EME2000\nTIME_SYSTEM = UTC\n"
    << "START_TIME = " << ccsds_time(epoch, records.front().t_s) << "\n"
    << "STOP_TIME = " << ccsds_time(epoch, records.back().t_s)
    << "\n"
    // Lagrange, not Hermite: the model's velocity is the Keplerian one of its drifting
    // elements, which differs from dr/dt by the J2 drift (a few m/s, docs/ccsds.md).
    << "INTERPOLATION = LAGRANGE\nINTERPOLATION_DEGREE = 7\nMETA_STOP\n\n";
  char line[256];
  for (const OrbitRecord& rec : records) {
    const Mat3 to_eme = transpose(eme2000_to_I(epoch.days_since_j2000 + rec.t_s / kSecondsPerDay));
    const Vec3 p = (1.0 / kKm) * apply(to_eme, rec.r_m), v = (1.0 / kKm) * apply(to_eme, rec.v_m_s);
    std::snprintf(line, sizeof line, "%s %.9f %.9f %.9f %.12f %.12f %.12f\n",
                  ccsds_time(epoch, rec.t_s).c_str(), p.x, p.y, p.z, v.x, v.y, v.z);
    o << line;
  }
  return o.str();
}

std::string aem_text(const std::vector<AttitudeRecord>& records, const Epoch& epoch,
                     const std::string& object_name, const std::string& comment) {
  std::ostringstream o;
  o << header("CCSDS_AEM_VERS", "1.0", comment) << "\nMETA_START\n"
    << "OBJECT_NAME = " << (object_name.empty() ? "SATELLITE" : object_name) << "\n"
    << "OBJECT_ID = 0000-000A\n"
    << "CENTER_NAME = EARTH\nREF_FRAME_A = EME2000\nREF_FRAME_B = SC_BODY_1\n"
    << "ATTITUDE_DIR = A2B\nTIME_SYSTEM = UTC\n"
    << "START_TIME = " << ccsds_time(epoch, records.front().t_s) << "\n"
    << "STOP_TIME = " << ccsds_time(epoch, records.back().t_s) << "\n"
    << "ATTITUDE_TYPE = QUATERNION\nQUATERNION_TYPE = FIRST\nINTERPOLATION_METHOD = LINEAR\n"
    << "META_STOP\n\nDATA_START\n";
  char line[256];
  for (const AttitudeRecord& rec : records) {
    const Mat3 to_eme = transpose(eme2000_to_I(epoch.days_since_j2000 + rec.t_s / kSecondsPerDay));
    const Quaternion q = quaternion_of(multiply(to_eme, matrix_of(rec.q_IB)));
    std::snprintf(line, sizeof line, "%s %.15f %.15f %.15f %.15f\n",
                  ccsds_time(epoch, rec.t_s).c_str(), q.w, q.x, q.y, q.z);
    o << line;
  }
  o << "DATA_STOP\n";
  return o.str();
}

}  // namespace stplace
