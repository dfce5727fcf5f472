// The problem file's `attitude` block (docs/problem-files.md): the modes, the slews, the mission's
// attitude plan.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "problem/readers.hpp"
#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/problem/ccsds.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

void read_attitude(const json* value, Problem& p, const std::string& base_directory,
                   const InputLimits& limits) {
  AttitudeProfile& a = p.flight.attitude;
  a.earth_rotation_rad_s = p.flight.constants.earth_rotation_rad_s;
  if (!value) return;
  const ObjectReader r(*value, "attitude",
                       {"imaging", "sun_pointing", "slew", "aem_file", "yaw_steering"});
  a.yaw_steering = r.boolean("yaw_steering", false);  // docs/model.md 19
  if (a.yaw_steering && r.has("aem_file"))
    throw InputError(r.path_of("yaw_steering"),
                     "not with aem_file: the plan gives every attitude, so there is nothing to "
                     "steer; put the yaw in the AEM file, or remove one of the two");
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
    p.input_files.push_back({r.path_of("aem_file"), p.aem_path, aem.sha256});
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

void write_attitude(const Problem& p, json& j) {
  const FlightSetup& f = p.flight;
  const AttitudeProfile& a = f.attitude;
  j["attitude"] = {{"imaging",
                    {{"enabled", a.imaging},
                     {"min_sun_elevation_deg", a.min_sun_elevation_rad / kDeg},
                     {"max_off_nadir_deg", a.max_off_nadir_rad / kDeg},
                     {"retarget_interval_s", a.retarget_interval_s}}},
                   {"sun_pointing",
                    {{"enabled", a.sun_pointing},
                     {"panel_normal_body", vector_json(a.panel_normal_B)},
                     {"secondary_body", vector_json(a.secondary_B)}}}};
  if (!p.aem_path.empty()) j["attitude"]["aem_file"] = p.aem_path;
  if (a.yaw_steering)
    j["attitude"]["yaw_steering"] = true;  // absent: the same fingerprint as before
  if (a.slew)
    j["attitude"]["slew"] = {{"max_rate_deg_s", a.slew->max_rate_rad_s / kDeg},
                             {"max_accel_deg_s2", a.slew->max_accel_rad_s2 / kDeg}};
}

}  // namespace stplace
