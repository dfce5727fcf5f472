#include "stplace/problem/problem.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>

#include "problem/devices.hpp"
#include "problem/readers.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/optimiser/optimiser.hpp"
#include "stplace/problem/ccsds.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {
namespace {

// What a problem file may cost before any work starts (documented in docs/problem-files.md).
constexpr std::size_t kMaxStepsPerReplication = 100'000'000;
constexpr long long kMaxReplications = 100'000;

std::string eclipse_name(EclipseModel model) {
  switch (model) {
    case EclipseModel::cylindrical:
      return "cylindrical";
    case EclipseModel::conical:
      return "conical";
  }
  return "cylindrical";
}

// Line and column (1-based) of byte `offset` of `text`.
std::string position_of(const std::string& text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// Calls each(i) for the bytes i of JSON text that lie outside its strings (quotes and
// escapes tracked); each(i) returns the next index to look at (i + 1 to go on, the
// text's size to stop).
template <class Each>
void outside_strings(const std::string& text, Each each) {
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      ++i;
    } else if (c == '"') {
      in_string = true;
      ++i;
    } else {
      i = each(i);
    }
  }
}

// nlohmann's copy and dump recurse: refuse deep nesting before building the tree.
// Brackets inside strings are text, not nesting.
void check_nesting(const std::string& text, const std::string& what, int max_depth) {
  int depth = 0;
  outside_strings(text, [&](std::size_t i) {
    if (text[i] == '[' || text[i] == '{') {
      if (++depth > max_depth)
        throw InputError("", what + ": JSON nested deeper than " + std::to_string(max_depth) +
                                 " levels at " + position_of(text, i) +
                                 " (raise it with --max-json-depth N)");
    } else if (text[i] == ']' || text[i] == '}') {
      --depth;
    }
    return i + 1;
  });
}

// Where the first number outside a string lies that no double holds (1e999), and what
// it is: the JSON library reports the number but not its place.
std::string overflowing_number(const std::string& text) {
  std::string found = "a number beyond the range of a double";
  outside_strings(text, [&](std::size_t i) {
    if (text[i] != '-' && (text[i] < '0' || text[i] > '9')) return i + 1;
    std::size_t end = i;
    while (end < text.size() && std::strchr("+-0123456789.eE", text[end])) ++end;
    const std::string token = text.substr(i, end - i);
    errno = 0;
    const double v = std::strtod(token.c_str(), nullptr);
    if (errno != ERANGE || !std::isinf(v)) return end;
    found = "the number " + printable(token) + " at " + position_of(text, i) +
            " is beyond the range of a double";
    return text.size();
  });
  return found;
}

struct Preset {
  SunModel sun = SunModel::almanac;
  bool j2_mean_motion = true;
  bool sun_blinding_in_eclipse = false;
};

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

// A file named by the problem, relative to the problem file's folder.
std::string resolve_path(const std::string& given, const std::string& base_directory) {
  std::filesystem::path path(given);
  if (path.is_relative() && !base_directory.empty())
    path = std::filesystem::path(base_directory) / path;
  return std::filesystem::absolute(path).lexically_normal().string();
}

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
  // The descending node is the ascending one's opposite: 12 h of local time away.
  if (const auto ltdn = r.optional_number("ltdn_h", Range::half_open(0, 24, "h")))
    ltan = std::fmod(*ltdn + 12.0, 24.0);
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

void read_simulation(const json* value, Problem& p, const InputLimits& limits) {
  FlightSetup& f = p.flight;
  auto check_work = [&](const std::string& path) {
    const double total = static_cast<double>(f.steps()) * static_cast<double>(f.replications);
    if (total > limits.max_steps)
      throw InputError(
          path,
          "asks for " + std::to_string(f.steps()) + " steps x " + std::to_string(f.replications) +
              " replications = " + std::to_string(static_cast<long long>(total)) +
              " steps; the limit is " + std::to_string(static_cast<long long>(limits.max_steps)) +
              " (raise it with --max-steps N)");
  };
  if (!value) {
    check_work("simulation");
    return;
  }
  const ObjectReader r(*value, "simulation",
                       {"duration_s", "step_s", "replications", "seed", "epoch_spread_days"});
  f.step_s = r.number("step_s", f.step_s, Range::closed(1e-3, 86400, "s"));
  f.duration_s = r.number("duration_s", f.duration_s, Range::closed(0, 100 * 365.25 * 86400, "s"));
  if (f.duration_s < f.step_s * (1 - 1e-12))
    throw InputError(r.path_of("duration_s"), "must be at least step_s (" + show(json(f.step_s)) +
                                                  " s), got " + show(json(f.duration_s)));
  if (f.steps() > kMaxStepsPerReplication)
    throw InputError(r.path_of("duration_s"), "asks for " + std::to_string(f.steps()) +
                                                  " steps per replication; the limit is " +
                                                  std::to_string(kMaxStepsPerReplication) +
                                                  " (raise step_s or lower duration_s)");
  f.replications = static_cast<std::size_t>(r.integer("replications", 16, 1, kMaxReplications));
  const json* seed = r.find("seed");
  if (seed) {
    if (!seed->is_number_unsigned() && !(seed->is_number_integer() && seed->get<long long>() >= 0))
      throw InputError(r.path_of("seed"), "expected a whole number >= 0, got " + show(*seed));
    f.seed = seed->get<std::uint64_t>();
  }
  f.epoch_spread_days = r.number("epoch_spread_days", 0, Range::closed(0, 100 * 365.25, "days"));
  check_work(r.has("replications") ? r.path_of("replications") : r.path_of("duration_s"));
}

void read_attitude(const json* value, Problem& p, const std::string& base_directory,
                   const InputLimits& limits) {
  AttitudeProfile& a = p.flight.attitude;
  if (!value) return;
  const ObjectReader r(*value, "attitude", {"imaging", "sun_pointing", "slew", "aem_file"});
  if (const json* file = r.find("aem_file")) {
    // The mission's plan flies the attitude; the modes only label the steps.
    const std::string given = as_string(*file, r.path_of("aem_file"));
    if (given.empty()) throw InputError(r.path_of("aem_file"), "must not be empty");
    if (r.has("slew"))
      throw InputError(r.path_of("slew"),
                       "not with aem_file: the plan's attitudes already hold "
                       "its slews; remove attitude.slew");
    p.aem_path = resolve_path(given, base_directory);
    const AemContents aem =
        read_aem(p.aem_path, p.flight.epoch, limits.max_file_bytes, r.path_of("aem_file"));
    p.flight.attitude_table = aem.ephemeris;
    for (const std::string& n : aem.notes) p.notes.push_back(r.path_of("aem_file") + ": " + n);
  }
  if (const json* imaging = r.find("imaging")) {
    const ObjectReader ir(
        *imaging, "attitude.imaging",
        {"enabled", "min_sun_elevation_deg", "max_off_nadir_deg", "retarget_interval_s"});
    a.imaging = ir.boolean("enabled", true);
    a.min_sun_elevation_rad =
        ir.number("min_sun_elevation_deg", 10, Range::closed(-90, 90, "deg")) * kDeg;
    a.max_off_nadir_rad = ir.number("max_off_nadir_deg", 30, Range::half_open(0, 90, "deg")) * kDeg;
    a.retarget_interval_s = ir.number("retarget_interval_s", 60, Range::at_least(0, "s"));
  }
  if (const json* slew = r.find("slew")) {  // docs/model.md 14: both limits or neither
    const ObjectReader sr(*slew, "attitude.slew", {"max_rate_deg_s", "max_accel_deg_s2"});
    for (const char* key : {"max_rate_deg_s", "max_accel_deg_s2"})
      if (!sr.has(key))
        throw InputError(sr.path_of(key),
                         "missing: a slew needs both max_rate_deg_s and max_accel_deg_s2 "
                         "(or no attitude.slew at all, for instantaneous turns)");
    a.slew = SlewLimits{sr.number("max_rate_deg_s", 0, Range::above(0, "deg/s")) * kDeg,
                        sr.number("max_accel_deg_s2", 0, Range::above(0, "deg/s^2")) * kDeg};
  }
  if (const json* sp = r.find("sun_pointing")) {
    const ObjectReader sr(*sp, "attitude.sun_pointing",
                          {"enabled", "panel_normal_body", "secondary_body"});
    a.sun_pointing = sr.boolean("enabled", true);
    if (const json* v = sr.find("panel_normal_body"))
      a.panel_normal_B = read_vector(*v, sr.path_of("panel_normal_body"));
    if (const json* v = sr.find("secondary_body"))
      a.secondary_B = read_vector(*v, sr.path_of("secondary_body"));
    if (norm(cross(a.panel_normal_B, a.secondary_B)) < 1e-6)
      throw InputError(sr.path_of("secondary_body"),
                       "must not be parallel to panel_normal_body (the roll about the Sun line "
                       "would be undefined)");
  }
}

// The datasheet's further exclusions (docs/model.md sections 11 and 12): the dark Earth
// limb's extra, and the Moon's half-angle with the least illumination that blinds.
void read_datasheet_exclusions(const ObjectReader& r, Tracker& t) {
  if (const auto x = r.optional_number("earth_dark_exclusion_deg", Range::half_open(0, 90, "deg")))
    t.earth_dark_exclusion_rad = *x * kDeg;
  if (const auto q = r.optional_number("moon_exclusion_deg", Range::open(0, 90, "deg")))
    t.moon_exclusion_rad = *q * kDeg;
  if (r.has("moon_min_illumination") && !t.moon_exclusion_rad)
    throw InputError(r.path_of("moon_min_illumination"),
                     "needs moon_exclusion_deg: without it the tracker has no Moon test");
  t.moon_min_illumination = r.number("moon_min_illumination", 0, Range::closed(0, 1, ""));
  // The rate limit and the re-acquisition time (docs/model.md 14).
  if (const auto w = r.optional_number("max_rate_deg_s", Range::above(0, "deg/s")))
    t.max_rate_rad_s = *w * kDeg;
  t.reacquisition_s = r.number("reacquisition_s", 0, Range::at_least(0, "s"));
  // The measurement noise (docs/model.md 15), 1 sigma: both or neither.
  const bool cross = r.has("noise_cross_arcsec"), roll = r.has("noise_roll_arcsec");
  if (cross != roll)
    throw InputError(r.path_of(cross ? "noise_roll_arcsec" : "noise_cross_arcsec"),
                     "missing: a tracker's noise needs both noise_cross_arcsec (across the "
                     "boresight) and noise_roll_arcsec (about it), 1 sigma");
  if (cross)
    t.noise = TrackerNoise{r.number("noise_cross_arcsec", 0, Range::above(0, "arcsec")) * kArcsec,
                           r.number("noise_roll_arcsec", 0, Range::above(0, "arcsec")) * kArcsec};
}

TrackerEntry read_tracker(const json& value, const std::string& path, std::size_t index) {
  const ObjectReader r(value, path,
                       {"name",
                        "az_deg",
                        "el_deg",
                        "boresight_body",
                        "fov_deg",
                        "sun_margin_deg",
                        "earth_margin_deg",
                        "sun_exclusion_deg",
                        "earth_exclusion_deg",
                        "atmosphere_km",
                        "earth_dark_exclusion_deg",
                        "moon_exclusion_deg",
                        "moon_min_illumination",
                        "max_rate_deg_s",
                        "reacquisition_s",
                        "noise_cross_arcsec",
                        "noise_roll_arcsec",
                        "position_m",
                        "structure_clearance_deg",
                        "region",
                        "fixed",
                        "comment"});
  TrackerEntry e;
  Tracker& t = e.tracker;
  t.name = r.string("name", "ST" + std::to_string(index + 1));
  if (t.name.empty()) throw InputError(r.path_of("name"), "must not be empty");
  if (r.has("boresight_body") && (r.has("az_deg") || r.has("el_deg")))
    throw InputError(r.path_of("boresight_body"),
                     "give either boresight_body or az_deg/el_deg, not both");
  const bool boresight_given = r.has("boresight_body") || r.has("az_deg") || r.has("el_deg");
  if (const json* v = r.find("boresight_body")) {
    t.boresight_B = read_vector(*v, r.path_of("boresight_body"));
    e.given_as_vector = true;
  } else if (boresight_given) {
    const double az =
        as_number(r.require("az_deg"), r.path_of("az_deg"), Range::closed(-360, 360, "deg"));
    const double el =
        as_number(r.require("el_deg"), r.path_of("el_deg"), Range::closed(-90, 90, "deg"));
    t.boresight_B = boresight_from_az_el(az * kDeg, el * kDeg);
  }
  r.exclusive("sun_margin_deg", "sun_exclusion_deg");
  r.exclusive("earth_margin_deg", "earth_exclusion_deg");
  const double fov = r.number("fov_deg", 20, Range::half_open(0, 180, "deg"));
  e.fov_rad = fov * kDeg;
  if (const auto s = r.optional_number("sun_exclusion_deg", Range::open(0, 90, "deg"))) {
    t.sun_exclusion_rad = *s * kDeg;
  } else {
    const double margin = r.number("sun_margin_deg", 50, Range::at_least(0, "deg"));
    const double half = 0.5 * (fov + margin);
    if (!(half > 0 && half < 90))
      throw InputError(
          path, "the Sun half-angle (fov_deg + sun_margin_deg)/2 must be in (0, 90) deg, got " +
                    show(json(half)));
    t.sun_exclusion_rad = half * kDeg;
  }
  if (const auto x = r.optional_number("earth_exclusion_deg", Range::half_open(0, 90, "deg"))) {
    t.earth_exclusion_rad = *x * kDeg;
  } else {
    const double margin = r.number("earth_margin_deg", 20, Range::at_least(0, "deg"));
    const double extra = 0.5 * (fov + margin);
    if (!(extra >= 0 && extra < 90))
      throw InputError(
          path,
          "the Earth extra angle (fov_deg + earth_margin_deg)/2 must be in [0, 90) deg, got " +
              show(json(extra)));
    t.earth_exclusion_rad = extra * kDeg;
  }
  t.atmosphere_m = r.number("atmosphere_km", 0, Range::closed(0, 1000, "km")) * kKm;
  read_datasheet_exclusions(r, t);
  if (const json* v = r.find("position_m"))
    e.position_m = read_position(*v, r.path_of("position_m"));
  e.clearance_rad =
      r.number("structure_clearance_deg", fov / 2, Range{0.0, 90.0, true, false, "deg"}) * kDeg;
  e.fixed = r.boolean("fixed", false);
  if (const json* region = r.find("region")) e.region = read_region(*region, r.path_of("region"));
  if (!boresight_given) {
    // A tracker to be placed may come without one: it starts deepest inside its region
    // (or at the zenith, -z_B, without a region), and load_problem notes where.
    if (e.fixed)
      throw InputError(path,
                       "the boresight is missing: a fixed tracker needs az_deg and el_deg, or "
                       "boresight_body");
    const AzElPoint start = e.region ? e.region->deepest_point_deg() : AzElPoint{0.0, 90.0};
    t.boresight_B = boresight_from_az_el(start[0] * kDeg, start[1] * kDeg);
    e.boresight_defaulted = true;
  }
  if (r.has("comment")) as_string(*r.find("comment"), r.path_of("comment"));
  return e;
}

void read_trackers(const json* value, Problem& p) {
  if (!value) throw InputError("trackers", "required key is missing");
  if (!value->is_array() || value->empty())
    throw InputError("trackers", "expected a non-empty list of trackers, got " + show(*value));
  if (value->size() > kMaxTrackers)
    throw InputError("trackers", "at most " + std::to_string(kMaxTrackers) + " trackers, got " +
                                     std::to_string(value->size()));
  std::set<std::string> names;
  for (std::size_t i = 0; i < value->size(); ++i) {
    TrackerEntry e = read_tracker((*value)[i], join_path("trackers", i), i);
    if (!names.insert(e.tracker.name).second)
      throw InputError(join_path(join_path("trackers", i), "name"),
                       "duplicate tracker name " + show(json(e.tracker.name)));
    p.trackers.push_back(std::move(e));
  }
  // The history holds the Moon when some tracker tests it (docs/model.md 11); below the least
  // of their minimum illuminations it can blind none of them.
  MoonSetup& moon = p.flight.moon;
  moon = {};
  for (const TrackerEntry& e : p.trackers) {
    if (!e.tracker.moon_exclusion_rad) continue;
    moon.min_illumination = moon.enabled
                                ? std::min(moon.min_illumination, e.tracker.moon_min_illumination)
                                : e.tracker.moon_min_illumination;
    moon.enabled = true;
  }
  // The body rate in the history when some tracker has a rate limit (docs/model.md 14).
  p.flight.body_rate = false;
  for (const TrackerEntry& e : p.trackers)
    p.flight.body_rate = p.flight.body_rate || e.tracker.max_rate_rad_s.has_value();
}

// The attitude-knowledge requirement (docs/model.md 15): a number (the worst direction) or
// [x, y, z] (about each body axis), arcsec, against sigma_multiple times 1 sigma.
void read_accuracy(const json* value, Problem& p) {
  p.flight.accuracy.reset();
  if (!value) return;
  const ObjectReader r(*value, "accuracy", {"requirement_arcsec", "sigma_multiple", "comment"});
  AccuracyRequirement a;
  const json& req = r.require("requirement_arcsec");
  const std::string path = r.path_of("requirement_arcsec");
  if (req.is_array()) {
    if (req.size() != 3)
      throw InputError(path,
                       "expected a number (the worst direction) or [x, y, z] (about each "
                       "body axis), arcsec, got " +
                           show(req));
    const Range positive = Range::above(0, "arcsec");
    a.per_axis_rad = Vec3{as_number(req[0], join_path(path, 0), positive) * kArcsec,
                          as_number(req[1], join_path(path, 1), positive) * kArcsec,
                          as_number(req[2], join_path(path, 2), positive) * kArcsec};
  } else {
    a.worst_rad = as_number(req, path, Range::above(0, "arcsec")) * kArcsec;
  }
  a.sigma_multiple = r.number("sigma_multiple", 3, Range::above(0, ""));
  if (p.trackers.size() > kMaxAccuracyTrackers)
    throw InputError("accuracy", "at most " + std::to_string(kMaxAccuracyTrackers) +
                                     " trackers (the measures count the steps in each of the "
                                     "2^T sets of delivering trackers), got " +
                                     std::to_string(p.trackers.size()));
  for (std::size_t i = 0; i < p.trackers.size(); ++i)
    if (!p.trackers[i].tracker.noise)
      throw InputError(join_path(join_path("trackers", i), "noise_cross_arcsec"),
                       "missing: accuracy needs every tracker's noise (noise_cross_arcsec and "
                       "noise_roll_arcsec, 1 sigma)");
  p.flight.accuracy = a;
}

// {"<m>": bound, ...}: a requirement for each m in 1..n (the object's keys are m).
void read_requirements_by_m(const ObjectReader& r, const std::string& key, ObjectiveTerm::Kind kind,
                            const Range& range, const char* example, Problem& p) {
  const json* value = r.find(key);
  if (!value) return;
  const std::string path = r.path_of(key);
  const int n = static_cast<int>(p.trackers.size());
  if (!value->is_object())  // {} is allowed: no requirement (a sweep may empty it)
    throw InputError(path, std::string("expected an object from the number of trackers m to its "
                                       "bound, such as ") +
                               example + ", got " + show(*value));
  for (const auto& item : value->items()) {
    const std::string at = join_path(path, item.key());
    int m = 0;
    for (char c : item.key()) m = (c >= '0' && c <= '9' && m < 1000) ? 10 * m + (c - '0') : -1;
    if (item.key().empty() || item.key()[0] == '0' || m < 1 || m > n)
      throw InputError(at, "the key is m, the number of trackers, from 1 to " + std::to_string(n) +
                               ", such as " + example);
    Requirement q;
    q.term = ObjectiveTerm{kind, m, 0.0};
    q.bound = as_number(item.value(), at, range);
    p.requirements.push_back(std::move(q));
  }
}

void read_constraints(const json* value, Problem& p) {
  if (!value) return;
  const ObjectReader r(
      *value, "constraints",
      {"min_separation_deg", "max_separation_deg", "max_outage_s", "min_t_rel", "min_at_least",
       "min_accuracy_met", "min_device_tracker_separation_deg", "device_min", "device_max"});
  p.constraints.min_separation_rad =
      r.number("min_separation_deg", 0, Range::closed(0, 180, "deg")) * kDeg;
  if (const auto mx = r.optional_number("max_separation_deg", Range::closed(0, 180, "deg"))) {
    if (*mx * kDeg < p.constraints.min_separation_rad)
      throw InputError(r.path_of("max_separation_deg"),
                       "must not be below min_separation_deg, got " + show(json(*mx)));
    p.constraints.max_separation_rad = *mx * kDeg;
  }
  // The requirements, in file order of kinds: outages, T_rel, A_m, accuracy.
  read_requirements_by_m(r, "max_outage_s", ObjectiveTerm::Kind::longest_outage,
                         Range::at_least(0, "s"), "{\"2\": 60}", p);
  if (const auto t = r.optional_number("min_t_rel", Range::closed(0, 1, "")))
    p.requirements.push_back({{ObjectiveTerm::Kind::min_t_rel, 0, 0.0}, *t});
  read_requirements_by_m(r, "min_at_least", ObjectiveTerm::Kind::at_least, Range::closed(0, 1, ""),
                         "{\"2\": 0.99}", p);
  if (const auto a = r.optional_number("min_accuracy_met", Range::closed(0, 1, ""))) {
    if (!p.flight.accuracy)
      throw InputError(r.path_of("min_accuracy_met"),
                       "needs an accuracy section (accuracy.requirement_arcsec) and every "
                       "tracker's noise");
    p.requirements.push_back({{ObjectiveTerm::Kind::accuracy_met, 0, 0.0}, *a});
  }
  // The devices (docs/model.md 17): requirements on their fields, and the least angle
  // between each device's axis and every boresight (a device's own key wins).
  read_device_requirements(r, p);
  if (const auto sep =
          r.optional_number("min_device_tracker_separation_deg", Range::closed(0, 180, "deg"))) {
    if (p.devices.empty())
      throw InputError(r.path_of("min_device_tracker_separation_deg"),
                       "the problem has no devices (the devices list)");
    for (DeviceEntry& e : p.devices)
      if (!e.separation_given) e.min_tracker_separation_rad = *sep * kDeg;
  }
}

void read_objective(const json* value, Problem& p) {
  const int n = static_cast<int>(p.trackers.size());
  if (!value) {
    p.objective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0}};
    return;
  }
  if (!value->is_object() || value->empty())
    throw InputError(
        "objective",
        "expected an object of weights such as {\"mean_t_rel\": 1}, got " + show(*value));
  std::vector<std::string> known = {"mean_t_rel", "min_t_rel", "accuracy_met"};
  for (int m = 1; m <= n; ++m) {
    known.push_back("at_least_" + std::to_string(m));
    known.push_back("longest_outage_" + std::to_string(m));
  }
  for (const auto& item : value->items()) {
    const std::string path = join_path("objective", item.key());
    const double weight = as_number(item.value(), path, Range::any());
    std::optional<ObjectiveTerm> term = read_device_term(item.key(), weight, p, path);
    if (!term) term = ObjectiveTerm::parse(item.key(), weight);
    if (!term) {
      const std::string near = closest_key(item.key(), known);
      throw InputError(path, "unknown objective term" +
                                 (near.empty() ? std::string("; expected mean_t_rel, min_t_rel, "
                                                             "at_least_<m>, longest_outage_<m>, "
                                                             "accuracy_met or <device>.<field>")
                                               : "; did you mean " + near + "?"));
    }
    if (term->kind == ObjectiveTerm::Kind::accuracy_met && !p.flight.accuracy)
      throw InputError(path,
                       "needs an accuracy section (accuracy.requirement_arcsec) and every "
                       "tracker's noise");
    if ((term->kind == ObjectiveTerm::Kind::at_least ||
         term->kind == ObjectiveTerm::Kind::longest_outage) &&
        (term->m < 1 || term->m > n))
      throw InputError(
          path, "m must be between 1 and the number of trackers (" + std::to_string(n) + ")");
    p.objective.push_back(*term);
  }
}

void read_optimizer(const json* value, Problem& p) {
  if (!value) return;
  std::vector<std::string> keys = optimizer_keys();
  keys.push_back("seed");
  keys.push_back("max_evals");
  const ObjectReader r(*value, "optimizer", keys);
  read_optimizer_fields(r, p.optimizer);
  p.optimizer.max_evals =
      static_cast<int>(r.integer("max_evals", p.optimizer.max_evals, 1, 100'000'000));
  p.optimizer.seed = static_cast<std::uint64_t>(
      r.integer("seed", static_cast<long long>(p.optimizer.seed), 0, 9'007'199'254'740'992LL));
}

}  // namespace

namespace {
void read_algorithm(const ObjectReader& r, const std::string& key, std::string& out) {
  out = r.string(key, out);
  std::string why;
  if (!is_supported_algorithm(out, &why)) {
    // NLopt's names are upper case: ln_cobyla and LN_COBILA both mean LN_COBYLA.
    std::string upper = out;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    std::string near = is_supported_algorithm(upper) ? upper : "";
    if (near.empty()) near = closest_key(upper, supported_algorithms());
    throw InputError(r.path_of(key),
                     show(json(out)) + " " + why +
                         (near.empty() ? std::string(" (e.g. \"LN_COBYLA\", \"LN_SBPLX\", "
                                                     "\"GN_ISRES\", \"GN_DIRECT_L\")")
                                       : "; did you mean " + near + "?"));
  }
}
}  // namespace

std::vector<std::string> optimizer_keys() {
  return {"algorithm", "local_algorithm",  "starts",     "samples",
          "xtol_deg",  "initial_step_deg", "population", "polish_fraction"};
}

void read_optimizer_fields(const ObjectReader& r, SearchSettings& o) {
  read_algorithm(r, "algorithm", o.algorithm);
  read_algorithm(r, "local_algorithm", o.local_algorithm);
  if (o.local_algorithm.rfind("LN_", 0) != 0)
    throw InputError(
        r.path_of("local_algorithm"),
        "must be a local derivative-free algorithm (LN_*), got " + show(json(o.local_algorithm)));
  o.starts = static_cast<int>(r.integer("starts", o.starts, 1, 100'000));
  o.samples = static_cast<int>(r.integer("samples", o.samples, 0, 100'000'000));
  o.xtol = r.number("xtol_deg", o.xtol, Range::above(0, "deg"));
  o.initial_step = r.number("initial_step_deg", o.initial_step, Range::open(0, 360, "deg"));
  o.population = static_cast<int>(r.integer("population", o.population, 0, 1'000'000));
  o.polish_fraction = r.number("polish_fraction", o.polish_fraction, Range::half_open(0, 1, ""));
}

std::string closest_name(std::string_view name, const std::vector<std::string>& allowed) {
  return closest_key(name, allowed);
}

std::vector<std::string> problem_warnings(const Problem& p) {
  std::vector<std::string> w;
  const FlightSetup& f = p.flight;
  const double a = f.elements.semi_major_axis_m;
  const double period_s = 2.0 * kPi * std::sqrt(a * a * a / f.constants.mu_m3_s2);
  auto number = [](double x) {  // six significant digits, no trailing zeros: 600, 5676.98
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", x);
    return std::string(text);
  };
  if (f.step_s > period_s / 20.0)
    w.push_back("simulation.step_s: " + number(f.step_s) + " s is more than 1/20 of the orbit (" +
                number(period_s) +
                " s): the eclipse, the retargets and the outages are resolved coarsely");
  if (f.duration_s < period_s)
    w.push_back("simulation.duration_s: " + number(f.duration_s) +
                " s is shorter than one orbit (" + number(period_s) +
                " s): each replication sees only part of it");
  const double i_deg = f.elements.inclination_rad / kDeg;
  if (!p.inclination_was_sso && i_deg > 0.0 && i_deg < 3.2)
    w.push_back("orbit.inclination_deg: " + number(i_deg) + " deg looks like radians (" +
                number(i_deg) + " rad = " + number(i_deg / kDeg) +
                " deg); inclinations are in deg");
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    const TrackerEntry& e = p.trackers[t];
    const std::string at = join_path("trackers", t) + ".";
    auto radians = [&](const std::string& key, double rad) {
      if (rad > 0.0 && rad < 2.0 * kDeg)
        w.push_back(at + key + ": " + number(rad / kDeg) +
                    " deg looks like radians; exclusion angles are in deg");
    };
    radians("sun_exclusion_deg", e.tracker.sun_exclusion_rad);
    radians("earth_exclusion_deg", e.tracker.earth_exclusion_rad);
    if (e.tracker.moon_exclusion_rad) radians("moon_exclusion_deg", *e.tracker.moon_exclusion_rad);
    if (e.region) {
      double az, el;
      az_el_from_boresight(e.tracker.boresight_B, az, el);
      const double outside = e.region->signed_distance_deg(az / kDeg, el / kDeg);
      if (e.fixed && outside > 1e-9)
        w.push_back(at + "fixed: the tracker is fixed " + number(outside) +
                    " deg outside its own region (az/el plane); optimize keeps it there");
      for (std::size_t g = 0; g < e.region->polygons().size(); ++g) {
        const PolygonWithHoles& poly = e.region->polygons()[g];
        std::vector<const Ring*> rings = {&poly.outer};
        for (const Ring& h : poly.holes) rings.push_back(&h);
        for (const Ring* ring : rings)
          for (std::size_t k = 0; k < ring->size(); ++k) {
            const AzElPoint& u = (*ring)[k];
            const AzElPoint& v = (*ring)[(k + 1) % ring->size()];
            if (std::abs(v[0] - u[0]) > 180.0) {
              w.push_back(at + "region: an edge from az " + number(u[0]) + " to az " +
                          number(v[0]) + " deg spans " + number(std::abs(v[0] - u[0])) +
                          " deg of azimuth, the long way round; to cross the +-180 seam, "
                          "continue past it (e.g. 170 to 190)");
              break;
            }
          }
      }
    }
  }
  for (const Requirement& q : p.requirements)
    if (q.at_most() && q.in_seconds() && q.bound > 0 && q.bound < f.step_s)
      w.push_back(q.key() + ": " + number(q.bound) + " s is shorter than one step (" +
                  number(f.step_s) + " s): outages last whole steps, so only none at all meets it");
  for (const ObjectiveTerm& term : p.objective) {
    const std::string at = "objective." + term.key();
    // Less is better for an outage, a relay's gap and a radiator's view of the Earth.
    const bool device = term.kind == ObjectiveTerm::Kind::device;
    const bool outage = term.kind == ObjectiveTerm::Kind::longest_outage ||
                        (device && (term.field == DeviceField::longest_gap_s ||
                                    term.field == DeviceField::earth_view_factor));
    if (outage && term.weight > 0)
      w.push_back(at + (device && term.field == DeviceField::earth_view_factor
                            ? ": a positive weight rewards a radiator that sees more of the "
                              "warm Earth; give it a negative weight to penalise that"
                            : ": a positive weight rewards longer outages; give it a negative "
                              "weight to penalise them"));
    if (!outage && term.weight < 0)
      w.push_back(at +
                  ": a negative weight rewards less of it; give it a positive weight to "
                  "ask for more");
  }
  for (std::string& d : device_warnings(p)) w.push_back(std::move(d));
  return w;
}

std::vector<Tracker> Problem::tracker_list() const {
  std::vector<Tracker> out;
  for (const TrackerEntry& e : trackers) {
    out.push_back(e.tracker);
    const std::optional<double> margin = e.structure_margin_rad(e.tracker.boresight_B);
    out.back().obstructed = margin && *margin < 0.0;
  }
  return out;
}

std::optional<double> TrackerEntry::structure_margin_rad(Vec3 e) const {
  if (!structure_view) return std::nullopt;
  return structure_view->angular_distance(e) - clearance_rad;
}

namespace {

// The `spacecraft` block: the mesh, read relative to the problem file's folder, and each
// tracker's view of it from its aperture.
void read_spacecraft(const json* value, Problem& p, const std::string& base_directory) {
  if (!value) {
    for (std::size_t t = 0; t < p.trackers.size(); ++t)
      if (p.trackers[t].position_m)
        p.warnings.push_back(join_path(join_path("trackers", t), "position_m") +
                             ": has no effect without spacecraft.mesh");
    return;
  }
  const ObjectReader r(*value, "spacecraft", {"mesh", "mesh_unit", "comment"});
  Spacecraft sc;
  const std::string given = as_string(r.require("mesh"), r.path_of("mesh"));
  if (given.empty()) throw InputError(r.path_of("mesh"), "must not be empty");
  std::filesystem::path path(given);
  if (path.is_relative() && !base_directory.empty())
    path = std::filesystem::path(base_directory) / path;
  sc.mesh_path = std::filesystem::absolute(path).lexically_normal().string();
  sc.mesh_unit = r.choice("mesh_unit", "m", {"m", "cm", "mm", "in"});
  sc.unit_m = sc.mesh_unit == "mm"   ? 1e-3
              : sc.mesh_unit == "cm" ? 1e-2
              : sc.mesh_unit == "in" ? 0.0254
                                     : 1.0;
  try {
    sc.structure = std::make_shared<const Structure>(Structure::read(sc.mesh_path, sc.unit_m));
  } catch (const StructureError& e) {
    throw InputError(r.path_of("mesh"), e.what());
  }
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    TrackerEntry& e = p.trackers[t];
    const std::string at = join_path(join_path("trackers", t), "position_m");
    if (!e.position_m)
      throw InputError(at,
                       "needed with spacecraft.mesh: the centre of the tracker's aperture in "
                       "body axes, m");
    const Vec3 q = *e.position_m;
    if (sc.structure->is_inside(q)) {
      char where[96];
      std::snprintf(where, sizeof where, "[%.4g, %.4g, %.4g]", q.x, q.y, q.z);
      throw InputError(at, std::string("the aperture ") + where +
                               " m lies inside the spacecraft's structure (the mesh is closed "
                               "there); put it on the outside of its face");
    }
    e.structure_view = std::make_shared<const Structure::View>(sc.structure->seen_from(q));
  }
  p.spacecraft = std::move(sc);
}

// Every step of every replication must lie inside the OEM's and the AEM's records.
void check_tables_cover(const Problem& p) {
  const FlightSetup& f = p.flight;
  const double last = static_cast<double>(f.steps() - 1) * f.step_s;
  for (std::size_t rep = 0; rep < f.replications; ++rep) {
    const double t0 = f.replication_start_s(rep), t1 = t0 + last;
    const auto fail = [&](const std::string& key, const std::string& path, double start,
                          double stop) {
      throw InputError(
          key, path + " covers " + format_epoch(f.epoch, start) + " to " +
                   format_epoch(f.epoch, stop) + ", but replication " + std::to_string(rep) +
                   " flies " + format_epoch(f.epoch, t0) + " to " + format_epoch(f.epoch, t1) +
                   (rep > 0 && f.epoch_spread_days > 0
                        ? " (simulation.epoch_spread_days spreads the replications over " +
                              show(json(f.epoch_spread_days)) +
                              " days; 0 flies them all from "
                              "the epoch)"
                        : ""));
    };
    if (f.orbit_table && !f.orbit_table->covers(t0, t1))
      fail("orbit.oem_file", p.oem_path, f.orbit_table->start_s(), f.orbit_table->stop_s());
    if (f.attitude_table && !f.attitude_table->covers(t0, t1))
      fail("attitude.aem_file", p.aem_path, f.attitude_table->start_s(),
           f.attitude_table->stop_s());
  }
}

}  // namespace

Problem load_problem(const json& document, const InputLimits& limits,
                     const std::string& base_directory) {
  const ObjectReader root(document, "",
                          {"name", "description", "comment", "epoch", "preset", "orbit", "models",
                           "simulation", "attitude", "trackers", "devices", "spacecraft",
                           "accuracy", "constraints", "objective", "optimizer", "constants"});
  Problem p;
  p.name = root.string("name", "");
  p.description = root.string("description", root.string("comment", ""));
  p.preset = root.choice("preset", "default", {"default", "paper"});
  Preset preset;
  if (p.preset == "paper") preset = {SunModel::paper, false, true};

  read_constants(root.find("constants"), p.flight.constants);
  p.epoch_text = root.string("epoch", "2026-03-21T00:00:00Z");
  try {
    p.flight.epoch = parse_epoch(p.epoch_text);
  } catch (const std::invalid_argument& e) {
    throw InputError("epoch", std::string(e.what()) + ", got " + show(json(p.epoch_text)));
  }
  read_models(root.find("models"), preset, p);
  read_orbit(root.find("orbit"), p, base_directory, limits);
  read_simulation(root.find("simulation"), p, limits);
  read_attitude(root.find("attitude"), p, base_directory, limits);
  check_tables_cover(p);
  read_trackers(root.find("trackers"), p);
  read_devices(root.find("devices"), p);
  read_spacecraft(root.find("spacecraft"), p, base_directory);
  read_accuracy(root.find("accuracy"), p);
  read_constraints(root.find("constraints"), p);
  read_objective(root.find("objective"), p);
  read_optimizer(root.find("optimizer"), p);
  for (std::string& w : problem_warnings(p)) p.warnings.push_back(std::move(w));
  // What the loader chose: where a free tracker or device without a direction starts.
  const auto note_start = [&](const std::string& path, const char* what, Vec3 axis, bool has_region,
                              const char* used_by) {
    double az, el;
    az_el_from_boresight(axis, az, el);
    char where[96];
    std::snprintf(where, sizeof where, "az %.2f, el %.2f deg", az / kDeg, el / kDeg);
    p.notes.push_back(path + ": no " + what + " given: it starts at " + where +
                      (has_region ? ", the point deepest inside its region"
                                  : ", the zenith (-z_B), as it has no region") +
                      "; optimize searches it, " + used_by + " use this start");
  };
  for (std::size_t t = 0; t < p.trackers.size(); ++t)
    if (p.trackers[t].boresight_defaulted)
      note_start(join_path("trackers", t), "boresight", p.trackers[t].tracker.boresight_B,
                 p.trackers[t].region.has_value(), "evaluate, map and timeline");
  for (std::size_t d = 0; d < p.devices.size(); ++d)
    if (p.devices[d].axis_defaulted)
      note_start(join_path("devices", d), "mounting direction", p.devices[d].device.axis_B,
                 p.devices[d].region.has_value(), "evaluate and timeline");
  return p;
}

std::size_t device_index(const Problem& p, const std::string& name, const std::string& option) {
  std::string names;
  for (std::size_t d = 0; d < p.devices.size(); ++d) {
    if (p.devices[d].device.name == name) return d;
    names += (d ? ", " : "") + p.devices[d].device.name;
  }
  throw InputError(
      option, "no device named \"" + name + "\"" +
                  (names.empty() ? "; the problem has no devices" : "; the problem has " + names));
}

std::vector<Device> Problem::device_list() const {
  std::vector<Device> out;
  for (const DeviceEntry& e : devices) out.push_back(e.device);
  return out;
}

std::size_t tracker_index(const Problem& p, const std::string& name, const std::string& option) {
  std::string names;
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    if (p.trackers[t].tracker.name == name) return t;
    names += (t ? ", " : "") + p.trackers[t].tracker.name;
  }
  throw InputError(option, "no tracker named \"" + name + "\"; the problem has " + names);
}

json parse_json_text(const std::string& text, const std::string& what, const InputLimits& limits) {
  const std::size_t kMaxBytes = limits.max_file_bytes;
  if (text.size() > kMaxBytes)
    throw InputError("", what + ": file is larger than the " + std::to_string(kMaxBytes >> 20) +
                             " MiB limit (" + std::to_string(text.size()) +
                             " bytes; raise it with --max-input-mib N)");
  check_nesting(text, what, limits.max_nesting);
  try {
    return json::parse(text);
  } catch (const json::out_of_range& e) {  // 1e999: nlohmann says which number, not where
    throw InputError("", what + ": not valid JSON (" + overflowing_number(text) + ")");
  } catch (const json::exception& e) {
    // Drop nlohmann's "[json.exception.parse_error.101] " tag: the reader wants the reason.
    std::string message = e.what();
    const auto tag_end = message.find("] ");
    if (message.rfind("[json.exception.", 0) == 0 && tag_end != std::string::npos)
      message.erase(0, tag_end + 2);
    throw InputError("", what + ": not valid JSON (" + printable(message) + ")");
  }
}

json resolved_json(const Problem& p) {
  const FlightSetup& f = p.flight;
  const OrbitElements& el = f.elements;
  const double R = f.constants.earth_radius_m;
  json j;
  j["name"] = p.name;
  if (!p.description.empty()) j["description"] = p.description;
  j["epoch"] = p.epoch_text;
  j["preset"] = p.preset;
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
  j["simulation"] = {{"duration_s", f.duration_s},
                     {"step_s", f.step_s},
                     {"replications", f.replications},
                     {"seed", f.seed},
                     {"epoch_spread_days", f.epoch_spread_days}};
  const AttitudeProfile& a = f.attitude;
  auto vec = [](Vec3 v) { return json::array({v.x, v.y, v.z}); };
  j["attitude"] = {{"imaging",
                    {{"enabled", a.imaging},
                     {"min_sun_elevation_deg", a.min_sun_elevation_rad / kDeg},
                     {"max_off_nadir_deg", a.max_off_nadir_rad / kDeg},
                     {"retarget_interval_s", a.retarget_interval_s}}},
                   {"sun_pointing",
                    {{"enabled", a.sun_pointing},
                     {"panel_normal_body", vec(a.panel_normal_B)},
                     {"secondary_body", vec(a.secondary_B)}}}};
  if (!p.aem_path.empty()) j["attitude"]["aem_file"] = p.aem_path;
  if (a.slew)
    j["attitude"]["slew"] = {{"max_rate_deg_s", a.slew->max_rate_rad_s / kDeg},
                             {"max_accel_deg_s2", a.slew->max_accel_rad_s2 / kDeg}};
  j["trackers"] = json::array();
  for (const TrackerEntry& e : p.trackers) {
    double az, el_rad;
    az_el_from_boresight(e.tracker.boresight_B, az, el_rad);
    json t = {{"name", e.tracker.name},
              {"fov_deg", e.fov_rad / kDeg},
              {"sun_exclusion_deg", e.tracker.sun_exclusion_rad / kDeg},
              {"earth_exclusion_deg", e.tracker.earth_exclusion_rad / kDeg},
              {"atmosphere_km", e.tracker.atmosphere_m / kKm},
              {"fixed", e.fixed}};
    if (e.tracker.earth_dark_exclusion_rad)
      t["earth_dark_exclusion_deg"] = *e.tracker.earth_dark_exclusion_rad / kDeg;
    if (e.tracker.moon_exclusion_rad) {
      t["moon_exclusion_deg"] = *e.tracker.moon_exclusion_rad / kDeg;
      t["moon_min_illumination"] = e.tracker.moon_min_illumination;
    }
    if (e.tracker.max_rate_rad_s) t["max_rate_deg_s"] = *e.tracker.max_rate_rad_s / kDeg;
    if (e.tracker.reacquisition_s > 0) t["reacquisition_s"] = e.tracker.reacquisition_s;
    if (e.position_m) t["position_m"] = {e.position_m->x, e.position_m->y, e.position_m->z};
    if (p.spacecraft) t["structure_clearance_deg"] = e.clearance_rad / kDeg;
    if (e.tracker.noise) {
      t["noise_cross_arcsec"] = e.tracker.noise->cross_rad / kArcsec;
      t["noise_roll_arcsec"] = e.tracker.noise->roll_rad / kArcsec;
    }
    if (e.given_as_vector) {
      t["boresight_body"] = vec(e.tracker.boresight_B);
    } else {
      t["az_deg"] = az / kDeg;
      t["el_deg"] = el_rad / kDeg;
    }
    if (e.region) {
      json polygons = json::array();
      for (const PolygonWithHoles& poly : e.region->polygons())
        polygons.push_back({{"outer", poly.outer}, {"holes", poly.holes}});
      t["region"] = polygons;
    }
    j["trackers"].push_back(t);
  }
  if (const auto& req = p.flight.accuracy) {
    j["accuracy"] = {{"sigma_multiple", req->sigma_multiple}};
    if (req->worst_rad)
      j["accuracy"]["requirement_arcsec"] = *req->worst_rad / kArcsec;
    else
      j["accuracy"]["requirement_arcsec"] = {req->per_axis_rad->x / kArcsec,
                                             req->per_axis_rad->y / kArcsec,
                                             req->per_axis_rad->z / kArcsec};
  }
  j["constraints"] = {{"min_separation_deg", p.constraints.min_separation_rad / kDeg}};
  if (p.constraints.max_separation_rad)
    j["constraints"]["max_separation_deg"] = *p.constraints.max_separation_rad / kDeg;
  for (const Requirement& q : p.requirements) {
    json& c = j["constraints"];
    switch (q.term.kind) {
      case ObjectiveTerm::Kind::longest_outage:
        c["max_outage_s"][std::to_string(q.term.m)] = q.bound;
        break;
      case ObjectiveTerm::Kind::at_least:
        c["min_at_least"][std::to_string(q.term.m)] = q.bound;
        break;
      case ObjectiveTerm::Kind::min_t_rel:
        c["min_t_rel"] = q.bound;
        break;
      case ObjectiveTerm::Kind::accuracy_met:
        c["min_accuracy_met"] = q.bound;
        break;
      case ObjectiveTerm::Kind::device:
        c[q.maximum ? "device_max" : "device_min"][q.term.key()] = q.bound;
        break;
      case ObjectiveTerm::Kind::mean_t_rel:
        break;
    }
  }
  if (!p.devices.empty()) j["devices"] = devices_resolved_json(p);
  j["objective"] = json::object();
  for (const ObjectiveTerm& term : p.objective) j["objective"][term.key()] = term.weight;
  j["optimizer"] = {{"algorithm", p.optimizer.algorithm},
                    {"local_algorithm", p.optimizer.local_algorithm},
                    {"max_evals", p.optimizer.max_evals},
                    {"starts", p.optimizer.starts},
                    {"samples", p.optimizer.samples},
                    {"xtol_deg", p.optimizer.xtol},
                    {"initial_step_deg", p.optimizer.initial_step},
                    {"population", p.optimizer.population},
                    {"polish_fraction", p.optimizer.polish_fraction},
                    {"seed", p.optimizer.seed}};
  if (p.spacecraft)
    j["spacecraft"] = {{"mesh", p.spacecraft->mesh_path}, {"mesh_unit", p.spacecraft->mesh_unit}};
  tidy_numbers(j);
  return j;
}

double tidy_number(double x) {
  if (!std::isfinite(x) || x == 0.0) return x;
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", x);
  const double short_form = std::strtod(text, nullptr);
  // Within 4 units in the last place: the same number, less the conversion's noise.
  const double ulp = std::nextafter(std::abs(x), HUGE_VAL) - std::abs(x);
  return std::abs(short_form - x) <= 4.0 * ulp ? short_form : x;
}

void tidy_numbers(json& j) {
  if (j.is_number_float()) {
    j = tidy_number(j.get<double>());
  } else if (j.is_structured()) {
    for (json& v : j) tidy_numbers(v);
  }
}

}  // namespace stplace
