// The problem file's `constants`, `models` and `orbit` (docs/problem-files.md): read, written back,
// warned about.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/problem/ccsds.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

namespace {

// orbit.oem_file: the orbit from a CCSDS OEM instead of elements; the elements become the
// first record's osculating ones (what check and the summaries show).
void read_orbit_file(const ObjectReader& r, Problem& p, const std::string& base_directory,
                     const InputLimits& limits) {
  const std::string given = as_string(r.require("oem_file"), r.path_of("oem_file"));
  if (given.empty()) throw InputError(r.path_of("oem_file"), "must not be empty");
  p.oem_path = resolve_path(given, base_directory);
  const OemContents oem =
      read_oem(p.oem_path, p.flight.epoch, limits.max_file_bytes, r.path_of("oem_file"));
  p.flight.orbit_table = oem.ephemeris;
  p.input_files.push_back({r.path_of("oem_file"), p.oem_path, oem.sha256});
  for (const std::string& n : oem.notes) p.notes.push_back(r.path_of("oem_file") + ": " + n);
  const OrbitRecord& first = oem.ephemeris->segments().front().records.front();
  try {
    p.flight.elements = elements_from_state({first.r_m, first.v_m_s}, p.flight.constants.mu_m3_s2);
  } catch (const std::invalid_argument&) {
    throw InputError(r.path_of("oem_file"), p.oem_path +
                                                ": the first record is not a bound "
                                                "Earth orbit (check the units: km and km/s)");
  }
}

}  // namespace

std::string eclipse_name(EclipseModel model) {
  switch (model) {
    case EclipseModel::cylindrical:
      return "cylindrical";
    case EclipseModel::conical:
      return "conical";
  }
  return "cylindrical";
}

void read_constants(const json* value, Constants& c) {
  if (!value) return;
  const ObjectReader r(
      *value, "constants",
      {"earth_radius_km", "mu_km3_s2", "j2", "earth_rotation_rad_s", "tropical_year_days"});
  c.earth_radius_m =
      r.number("earth_radius_km", c.earth_radius_m / kKm, Range::open(1000, 100000, "km")) * kKm;
  c.mu_m3_s2 = r.number("mu_km3_s2", c.mu_m3_s2 / 1e9, Range::above(0, "km^3/s^2")) * 1e9;
  c.j2 = r.number("j2", c.j2, Range::closed(-0.1, 0.1, ""));
  c.earth_rotation_rad_s =
      r.number("earth_rotation_rad_s", c.earth_rotation_rad_s, Range::closed(0, 1e-3, "rad/s"));
  c.tropical_year_days =
      r.number("tropical_year_days", c.tropical_year_days, Range::above(0, "days"));
}

void read_models(const json* value, const Preset& preset, Problem& p) {
  FlightSetup& f = p.flight;
  f.sun_model = preset.sun;
  f.sun_blinding_in_eclipse = preset.sun_blinding_in_eclipse;
  f.j2 = {true, true, preset.j2_mean_motion};
  if (!value) return;
  const ObjectReader r(*value, "models",
                       {"sun", "j2", "j2_mean_motion", "j2_node", "j2_perigee", "eclipse",
                        "sun_blinding_in_eclipse"});
  const std::string sun =
      r.choice("sun", preset.sun == SunModel::paper ? "paper" : "almanac", {"almanac", "paper"});
  f.sun_model = sun == "paper" ? SunModel::paper : SunModel::almanac;
  const bool j2 = r.boolean("j2", true);
  f.j2.node = j2 && r.boolean("j2_node", true);
  f.j2.perigee = j2 && r.boolean("j2_perigee", true);
  f.j2.mean_motion = j2 && r.boolean("j2_mean_motion", preset.j2_mean_motion);
  if (!j2) {
    for (const char* key : {"j2_node", "j2_perigee", "j2_mean_motion"})
      if (r.has(key) && as_bool(*r.find(key), r.path_of(key)))
        throw InputError(r.path_of(key), "cannot be true while models.j2 is false");
  }
  f.eclipse = r.choice("eclipse", "cylindrical", {"cylindrical", "conical"}) == "conical"
                  ? EclipseModel::conical
                  : EclipseModel::cylindrical;
  f.sun_blinding_in_eclipse = r.boolean("sun_blinding_in_eclipse", preset.sun_blinding_in_eclipse);
}

void read_orbit(const json* value, Problem& p, const std::string& base_directory,
                const InputLimits& limits) {
  if (!value) throw InputError("orbit", "required key is missing");
  if (value->is_object() && value->contains("oem_file")) {
    for (auto it = value->begin(); it != value->end(); ++it)
      if (it.key() != "oem_file" && it.key() != "comment")
        throw InputError(join_path("orbit", it.key()),
                         "not with oem_file: the OEM gives the orbit (remove the elements, or "
                         "oem_file)");
    const ObjectReader r(*value, "orbit", {"oem_file", "comment"});
    read_orbit_file(r, p, base_directory, limits);
    return;
  }
  const ObjectReader r(*value, "orbit",
                       {"perigee_altitude_km", "apogee_altitude_km", "inclination_deg", "raan_deg",
                        "ltan_h", "ltdn_h", "arg_perigee_deg", "mean_anomaly_deg", "oem_file"});
  FlightSetup& f = p.flight;
  const double R = f.constants.earth_radius_m;
  const double hp = as_number(r.require("perigee_altitude_km"), r.path_of("perigee_altitude_km"),
                              Range::closed(100, 1e6, "km"));
  const double ha = r.number("apogee_altitude_km", hp, Range::closed(100, 1e7, "km"));
  if (ha < hp)
    throw InputError(r.path_of("apogee_altitude_km"), "must not be below the perigee altitude (" +
                                                          show(json(hp)) + " km), got " +
                                                          show(json(ha)));
  f.elements = elements_from_radii(R + hp * kKm, R + ha * kKm);
  if (f.elements.eccentricity > 0.99)
    throw InputError(r.path_of("apogee_altitude_km"), "eccentricity must be at most 0.99, got " +
                                                          show(json(f.elements.eccentricity)));

  const json& inclination = r.require("inclination_deg");
  if (inclination.is_string()) {
    if (inclination.get<std::string>() != "sso")
      throw InputError(r.path_of("inclination_deg"),
                       "expected a number in [0, 180] deg or \"sso\", got " + show(inclination));
    if (!f.j2.node)
      throw InputError(r.path_of("inclination_deg"),
                       "\"sso\" needs the J2 node drift (models.j2 true)");
    const double i = sun_synchronous_inclination(f.elements.semi_major_axis_m,
                                                 f.elements.eccentricity, f.constants);
    if (i < 0)
      throw InputError(r.path_of("inclination_deg"),
                       "no inclination makes this orbit sun-synchronous (it is too high: the J2 "
                       "node rate cannot reach 360 deg per year)");
    f.elements.inclination_rad = i;
    p.inclination_was_sso = true;
  } else {
    f.elements.inclination_rad =
        as_number(inclination, r.path_of("inclination_deg"), Range::closed(0, 180, "deg")) * kDeg;
  }

  r.exclusive("raan_deg", "ltan_h");
  r.exclusive("raan_deg", "ltdn_h");
  r.exclusive("ltan_h", "ltdn_h");
  std::optional<double> ltan = r.optional_number("ltan_h", Range::half_open(0, 24, "h"));
  if (ltan) p.local_time_key = r.path_of("ltan_h"), p.local_time_given_h = *ltan;
  // The descending node is the ascending one's opposite: 12 h of local time away.
  if (const auto ltdn = r.optional_number("ltdn_h", Range::half_open(0, 24, "h"))) {
    ltan = std::fmod(*ltdn + 12.0, 24.0);
    p.local_time_key = r.path_of("ltdn_h"), p.local_time_given_h = *ltdn;
  }
  if (ltan) {
    // LTAN: the node sits 15 deg per hour from the Sun's right ascension at the epoch.
    const SunEphemeris sun(f.sun_model, f.epoch);
    const double alpha = right_ascension(sun.direction_I(f.epoch.days_since_j2000));
    f.elements.raan_rad = alpha + (*ltan - 12.0) * 15.0 * kDeg;
    p.ltan_h = ltan;
  } else {
    f.elements.raan_rad = r.number("raan_deg", 0, Range::closed(-360, 360, "deg")) * kDeg;
  }
  f.elements.raan_rad = std::fmod(f.elements.raan_rad + 4.0 * kPi, 2.0 * kPi);
  f.elements.arg_perigee_rad =
      r.number("arg_perigee_deg", 0, Range::closed(-360, 360, "deg")) * kDeg;
  f.elements.mean_anomaly_rad =
      r.number("mean_anomaly_deg", 0, Range::closed(-360, 360, "deg")) * kDeg;
}

void write_orbit(const Problem& p, json& j) {
  const FlightSetup& f = p.flight;
  const OrbitElements& el = f.elements;
  const double R = f.constants.earth_radius_m;
  j["constants"] = {{"earth_radius_km", R / kKm},
                    {"mu_km3_s2", f.constants.mu_m3_s2 / 1e9},
                    {"j2", f.constants.j2},
                    {"earth_rotation_rad_s", f.constants.earth_rotation_rad_s},
                    {"tropical_year_days", f.constants.tropical_year_days}};
  j["orbit"] = {{"perigee_altitude_km", (el.semi_major_axis_m * (1 - el.eccentricity) - R) / kKm},
                {"apogee_altitude_km", (el.semi_major_axis_m * (1 + el.eccentricity) - R) / kKm},
                {"inclination_deg", el.inclination_rad / kDeg},
                {"raan_deg", el.raan_rad / kDeg},
                {"arg_perigee_deg", el.arg_perigee_rad / kDeg},
                {"mean_anomaly_deg", el.mean_anomaly_rad / kDeg}};
  if (!p.oem_path.empty()) j["orbit"] = {{"oem_file", p.oem_path}};
  j["models"] = {{"sun", f.sun_model == SunModel::paper ? "paper" : "almanac"},
                 {"j2", f.j2.node || f.j2.perigee || f.j2.mean_motion},
                 {"j2_node", f.j2.node},
                 {"j2_perigee", f.j2.perigee},
                 {"j2_mean_motion", f.j2.mean_motion},
                 {"eclipse", eclipse_name(f.eclipse)},
                 {"sun_blinding_in_eclipse", f.sun_blinding_in_eclipse}};
}

std::string clock_time(double hours) {
  const long minutes = std::lround(hours * 60.0) % (24 * 60);
  char text[16];
  std::snprintf(text, sizeof text, "%02ld:%02ld", minutes / 60, minutes % 60);
  return text;
}

void warn_orbit(const Problem& p, std::vector<std::string>& w) {
  const FlightSetup& f = p.flight;
  // 10.30 typed for 10:30 is 10:18: a fraction whose hundredths read as minutes (not a
  // quarter, which decimal hours often are).
  if (!p.local_time_key.empty()) {
    const double h = p.local_time_given_h;
    const double hundredths = (h - std::floor(h)) * 100.0;
    const long as_minutes = std::lround(hundredths);
    if (std::abs(hundredths - static_cast<double>(as_minutes)) < 1e-6 && as_minutes >= 10 &&
        as_minutes < 60 && as_minutes % 25 != 0)
      w.push_back(p.local_time_key + ": " + warning_number(h) + " h is " + clock_time(h) +
                  " (hours as a decimal); if you meant " +
                  clock_time(std::floor(h) + static_cast<double>(as_minutes) / 60.0) + ", write " +
                  warning_number(std::floor(h) + static_cast<double>(as_minutes) / 60.0));
  }
  // Metres typed as km: no Earth orbit of interest here is beyond 100 000 km.
  const double R = f.constants.earth_radius_m;
  const double apogee_km = (f.elements.semi_major_axis_m * (1 + f.elements.eccentricity) - R) / kKm;
  if (p.oem_path.empty() && apogee_km > 100000.0)
    w.push_back("orbit.apogee_altitude_km: " + warning_number(apogee_km) +
                " km is beyond 100 000 km (a quarter of the way to the Moon): altitudes are in "
                "km, not m");
  const double i_deg = f.elements.inclination_rad / kDeg;
  if (!p.inclination_was_sso && i_deg > 0.0 && i_deg < 3.2)
    w.push_back("orbit.inclination_deg: " + warning_number(i_deg) + " deg looks like radians (" +
                warning_number(i_deg) + " rad = " + warning_number(i_deg / kDeg) +
                " deg); inclinations are in deg");
}

}  // namespace stplace
