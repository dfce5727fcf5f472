#include "stplace/output/report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "output/format.hpp"
#include "stplace/core/version.hpp"
#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/model/kernels/delivery.hpp"
#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/output/device_report.hpp"
#include "stplace/output/plot.hpp"
#include "stplace/problem/ccsds.hpp"
#include "stplace/simulation/timeline.hpp"

namespace stplace {
namespace {

using nlohmann::json;

using format::fixed;
using format::kModes;
using format::number_or_null;

double ratio(std::uint64_t a, std::uint64_t b) {
  return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
}

}  // namespace

std::string exclusions_text(const Problem& p) {
  bool dark = false, moon = false;
  for (const TrackerEntry& e : p.trackers) {
    dark = dark || e.tracker.earth_dark_exclusion_rad.has_value();
    moon = moon || e.tracker.moon_exclusion_rad.has_value();
  }
  return std::string("Sun, Earth") + (dark ? " (lit and dark limb)" : " (one limb margin)") +
         (moon ? ", Moon" : ", no Moon") + "; shadow " +
         (p.flight.eclipse == EclipseModel::conical ? "conical (umbra, penumbra)" : "cylindrical");
}

json exclusions_json(const Problem& p) {
  json j = {{"sun", true}, {"earth_lit", true}, {"earth_dark", false}, {"moon", false}};
  for (const TrackerEntry& e : p.trackers) {
    if (e.tracker.earth_dark_exclusion_rad) j["earth_dark"] = true;
    if (e.tracker.moon_exclusion_rad) j["moon"] = true;
  }
  j["eclipse"] = p.flight.eclipse == EclipseModel::conical ? "conical" : "cylindrical";
  return j;
}

namespace {

// The time in slews per mode, in the enum's order, for the modes flown (pooled over
// replications; the flight's, so any tracker's breakdown has it). Empty without slews
// or without the breakdown.
std::vector<std::pair<AttitudeMode, double>> slew_time_by_mode(const Problem& p,
                                                               const Evaluation& ev) {
  std::vector<std::pair<AttitudeMode, double>> out;
  if (!p.flight.attitude.slew || ev.trackers.empty()) return out;
  const ModeCounts& b = ev.trackers[0].by_mode;
  for (std::size_t m = 0; m < 4; ++m)
    if (b.steps[m]) out.emplace_back(static_cast<AttitudeMode>(m), ratio(b.slewing[m], b.steps[m]));
  return out;
}

}  // namespace

std::string slews_text(const Problem& p) {
  if (p.flight.attitude_table)
    return "the plan of attitude.aem_file (its turns are its own; no attitude.slew)";
  if (!p.flight.attitude.slew) return "instantaneous turns (no attitude.slew)";
  const SlewLimits& limits = *p.flight.attitude.slew;
  const SlewSummary& s = *p.slews;
  std::string text = "rest-to-rest eigen-axis slews at most " +
                     fixed(limits.max_rate_rad_s / kDeg, 3) + " deg/s, " +
                     fixed(limits.max_accel_rad_s2 / kDeg, 3) + " deg/s^2";
  if (p.flight.attitude.imaging)
    text += "; the largest retarget (" + fixed(s.retarget_rad / kDeg, 1) + " deg) takes " +
            fixed(s.retarget_s, 1) + " s";
  if (s.sun_turn_rad)
    text += "; the first turn to Sun pointing (" + fixed(*s.sun_turn_rad / kDeg, 1) +
            " deg) takes " + fixed(*s.sun_turn_s, 1) + " s";
  return text;
}

json slews_json(const Problem& p) {
  if (!p.flight.attitude.slew) return nullptr;
  const SlewLimits& limits = *p.flight.attitude.slew;
  const SlewSummary& s = *p.slews;
  json j = {{"max_rate_deg_s", limits.max_rate_rad_s / kDeg},
            {"max_accel_deg_s2", limits.max_accel_rad_s2 / kDeg},
            {"largest_retarget_deg", s.retarget_rad / kDeg},
            {"largest_retarget_s", s.retarget_s}};
  j["sun_pointing_turn_deg"] = s.sun_turn_rad ? json(*s.sun_turn_rad / kDeg) : json(nullptr);
  j["sun_pointing_turn_s"] = s.sun_turn_s ? json(*s.sun_turn_s) : json(nullptr);
  return j;
}

json provenance_json(const Provenance& p, const Problem& problem) {
  json j = {{"program", "stplace"},     {"version", version()},
            {"input", p.input_path},    {"input_sha256", p.input_sha256},
            {"overrides", p.overrides}, {"seed", problem.flight.seed}};
  if (!problem.input_files.empty()) {  // the mesh, OEM and AEM as read
    json files = json::array();
    for (const InputFile& f : problem.input_files)
      files.push_back({{"key", f.key}, {"path", f.path}, {"sha256", f.sha256}});
    j["input_files"] = files;
  }
  return j;
}

namespace {

json faces_json(const SunTally& t) {
  json f = json::object();
  for (int face = 0; face < kFaces; ++face)
    f[std::string(face_name(face))] = tidy_number(t.lit_fraction(face));
  return f;
}

json direction_json(Vec3 v) {
  return json::array({tidy_number(v.x), tidy_number(v.y), tidy_number(v.z)});
}

// A row of the faces table: each face's lit fraction in %, then the mean direction.
std::string faces_row(const std::string& label, const SunTally& t) {
  char cell[48];
  std::string row = label;
  row.resize(14, ' ');
  for (int face = 0; face < kFaces; ++face) {
    std::snprintf(cell, sizeof cell, "%6.0f", 100 * t.lit_fraction(face));
    row += cell;
  }
  const Vec3 m = t.mean_B();
  std::snprintf(cell, sizeof cell, "   [%6.3f %6.3f %6.3f]", m.x, m.y, m.z);
  return row + cell + "\n";
}

}  // namespace

json sun_sides_json(const SunSides& s) {
  const int sun = s.sun.side_sun_face(), cold = s.sun.cold_face();
  const int earth = s.sun.earth_face(), zenith = earth ^ 1;
  json j = {{"replications", s.sun.replications},
            {"steps", s.sun.steps},
            {"sunlit_steps", s.sun.all.sunlit_steps},
            {"earth_face", std::string(face_name(earth))},
            {"zenith_face", std::string(face_name(zenith))},
            {"zenith_face_fraction", tidy_number(s.sun.all.lit_fraction(zenith))},
            {"sun_side", std::string(face_name(sun))},
            {"sun_side_fraction", tidy_number(s.sun.all.lit_fraction(sun))},
            {"cold_side", std::string(face_name(cold))},
            {"cold_side_fraction", tidy_number(s.sun.all.lit_fraction(cold))},
            {"faces", faces_json(s.sun.all)},
            {"mean_direction_B", direction_json(s.sun.all.mean_B())}};
  json modes = json::object();
  for (std::size_t m = 0; m < s.sun.by_mode.size(); ++m) {
    const SunTally& t = s.sun.by_mode[m];
    if (!t.sunlit_steps) continue;
    modes[std::string(mode_name(static_cast<AttitudeMode>(m)))] = {
        {"sunlit_steps", t.sunlit_steps},
        {"faces", faces_json(t)},
        {"mean_direction_B", direction_json(t.mean_B())}};
  }
  j["by_mode"] = modes;
  json mountings = json::array();
  for (const MountingSun& m : s.mountings) {
    double az = 0, el = 0;
    az_el_from_boresight(m.direction_B, az, el);
    mountings.push_back(
        {{"key", m.key},
         {"name", m.name},
         {"direction", m.region ? "region centre" : "axis"},
         {"az_deg", tidy_number(az / kDeg)},
         {"el_deg", tidy_number(el / kDeg)},
         {"sun_above_fraction", tidy_number(m.sun_above_fraction)},
         {"mirrored_sun_above_fraction", tidy_number(m.mirrored_sun_above_fraction)},
         {"on_sun_side", m.on_sun_side}});
  }
  j["mountings"] = mountings;
  return j;
}

std::string sun_sides_text(const SunSides& s) {
  const int sun = s.sun.side_sun_face(), cold = s.sun.cold_face();
  const int earth = s.sun.earth_face(), zenith = earth ^ 1;
  char line[500];
  std::snprintf(line, sizeof line,
                "\nSun in body axes (%zu replication%s, %zu steps, %zu sunlit)\n"
                "  Sun side: %s, %.0f %% of sunlit time; cold side: %s, %.0f %% (of the side "
                "faces; the Earth face is %s, the zenith face %s sees the Sun %.0f %%)\n",
                s.sun.replications, s.sun.replications == 1 ? "" : "s", s.sun.steps,
                s.sun.all.sunlit_steps, std::string(face_name(sun)).c_str(),
                100 * s.sun.all.lit_fraction(sun), std::string(face_name(cold)).c_str(),
                100 * s.sun.all.lit_fraction(cold), std::string(face_name(earth)).c_str(),
                std::string(face_name(zenith)).c_str(), 100 * s.sun.all.lit_fraction(zenith));
  std::string text = line;
  if (s.sun.all.lit_fraction(sun) - s.sun.all.lit_fraction(cold) < 0.1)
    text += "  (the side faces see the Sun alike over the run: neither side is colder)\n";
  text += "  % of sunlit time on each face's side; mean Sun direction in body axes\n";
  text += "  mode          +X_B  -X_B  +Y_B  -Y_B  +Z_B  -Z_B   mean S_B\n";
  text += "  " + faces_row("all", s.sun.all);
  for (std::size_t m = 0; m < s.sun.by_mode.size(); ++m)
    if (s.sun.by_mode[m].sunlit_steps)
      text +=
          "  " + faces_row(std::string(mode_name(static_cast<AttitudeMode>(m))), s.sun.by_mode[m]);
  for (const MountingSun& m : s.mountings) {
    double az = 0, el = 0;
    az_el_from_boresight(m.direction_B, az, el);
    std::snprintf(line, sizeof line,
                  "  %-10s %s az %6.1f el %5.1f deg: the Sun above its horizon %3.0f %% of "
                  "sunlit time (%3.0f %% mirrored to the other side)%s\n",
                  m.name.c_str(), m.region ? "region centre" : "axis         ", az / kDeg,
                  el / kDeg, 100 * m.sun_above_fraction, 100 * m.mirrored_sun_above_fraction,
                  m.on_sun_side ? "  SUN SIDE" : "");
    text += line;
  }
  return text;
}

json orbit_summary_json(const OrbitSummary& s) {
  const double per_day = kSecondsPerDay / kDeg;  // rad/s -> deg/day
  json j = {{"a_km", s.semi_major_axis_m / kKm},
            {"e", s.eccentricity},
            {"inclination_deg", s.inclination_rad / kDeg},
            {"raan_deg", s.raan_rad / kDeg},
            {"perigee_altitude_km", s.perigee_altitude_m / kKm},
            {"apogee_altitude_km", s.apogee_altitude_m / kKm},
            {"period_s", s.keplerian_period_s},
            {"nodal_period_s", s.nodal_period_s},
            {"raan_rate_deg_per_day", s.rates.raan_rad_s * per_day},
            {"argp_rate_deg_per_day", s.rates.arg_perigee_rad_s * per_day},
            {"mean_anomaly_rate_deg_per_day", s.rates.mean_anomaly_rad_s * per_day},
            {"sun_synchronous", s.sun_synchronous},
            {"beta_angle_deg", s.beta_rad / kDeg},
            {"eclipse_fraction", s.eclipse_fraction},
            {"umbra_fraction", s.umbra_fraction},
            {"umbra_s", s.umbra_fraction * s.keplerian_period_s},
            {"penumbra_fraction", s.penumbra_fraction},
            {"penumbra_s", s.penumbra_fraction * s.keplerian_period_s},
            {"moon_illumination", s.moon_illumination}};
  if (s.largest_yaw_rad) {  // docs/model.md 19
    j["largest_yaw_deg"] = *s.largest_yaw_rad / kDeg;
    j["largest_yaw_at_s"] = s.largest_yaw_at_s;
  }
  return j;
}

// " (from LTAN 10.50 h = 10:30)", with the LTDN when the file gave that; "" for a node
// given as raan_deg.
std::string node_source(const Problem& p) {
  if (!p.ltan_h) return "";
  return " (from LTAN " + fixed(*p.ltan_h, 2) + " h = " + clock_time(*p.ltan_h) +
         (p.local_time_key == "orbit.ltdn_h" ? ", LTDN " + clock_time(p.local_time_given_h)
                                             : std::string()) +
         ")";
}

std::string orbit_summary_text(const Problem& p, const OrbitSummary& s) {
  const double per_day = kSecondsPerDay / kDeg;
  std::ostringstream o;
  o << "problem       " << (p.name.empty() ? "(unnamed)" : p.name) << "\n"
    << "epoch         " << p.epoch_text << " (preset " << p.preset << ")\n";
  if (p.flight.orbit_table) {
    std::size_t records = 0;
    for (const OrbitSegment& seg : p.flight.orbit_table->segments()) records += seg.records.size();
    o << "orbit file    " << p.oem_path << ": " << records << " records in "
      << p.flight.orbit_table->segments().size() << " segment(s), "
      << format_epoch(p.flight.epoch, p.flight.orbit_table->start_s()) << " to "
      << format_epoch(p.flight.epoch, p.flight.orbit_table->stop_s())
      << "; the elements below are the first record's, osculating\n";
  }
  if (p.flight.attitude_table)
    o << "attitude file " << p.aem_path << ": " << p.flight.attitude_table->size() << " records, "
      << format_epoch(p.flight.epoch, p.flight.attitude_table->start_s()) << " to "
      << format_epoch(p.flight.epoch, p.flight.attitude_table->stop_s())
      << ", slerp between them; the modes below only label the steps\n";
  o << "orbit         a = " << fixed(s.semi_major_axis_m / kKm, 3)
    << " km, e = " << fixed(s.eccentricity, 6) << ", altitude "
    << fixed(s.perigee_altitude_m / kKm, 1) << " x " << fixed(s.apogee_altitude_m / kKm, 1)
    << " km\n"
    << "inclination   " << fixed(s.inclination_rad / kDeg, 4) << " deg"
    << (p.inclination_was_sso ? " (from \"sso\")" : "") << "\n"
    << "node (RAAN)   " << fixed(s.raan_rad / kDeg, 3) << " deg" << node_source(p) << "\n"
    << "period        " << fixed(s.keplerian_period_s, 3) << " s Keplerian ("
    << fixed(s.keplerian_period_s / 60, 2) << " min), " << fixed(s.nodal_period_s / 60, 2)
    << " min nodal\n"
    << "node drift    " << fixed(s.rates.raan_rad_s * per_day, 6) << " deg/day"
    << (s.sun_synchronous ? " (sun-synchronous)" : " (not sun-synchronous)") << "\n"
    << "perigee drift " << fixed(s.rates.arg_perigee_rad_s * per_day, 4) << " deg/day\n"
    << "beta angle    " << fixed(s.beta_rad / kDeg, 2) << " deg at the epoch\n"
    << "eclipse       " << fixed(100 * s.eclipse_fraction, 2) << " % of the first orbit ("
    << fixed(s.eclipse_fraction * s.keplerian_period_s / 60, 2) << " min)"
    << (p.flight.eclipse == EclipseModel::conical ? " in the umbra" : ", cylindrical shadow")
    << "\n";
  if (p.flight.eclipse == EclipseModel::conical)
    o << "penumbra      " << fixed(100 * s.penumbra_fraction, 3) << " % of the first orbit ("
      << fixed(s.penumbra_fraction * s.keplerian_period_s, 1) << " s, the Sun partly hidden)\n";
  if (s.largest_yaw_rad)  // docs/model.md 19
    o << "yaw steering  largest yaw " << fixed(*s.largest_yaw_rad / kDeg, 4)
      << " deg in the first orbit, at t = " << fixed(s.largest_yaw_at_s, 0)
      << " s (the nodes; near 0 at the highest latitudes): imaging, eclipse and nadir follow "
         "the ground track\n";
  o << "Moon          " << fixed(100 * s.moon_illumination, 1) << " % illuminated at the epoch\n"
    << "exclusions    " << exclusions_text(p) << "\n"
    << "attitude      " << slews_text(p) << "\n"
    << (p.spacecraft ? "spacecraft    " + spacecraft_text(*p.spacecraft) + "\n" : std::string())
    << "simulation    " << p.flight.steps() << " steps of " << p.flight.step_s << " s x "
    << p.flight.replications << (p.flight.replications == 1 ? " replication, " : " replications, ")
    << p.trackers.size() << (p.trackers.size() == 1 ? " tracker\n" : " trackers\n");
  o << "\n" << trackers_text(p);
  if (!p.devices.empty()) o << "devices\n" << devices_text(p);
  const SeparationConstraints& sep = p.constraints;
  if (sep.min_separation_rad > 0 || sep.max_separation_rad || !p.requirements.empty()) {
    o << "\nconstraints of the search\n";
    if (sep.min_separation_rad > 0 || sep.max_separation_rad)
      o << "  boresight separation " << fixed(sep.min_separation_rad / kDeg, 1) << " to "
        << fixed(sep.max_separation_rad ? *sep.max_separation_rad / kDeg : 180.0, 1)
        << " deg between every pair\n";
    for (const Requirement& q : p.requirements) {
      o << "  " << q.key() << ": ";
      if (q.term.kind == ObjectiveTerm::Kind::device)  // docs/model.md 17
        o << q.term.key() << (q.at_most() ? " at most " : " at least ")
          << (q.in_seconds() ? fixed(q.bound, 0) + " s" : fixed(q.bound, 4)) << "\n";
      else if (q.at_most())
        o << "no stretch longer than " << fixed(q.bound, 0) << " s with fewer than " << q.term.m
          << " tracker" << (q.term.m == 1 ? "" : "s") << " delivering\n";
      else
        o << (q.term.kind == ObjectiveTerm::Kind::min_t_rel ? "every tracker's T_rel"
              : q.term.kind == ObjectiveTerm::Kind::at_least
                  ? "A_" + std::to_string(q.term.m) + " (at least " + std::to_string(q.term.m) +
                        " seeing sky)"
                  : std::string("accuracy_met"))
          << " at least " << fixed(q.bound, 4) << "\n";
    }
  }
  return o.str();
}

namespace {

// A tracker's mounting and datasheet in one line: what `check` lists.
std::string tracker_line(const TrackerEntry& e) {
  const Tracker& t = e.tracker;
  double az, el;
  az_el_from_boresight(t.boresight_B, az, el);
  std::string s = "az " + fixed(az / kDeg, 2) + ", el " + fixed(el / kDeg, 2) + " deg" +
                  (e.fixed ? " (fixed)" : "") + "; Sun " + fixed(t.sun_exclusion_rad / kDeg, 1) +
                  ", Earth +" + fixed(t.earth_exclusion_rad / kDeg, 1);
  if (t.earth_dark_exclusion_rad)
    s += " (dark limb +" + fixed(*t.earth_dark_exclusion_rad / kDeg, 1) + ")";
  s += " deg";
  if (t.atmosphere_m > 0) s += " (limb raised " + fixed(t.atmosphere_m / kKm, 0) + " km)";
  s += t.moon_exclusion_rad ? ", Moon " + fixed(*t.moon_exclusion_rad / kDeg, 1) + " deg"
                            : ", no Moon test";
  if (t.max_rate_rad_s) s += "; up to " + fixed(*t.max_rate_rad_s / kDeg, 2) + " deg/s";
  if (t.reacquisition_s > 0) s += "; re-acquires in " + fixed(t.reacquisition_s, 1) + " s";
  if (t.noise)
    s += "; noise " + fixed(t.noise->cross_rad / kArcsec, 2) + " / " +
         fixed(t.noise->roll_rad / kArcsec, 2) + " arcsec (cross / roll)";
  s += e.region ? "; region " + fixed(e.region->solid_angle_deg2(), 0) + " deg^2 of sky (" +
                      fixed(100 * e.region->solid_angle_deg2() / kSphereDeg2, 1) + " %)"
                : "; anywhere";
  if (e.structure_view) {
    const double margin = *e.structure_margin_rad(t.boresight_B) / kDeg;
    const double free = free_of_structure_deg2(e);
    s += "\n           structure: aperture at [" + fixed(e.position_m->x, 3) + ", " +
         fixed(e.position_m->y, 3) + ", " + fixed(e.position_m->z, 3) + "] m, clearance cone " +
         fixed(e.clearance_rad / kDeg, 1) + " deg; the boresight " +
         (margin >= 0 ? "clears it by " + fixed(margin, 2) + " deg"
                      : "is OBSTRUCTED (" + fixed(margin, 2) + " deg): it never delivers") +
         "; free of structure " + fixed(free, 0) + " deg^2 of sky (" +
         fixed(100 * free / kSphereDeg2, 1) + " %" +
         (e.region ? ", " + fixed(100 * free / e.region->solid_angle_deg2(), 1) + " % of its region"
                   : std::string()) +
         "; traced on a 1 deg grid)";
  }
  return s;
}

}  // namespace

std::string spacecraft_text(const Spacecraft& sc) {
  std::string text = "no fixed mesh";
  if (sc.structure) {
    const auto b = sc.structure->bounds_m();
    text = std::filesystem::path(sc.mesh_path).filename().string() + ": " +
           std::to_string(sc.structure->triangle_count()) + " triangles (" +
           (sc.structure->is_closed() ? "closed" : "open") + "), " + fixed(b[1].x - b[0].x, 2) +
           " x " + fixed(b[1].y - b[0].y, 2) + " x " + fixed(b[1].z - b[0].z, 2) +
           " m in body x, y, z (mesh unit " + sc.mesh_unit + ")";
  }
  for (const SpacecraftPart& part : sc.parts)  // docs/model.md 20
    text += "; a moving part: " + std::filesystem::path(part.mesh_path).filename().string() + ", " +
            std::to_string(part.structure->triangle_count()) + " triangles";
  return text;
}

std::string trackers_text(const Problem& p) {
  std::ostringstream o;
  o << "trackers (boresight; Sun half-angle, Earth extra beyond the limb; mounting region)\n";
  for (const TrackerEntry& e : p.trackers) {
    char name[64];
    std::snprintf(name, sizeof name, "  %-8s ", e.tracker.name.c_str());
    o << name << tracker_line(e) << "\n";
  }
  return o.str();
}

json trackers_json(const Problem& p) {
  json out = json::array();
  for (const TrackerEntry& e : p.trackers) {
    const Tracker& t = e.tracker;
    json j = {{"name", t.name},
              {"fixed", e.fixed},
              {"sun_exclusion_deg", t.sun_exclusion_rad / kDeg},
              {"earth_exclusion_deg", t.earth_exclusion_rad / kDeg},
              {"atmosphere_km", t.atmosphere_m / kKm}};
    format::put_direction(j, t.boresight_B, "boresight_body");
    if (t.earth_dark_exclusion_rad)
      j["earth_dark_exclusion_deg"] = *t.earth_dark_exclusion_rad / kDeg;
    if (t.moon_exclusion_rad) j["moon_exclusion_deg"] = *t.moon_exclusion_rad / kDeg;
    if (t.max_rate_rad_s) j["max_rate_deg_s"] = *t.max_rate_rad_s / kDeg;
    if (t.reacquisition_s > 0) j["reacquisition_s"] = t.reacquisition_s;
    if (t.noise) {
      j["noise_cross_arcsec"] = t.noise->cross_rad / kArcsec;
      j["noise_roll_arcsec"] = t.noise->roll_rad / kArcsec;
    }
    if (e.structure_view) {
      j["position_m"] = {e.position_m->x, e.position_m->y, e.position_m->z};
      j["structure_clearance_cone_deg"] = e.clearance_rad / kDeg;
      j["structure_clearance_deg"] = *e.structure_margin_rad(t.boresight_B) / kDeg;
      j["free_of_structure_sky_deg2"] = free_of_structure_deg2(e);
    }
    if (e.region) {
      j["region_sky_deg2"] = e.region->solid_angle_deg2();
      j["region_sky_fraction"] = e.region->solid_angle_deg2() / kSphereDeg2;
    }
    out.push_back(j);
  }
  return out;
}

namespace {

// An error in arcsec, or "inf" (no tracker at that step: no attitude).
json arcsec_or_inf(double rad) {
  if (std::isinf(rad)) return "inf";
  return number_or_null(rad / kArcsec);
}

std::string requirement_text(const AccuracyRequirement& a) {
  std::string s =
      fixed(a.sigma_multiple, a.sigma_multiple == std::floor(a.sigma_multiple) ? 0 : 2) +
      " sigma within ";
  if (a.worst_rad) return s + fixed(*a.worst_rad / kArcsec, 2) + " arcsec in every direction";
  const Vec3 r = *a.per_axis_rad;
  return s + fixed(r.x / kArcsec, 2) + " / " + fixed(r.y / kArcsec, 2) + " / " +
         fixed(r.z / kArcsec, 2) + " arcsec about body x / y / z";
}

json accuracy_json(const Problem& p, const Evaluation::Accuracy& a) {
  json n_minus_1 = json::array();
  for (std::size_t t = 0; t < a.met_without.size(); ++t)
    n_minus_1.push_back({{"tracker", p.trackers[t].tracker.name},
                         {"met", a.met_without[t].mean},
                         {"met_se", number_or_null(a.met_without[t].se)},
                         {"drop", a.met.mean - a.met_without[t].mean}});
  json steps_with = json::array();
  std::uint64_t all = 0;
  for (std::uint64_t c : a.steps_with) all += c;
  for (std::uint64_t c : a.steps_with) steps_with.push_back(ratio(c, all));
  return {
      {"requirement", requirement_text(*p.flight.accuracy)},
      {"met", a.met.mean},
      {"met_se", number_or_null(a.met.se)},
      {"mean_worst_arcsec", number_or_null(a.mean_worst_rad / kArcsec)},
      {"p95_worst_arcsec", arcsec_or_inf(a.p95_worst_rad)},
      {"mean_axis_arcsec",
       {number_or_null(a.mean_axis_rad.x / kArcsec), number_or_null(a.mean_axis_rad.y / kArcsec),
        number_or_null(a.mean_axis_rad.z / kArcsec)}},
      {"time_with_trackers", steps_with},
      {"n_minus_1", n_minus_1}};
}

std::string accuracy_text(const Problem& p, const Evaluation::Accuracy& a) {
  std::ostringstream o;
  auto pm = [](const Estimate& e) { return fixed(e.mean, 4) + " +- " + fixed(e.se, 4); };
  auto arcsec = [](double rad) {
    return std::isinf(rad) ? std::string("inf (no tracker)") : fixed(rad / kArcsec, 2) + " arcsec";
  };
  o << "attitude knowledge (1 sigma; requirement " << requirement_text(*p.flight.accuracy) << ")\n"
    << "  accuracy_met: " << pm(a.met) << " of the time\n"
    << "  worst-direction error: mean " << arcsec(a.mean_worst_rad)
    << " (steps with a tracker), 95th percentile " << arcsec(a.p95_worst_rad) << "\n"
    << "  mean error about body x / y / z: " << fixed(a.mean_axis_rad.x / kArcsec, 2) << " / "
    << fixed(a.mean_axis_rad.y / kArcsec, 2) << " / " << fixed(a.mean_axis_rad.z / kArcsec, 2)
    << " arcsec\n";
  std::uint64_t all = 0;
  for (std::uint64_t c : a.steps_with) all += c;
  o << "  time with 0 / 1 / ... trackers delivering:";
  for (std::size_t c = 0; c < a.steps_with.size(); ++c)
    o << (c ? " / " : " ") << fixed(ratio(a.steps_with[c], all), 3);
  o << "\n  if one tracker fails (N-1): accuracy_met";
  for (std::size_t t = 0; t < a.met_without.size(); ++t)
    o << (t ? ", " : " ") << "without " << p.trackers[t].tracker.name << " "
      << fixed(a.met_without[t].mean, 4) << " (-" << fixed(a.met.mean - a.met_without[t].mean, 4)
      << ")";
  o << "\n";
  return o.str();
}

}  // namespace

namespace {

// Why a tracker is blind in each attitude mode it flew (fractions of the mode's time);
// empty when it flew none (the objective-only counts).
json mode_breakdown_json(const ModeCounts& b, bool moon, bool parts, bool stars) {
  std::uint64_t total = 0;
  for (auto s : b.steps) total += s;
  json by_mode = json::object();
  if (!total) return by_mode;
  for (AttitudeMode m : kModes) {
    const auto i = static_cast<std::size_t>(m);
    if (!b.steps[i]) continue;
    json cell = {{"time_fraction", ratio(b.steps[i], total)},
                 {"t_rel", ratio(b.sky[i], b.steps[i])},
                 {"sun_blinded", ratio(b.sun[i], b.steps[i])},
                 {"earth_blocked", ratio(b.earth[i], b.steps[i])}};
    if (moon) cell["moon_blinded"] = ratio(b.moon[i], b.steps[i]);
    if (parts) cell["structure_blinded"] = ratio(b.structure[i], b.steps[i]);  // model.md 20
    if (stars) cell["star_poor"] = ratio(b.star_poor[i], b.steps[i]);          // model.md 21
    by_mode[std::string(mode_name(m))] = cell;
  }
  return by_mode;
}

// One tracker of evaluate --json: its settings, its measures, why it is blind by mode.
json tracker_evaluation_json(const Problem& p, const Evaluation& ev, std::size_t t) {
  const bool moon = p.flight.moon.enabled;
  const auto& e = ev.trackers[t];
  const Tracker& tr = p.trackers[t].tracker;
  json jt = {
      {"name", tr.name},
      {"sun_exclusion_deg", tr.sun_exclusion_rad / kDeg},
      {"earth_exclusion_deg", tr.earth_exclusion_rad / kDeg},
      {"t_rel", e.t_rel.mean},
      {"t_rel_se", number_or_null(e.t_rel.se)},
      {"sun_blinded", e.sun_blinded.mean},
      {"sun_blinded_se", number_or_null(e.sun_blinded.se)},
      {"earth_blocked", e.earth_blocked.mean},
      {"earth_blocked_se", number_or_null(e.earth_blocked.se)},
  };
  format::put_direction(jt, tr.boresight_B, "boresight_body");
  // Both at once: what sky, Sun and Earth leave over (the Moon would blur it).
  if (!moon) jt["sun_and_earth"] = e.sun_blinded.mean + e.earth_blocked.mean - (1 - e.t_rel.mean);
  if (tr.earth_dark_exclusion_rad)
    jt["earth_dark_exclusion_deg"] = *tr.earth_dark_exclusion_rad / kDeg;
  if (tr.moon_exclusion_rad) {
    jt["moon_exclusion_deg"] = *tr.moon_exclusion_rad / kDeg;
    jt["moon_min_illumination"] = tr.moon_min_illumination;
  }
  if (moon) {
    jt["moon_blinded"] = e.moon_blinded.mean;
    jt["moon_blinded_se"] = number_or_null(e.moon_blinded.se);
  }
  if (tr.max_rate_rad_s) {  // docs/model.md 14: steps over the limit, whatever the sky
    jt["max_rate_deg_s"] = *tr.max_rate_rad_s / kDeg;
    jt["rate_limited"] = e.rate_limited.mean;
    jt["rate_limited_se"] = number_or_null(e.rate_limited.se);
  }
  if (tr.reacquisition_s > 0) jt["reacquisition_s"] = tr.reacquisition_s;
  if (const auto margin = p.trackers[t].structure_margin_rad(tr.boresight_B))
    jt["structure_clearance_deg"] = *margin / kDeg;
  const bool parts = !p.flight.parts.empty();
  if (parts) {  // docs/model.md 20: the fixed mesh or a moving part in its field
    jt["structure_blinded"] = e.structure_blinded.mean;
    jt["structure_blinded_se"] = number_or_null(e.structure_blinded.se);
  }
  if (tr.stars) {  // docs/model.md 21
    jt["min_stars"] = tr.stars->min_stars;
    jt["star_magnitude_limit"] = tr.stars->magnitude_limit;
    jt["star_poor"] = e.star_poor.mean;
    jt["star_poor_se"] = number_or_null(e.star_poor.se);
    if (e.min_stars_seen >= 0) {
      jt["mean_stars"] = e.mean_stars.mean;
      jt["mean_stars_se"] = number_or_null(e.mean_stars.se);
      jt["min_stars_seen"] = e.min_stars_seen;
    }
  }
  if (json by_mode = mode_breakdown_json(e.by_mode, moon, parts, tr.stars.has_value());
      !by_mode.empty())
    jt["by_mode"] = by_mode;
  return jt;
}

// The joint measures: A_m and its standard error for every m, and the outages.
json joint_json(const Evaluation& ev) {
  json at_least = json::array(), at_least_se = json::array(), outages = json::array();
  for (const Estimate& a : ev.at_least) {
    at_least.push_back(a.mean);
    at_least_se.push_back(number_or_null(a.se));
  }
  for (const auto& o : ev.outages)
    outages.push_back(
        {{"m", o.m}, {"count", o.count}, {"longest_s", o.longest_s}, {"mean_s", o.mean_s}});
  return {{"at_least", at_least}, {"at_least_se", at_least_se}, {"outages", outages}};
}

}  // namespace

json evaluation_json(const Problem& p, const Evaluation& ev) {
  json j;
  j["name"] = p.name;
  j["steps"] = ev.steps;
  j["replications"] = ev.replications;
  j["step_s"] = ev.step_s;
  j["trackers"] = json::array();
  for (std::size_t t = 0; t < ev.trackers.size(); ++t)
    j["trackers"].push_back(tracker_evaluation_json(p, ev, t));
  j["joint"] = joint_json(ev);
  if (ev.accuracy) j["accuracy"] = accuracy_json(p, *ev.accuracy);
  if (!ev.devices.empty()) j["devices"] = devices_evaluation_json(p, ev);
  j["objective"] = ev.objective;
  j["objective_se"] = number_or_null(ev.objective_se);
  json terms = json::object();
  for (const ObjectiveTerm& term : p.objective) terms[term.key()] = term.weight;
  j["objective_terms"] = terms;
  json values = json::object();  // each term's measure, before its weight
  for (const ObjectiveTerm& term : p.objective)
    values[term.key()] = number_or_null(objective_term_value(ev, term));
  j["objective_term_values"] = values;
  if (!p.requirements.empty()) j["requirements"] = requirements_json(p, ev);
  const std::vector<GeometryCheck> geometry = geometry_checks(p);
  if (!geometry.empty()) {
    json g = json::array();
    for (const GeometryCheck& c : geometry)
      g.push_back({{"key", c.key},
                   {"constraint", c.what},
                   {"value_deg", tidy_number(c.value_deg)},
                   {"margin_deg", tidy_number(c.margin_deg)},
                   {"met", c.margin_deg >= 0}});
    j["geometry"] = g;
  }
  j["exclusions"] = exclusions_json(p);
  j["slews"] = slews_json(p);
  json by_mode = json::object();
  for (const auto& [mode, fraction] : slew_time_by_mode(p, ev))
    by_mode[std::string(mode_name(mode))] = fraction;
  if (!by_mode.empty()) j["slews"]["time_by_mode"] = by_mode;
  return j;
}

bool requirements_met(const Problem& p, const Evaluation& ev) {
  return std::all_of(p.requirements.begin(), p.requirements.end(),
                     [&](const Requirement& q) { return q.shortfall(ev) <= 0; });
}

json requirements_json(const Problem& p, const Evaluation& ev) {
  json out = json::array();
  for (const Requirement& q : p.requirements)
    out.push_back({{"key", q.key()},
                   {q.at_most() ? "at_most" : "at_least", q.bound},
                   {"value", number_or_null(q.value(ev))},
                   {"unit", q.in_seconds() ? "s"
                            : q.term.kind == ObjectiveTerm::Kind::device &&
                                    q.term.field == DeviceField::contacts_per_orbit
                                ? "per orbit"
                                : "fraction"},
                   {"met", q.shortfall(ev) <= 0}});
  return out;
}

std::string requirements_text(const Problem& p, const Evaluation& ev) {
  std::ostringstream o;
  o << "requirements (constraints of the search)\n";
  for (const Requirement& q : p.requirements)
    o << "  " << (q.shortfall(ev) <= 0 ? "met   " : "MISSED") << "  " << q.describe(ev) << "\n";
  return o.str();
}

namespace {

// "0.9764 +- 0.0012": a mean and its standard error.
std::string pm(const Estimate& e) {
  return fixed(e.mean, 4) + " +- " + fixed(e.se, 4);
}

// The heading and a line a tracker: where it points, T_rel, why it is blind.
std::string tracker_table_text(const Problem& p, const Evaluation& ev) {
  std::ostringstream o;
  const bool moon = p.flight.moon.enabled;
  char line[256];
  o << (p.name.empty() ? "(unnamed problem)" : p.name) << "\n"
    << ev.steps << " steps of " << ev.step_s << " s x " << ev.replications
    << (ev.replications == 1 ? " replication" : " replications")
    << " (means over replications +- standard error)\n\n";
  const bool parts = !p.flight.parts.empty();  // docs/model.md 20
  std::snprintf(line, sizeof line, "%-10s %8s %8s  %-17s %-17s %-17s%s%s\n", "tracker", "az_deg",
                "el_deg", "T_rel", "Sun-blinded", "Earth-blocked",
                moon ? (parts ? " Moon-blinded     " : " Moon-blinded") : "",
                parts ? " structure" : "");
  o << line;
  for (std::size_t t = 0; t < ev.trackers.size(); ++t) {
    const Tracker& tr = p.trackers[t].tracker;
    double az, el;
    az_el_from_boresight(tr.boresight_B, az, el);
    const auto& e = ev.trackers[t];
    const std::string moon_cell = moon ? " " + pm(e.moon_blinded) : "";
    const std::string structure_cell = parts ? " " + pm(e.structure_blinded) : "";
    std::snprintf(line, sizeof line, "%-10s %8.2f %8.2f  %-17s %-17s %-17s%s%s\n", tr.name.c_str(),
                  az / kDeg, el / kDeg, pm(e.t_rel).c_str(), pm(e.sun_blinded).c_str(),
                  pm(e.earth_blocked).c_str(), moon_cell.c_str(), structure_cell.c_str());
    o << line;
  }
  o << kCausesOverlap << "\n";
  return o.str();
}

// What shapes the counts: the exclusions modelled, the structure, the slews, the delivery
// rules.
std::string flight_notes_text(const Problem& p, const Evaluation& ev) {
  std::ostringstream o;
  o << "exclusions modelled: " << exclusions_text(p) << "\n";
  for (std::size_t t = 0; t < ev.trackers.size(); ++t)  // the structure (docs/model.md 16)
    if (const auto margin = p.trackers[t].structure_margin_rad(p.trackers[t].tracker.boresight_B))
      o << p.trackers[t].tracker.name << " field of view "
        << (*margin >= 0 ? "clears the structure by " + fixed(*margin / kDeg, 2) + " deg"
                         : "is OBSTRUCTED by the structure (" + fixed(*margin / kDeg, 2) +
                               " deg): it never delivers")
        << " (clearance cone " << fixed(p.trackers[t].clearance_rad / kDeg, 1) << " deg)\n";
  o << "attitude: " << slews_text(p) << "\n";
  std::string parts;
  for (const auto& [mode, fraction] : slew_time_by_mode(p, ev))
    parts += (parts.empty() ? "" : ", ") + std::string(mode_name(mode)) + " " + fixed(fraction, 3);
  if (!parts.empty()) o << "time in slews (fraction of each mode's time): " << parts << "\n";
  for (std::size_t t = 0; t < ev.trackers.size(); ++t) {  // the star test (docs/model.md 21)
    const Tracker& tr = p.trackers[t].tracker;
    const auto& e = ev.trackers[t];
    if (!tr.stars) continue;
    o << tr.name << " needs " << tr.stars->min_stars
      << " stars of V <= " << fixed(tr.stars->magnitude_limit, 1) << " in its "
      << fixed(p.trackers[t].fov_rad / kDeg, 1) << " deg field: star-poor " << pm(e.star_poor)
      << " of the steps";
    if (e.min_stars_seen >= 0)
      o << ", " << fixed(e.mean_stars.mean, 2) << " stars on average, " << e.min_stars_seen
        << " at the least";
    o << "\n";
  }
  for (std::size_t t = 0; t < ev.trackers.size(); ++t) {  // the delivery rules (docs/model.md 14)
    const Tracker& tr = p.trackers[t].tracker;
    if (!tr.max_rate_rad_s && !(tr.reacquisition_s > 0)) continue;
    o << tr.name << " delivers only";
    if (tr.max_rate_rad_s)
      o << " at body rates up to " << fixed(*tr.max_rate_rad_s / kDeg, 2)
        << " deg/s (over it: " << pm(ev.trackers[t].rate_limited) << " of the steps)";
    if (tr.reacquisition_s > 0) {
      const std::uint64_t c = reacquisition_steps(tr, p.flight.step_s);
      o << (tr.max_rate_rad_s ? " and" : "") << " after " << fixed(tr.reacquisition_s, 1)
        << " s of re-acquisition (" << c << (c == 1 ? " step" : " steps")
        << " lost after each outage)";
    }
    o << "; T_rel counts the delivering steps\n";
  }
  return o.str();
}

// Why each tracker is blind in each attitude mode, and the time in each mode.
std::string mode_breakdown_text(const Problem& p, const Evaluation& ev) {
  std::ostringstream o;
  const bool moon = p.flight.moon.enabled;
  char line[256];
  const bool parts = !p.flight.parts.empty();
  o << "\nwhy blind, by attitude mode (fraction of the mode's time: sky / Sun / Earth"
    << (moon ? " / Moon" : "") << (parts ? " / structure" : "") << ")\n";
  std::snprintf(line, sizeof line, "%-10s", "tracker");
  o << line;
  const int width = 23 + (moon ? 8 : 0) + (parts ? 8 : 0);
  for (AttitudeMode m : kModes) {
    std::snprintf(line, sizeof line, " %-*s", width, std::string(mode_name(m)).c_str());
    o << line;
  }
  o << "\n";
  for (std::size_t t = 0; t < ev.trackers.size(); ++t) {
    const ModeCounts& b = ev.trackers[t].by_mode;
    std::snprintf(line, sizeof line, "%-10s", p.trackers[t].tracker.name.c_str());
    o << line;
    for (AttitudeMode m : kModes) {
      const auto i = static_cast<std::size_t>(m);
      std::string cell = "-";
      if (b.steps[i]) {
        cell = fixed(ratio(b.sky[i], b.steps[i]), 3) + " / " +
               fixed(ratio(b.sun[i], b.steps[i]), 3) + " / " +
               fixed(ratio(b.earth[i], b.steps[i]), 3);
        if (moon) cell += " / " + fixed(ratio(b.moon[i], b.steps[i]), 3);
        if (parts) cell += " / " + fixed(ratio(b.structure[i], b.steps[i]), 3);
      }
      std::snprintf(line, sizeof line, " %-*s", width, cell.c_str());
      o << line;
    }
    o << "\n";
  }
  if (!ev.trackers.empty()) {
    const ModeCounts& b = ev.trackers[0].by_mode;
    std::uint64_t total = 0;
    for (auto s : b.steps) total += s;
    o << "time in mode:";
    for (AttitudeMode m : kModes)
      o << " " << mode_name(m) << " " << fixed(100 * ratio(b.steps[static_cast<int>(m)], total), 1)
        << " %";
    o << "\n";
  }
  return o.str();
}

// A_m and the outages for every m.
std::string joint_text(const Evaluation& ev) {
  std::ostringstream o;
  char line[256];
  o << "\njoint (n = " << ev.trackers.size() << ")\n";
  for (std::size_t i = 0; i < ev.at_least.size(); ++i) {
    const auto& out = ev.outages[i];
    std::snprintf(line, sizeof line,
                  "  at least %zu seeing sky: %s   outages: %llu, longest %.0f s, mean %.1f s\n",
                  i + 1, pm(ev.at_least[i]).c_str(), static_cast<unsigned long long>(out.count),
                  out.longest_s, out.mean_s);
    o << line;
  }
  return o.str();
}

std::string objective_text(const Problem& p, const Evaluation& ev) {
  std::ostringstream o;
  // Each term with its sign, weight and value: "= 1 x at_least_2 (0.9764) - 50 x ...".
  o << "\nobjective " << fixed(ev.objective, 6) << " =";
  char weight[32];
  for (std::size_t i = 0; i < p.objective.size(); ++i) {
    const ObjectiveTerm& term = p.objective[i];
    std::snprintf(weight, sizeof weight, "%.6g", std::abs(term.weight));
    o << (term.weight < 0 ? (i ? " - " : " -") : (i ? " + " : " ")) << weight << " x " << term.key()
      << " (" << fixed(objective_term_value(ev, term), 4);
    if (term.kind == ObjectiveTerm::Kind::device && term.field == DeviceField::longest_gap_s)
      o << " s";
    if (term.kind == ObjectiveTerm::Kind::longest_outage)
      o << " of the window: "
        << fixed(ev.outages[static_cast<std::size_t>(term.m - 1)].longest_s, 0) << " s";
    o << ")";
  }
  o << "\n";
  return o.str();
}

}  // namespace

std::string evaluation_text(const Problem& p, const Evaluation& ev) {
  std::ostringstream o;
  o << tracker_table_text(p, ev) << flight_notes_text(p, ev) << mode_breakdown_text(p, ev)
    << joint_text(ev);
  if (ev.accuracy) o << "\n" << accuracy_text(p, *ev.accuracy);
  if (!ev.devices.empty()) o << "\ndevices\n" << devices_evaluation_text(p, ev);
  if (!p.requirements.empty()) o << "\n" << requirements_text(p, ev);
  const std::vector<GeometryCheck> geometry = geometry_checks(p);
  if (!geometry.empty()) {
    o << "\ngeometry (constraints of the search, at this placement)\n";
    for (const GeometryCheck& c : geometry) {
      char line[300];
      std::snprintf(line, sizeof line, "  %s  %s: %.2f deg %s\n",
                    c.margin_deg >= 0 ? "met     " : "VIOLATED", c.what.c_str(),
                    std::abs(c.margin_deg), c.margin_deg >= 0 ? "to spare" : "short");
      o << line;
    }
  }
  o << objective_text(p, ev);
  return o.str();
}

namespace {

// Replication 0 step by step: its states in I and its body-to-I attitudes.
void fly_records(Timeline& timeline, std::vector<OrbitRecord>* orbit,
                 std::vector<AttitudeRecord>* attitude) {
  for (std::size_t k = 0; k < timeline.steps(); ++k) {
    const TimelineStep& step = timeline.next();
    const FlightStep& s = step.flight;
    if (orbit) orbit->push_back({s.t_s, s.state_I.r_m, s.state_I.v_m_s});
    if (attitude) attitude->push_back({s.t_s, quaternion_of(step.dcm_IB)});
  }
}

std::string replay_comment(const Problem& p) {
  return "replication 0 of " + (p.name.empty() ? std::string("a problem") : p.name) +
         ", as simulated by stplace " + version() + " (seed " + std::to_string(p.flight.seed) + ")";
}

}  // namespace

std::string timeline_oem(const Problem& p, Timeline& timeline) {
  std::vector<OrbitRecord> records;
  fly_records(timeline, &records, nullptr);
  return oem_text(records, p.flight.epoch, "STPLACE_SATELLITE", replay_comment(p));
}

std::string timeline_aem(const Problem& p, Timeline& timeline) {
  std::vector<AttitudeRecord> records;
  fly_records(timeline, nullptr, &records);
  return aem_text(records, p.flight.epoch, "STPLACE_SATELLITE", replay_comment(p));
}

namespace {

// Where the timeline's cells go, one row at a time: the CSV writes each as text, the JSON
// as a value. A number comes with the printf format the timeline reports it in.
class TimelineCells {
 public:
  virtual ~TimelineCells() = default;
  virtual void number(const char* format, double x) = 0;
  virtual void flag(bool on) = 0;
  virtual void text(const std::string& s) = 0;
  virtual void end_row() = 0;
};

// A number as printf's "%.<N>f" or "%.<N>g" would write it (the formats the timeline uses),
// by std::to_chars with that precision, which is specified to give printf's digits; at
// `at`, returning the end. Other formats go through snprintf.
char* print_number(char* at, char* end, const char* format, double x) {
  if (format[0] == '%' && format[1] == '.') {
    int precision = 0;
    const char* f = format + 2;
    while (*f >= '0' && *f <= '9') precision = 10 * precision + (*f++ - '0');
    if ((f[0] == 'f' || f[0] == 'g') && f[1] == '\0') {
      const auto r = std::to_chars(
          at, end, x, f[0] == 'f' ? std::chars_format::fixed : std::chars_format::general,
          precision);
      if (r.ec == std::errc()) return r.ptr;
    }
  }
  const int n = std::snprintf(at, static_cast<std::size_t>(end - at), format, x);
  return at + std::clamp(n, 0, static_cast<int>(end - at) - 1);
}

// The value the CSV's digits of x denote (print_number's, read back: the nearest double, as
// strtod's), so that the JSON, the columns and the CSV agree.
double printed_value(const char* format, double x) {
  char buffer[64];
  char* end = print_number(buffer, buffer + sizeof buffer, format, x);
  double v = 0;
  std::from_chars(buffer, end, v);
  return v;
}

// The timeline's CSV text: cells separated by commas, a line a row, built in a buffer of a
// few hundred kB that goes to the stream in one write (a 10-day timeline at 1 s is 864 000
// rows).
class CsvCells final : public TimelineCells {
 public:
  explicit CsvCells(std::ostream& out) : out_(out) {
    buffer_.resize(kBuffer + kRow);
    at_ = buffer_.data();
  }
  ~CsvCells() override { flush(); }
  void number(const char* format, double x) override {
    separate();
    at_ = print_number(at_, buffer_.data() + buffer_.size(), format, x);
  }
  void flag(bool on) override {
    separate();
    *at_++ = on ? '1' : '0';
  }
  void text(const std::string& s) override {
    separate();
    if (static_cast<std::size_t>(buffer_.data() + buffer_.size() - at_) <= s.size()) flush();
    if (s.size() >= buffer_.size()) {
      out_ << s;
      return;
    }
    at_ = std::copy(s.begin(), s.end(), at_);
  }
  void end_row() override {
    *at_++ = '\n';
    first_ = true;
    if (at_ - buffer_.data() >= static_cast<std::ptrdiff_t>(kBuffer)) flush();
  }
  void flush() {
    out_.write(buffer_.data(), at_ - buffer_.data());
    at_ = buffer_.data();
  }

 private:
  static constexpr std::size_t kBuffer = 1 << 18, kRow = 1 << 16;  // a row fits in kRow
  void separate() {
    if (!first_) *at_++ = ',';
    first_ = false;
  }
  std::ostream& out_;
  std::vector<char> buffer_;
  char* at_ = nullptr;
  bool first_ = true;
};

// The timeline's JSON rows: each number the value the CSV's text of it denotes (the
// nearest double to the digits reported, so that the two files agree), flags 0 and 1,
// texts as strings ("inf", no knowledge, as infinity: null).
class JsonCells final : public TimelineCells {
 public:
  explicit JsonCells(json& rows) : rows_(rows) {}
  void number(const char* format, double x) override { row_.push_back(printed_value(format, x)); }
  void flag(bool on) override { row_.push_back(on ? 1.0 : 0.0); }
  void text(const std::string& s) override {
    if (s == "inf")
      row_.push_back(std::numeric_limits<double>::infinity());
    else
      row_.push_back(s);
  }
  void end_row() override {
    rows_.push_back(std::move(row_));
    row_ = json::array();
  }

 private:
  json& rows_;
  json row_ = json::array();
};

// The timeline by column (timeline_table): the same values as JsonCells'.
class ColumnCells final : public TimelineCells {
 public:
  explicit ColumnCells(TimelineTable& table) : t_(table) {}
  void number(const char* format, double x) override {
    t_.numbers[c_++].push_back(printed_value(format, x));
  }
  void flag(bool on) override { t_.numbers[c_++].push_back(on ? 1.0 : 0.0); }
  void text(const std::string& s) override {
    if (s == "inf")
      t_.numbers[c_++].push_back(std::numeric_limits<double>::infinity());
    else
      t_.texts[c_++].push_back(s);
  }
  void end_row() override { c_ = 0; }

 private:
  TimelineTable& t_;
  std::size_t c_ = 0;
};

struct TimelineLayout {
  bool moon, conical, rates, accuracy, yaw;
  explicit TimelineLayout(const SimulationSetup& f)
      : moon(f.moon.enabled),
        conical(f.eclipse == EclipseModel::conical),
        rates(f.body_rate),
        accuracy(f.accuracy.has_value()),
        yaw(f.attitude.yaw_steering) {}
};

// docs/problem-files.md, `timeline`: the columns, in order.
std::vector<std::string> timeline_columns(const Problem& p, const TimelineLayout& l) {
  std::vector<std::string> c = {"t_s",    "mode",          "eclipse",   "sun_x",
                                "sun_y",  "sun_z",         "r_x_km",    "r_y_km",
                                "r_z_km", "off_nadir_deg", "pitch_deg", "roll_deg"};
  if (l.yaw) c.push_back("yaw_deg");                                             // docs/model.md 19
  for (const PartDrive& d : p.flight.parts) c.push_back(d.name + "_angle_deg");  // 20
  if (l.conical) c.push_back("sun_fraction");
  if (l.moon) c.insert(c.end(), {"moon_x", "moon_y", "moon_z", "moon_illumination", "moon_hidden"});
  if (l.rates) c.insert(c.end(), {"rate_deg_s", "slewing"});
  for (const TrackerEntry& e : p.trackers) {
    const std::string& n = e.tracker.name;
    c.insert(c.end(), {n + "_sky", n + "_sun", n + "_earth"});
    if (l.moon) c.push_back(n + "_moon");
    if (e.tracker.max_rate_rad_s) c.push_back(n + "_rate");
    if (p.spacecraft) c.push_back(n + "_structure");  // docs/model.md 16, 20
    if (e.tracker.stars) c.push_back(n + "_stars");   // 21: the count in its field
  }
  // For checking against one's own AOCS simulation: each tracker's angles to the Sun,
  // above the Earth limb (its atmosphere included; negative inside the disc) and to the
  // Moon, and the attitude as a quaternion.
  for (const TrackerEntry& e : p.trackers) {
    c.insert(c.end(), {e.tracker.name + "_sun_deg", e.tracker.name + "_limb_deg"});
    if (l.moon) c.push_back(e.tracker.name + "_moon_deg");
  }
  c.insert(c.end(), {"q_w", "q_x", "q_y", "q_z"});
  for (const std::string& d : device_timeline_columns(p)) c.push_back(d);  // docs/model.md 17
  // docs/model.md 15: the fused knowledge of the delivering heads, 1 sigma ("inf": none).
  if (l.accuracy) c.insert(c.end(), {"worst_error_arcsec", "accuracy_met"});
  return c;
}

// One step's row, in timeline_columns' order.
void timeline_row(TimelineCells& out, const Problem& p, const TimelineLayout& l,
                  const TimelineStep& st) {
  const FlightStep& s = st.flight;
  out.number("%.3f", s.t_s);
  out.text(std::string(mode_name(s.mode)));
  out.flag(s.eclipse);
  for (double x : {s.sun_I.x, s.sun_I.y, s.sun_I.z}) out.number("%.9f", x);
  for (double x : {s.state_I.r_m.x, s.state_I.r_m.y, s.state_I.r_m.z}) out.number("%.3f", x / kKm);
  out.number("%.4f", std::acos(std::clamp(s.nadir_B.z, -1.0, 1.0)) / kDeg);  // off nadir
  out.number("%.4f", s.pitch_rad / kDeg);
  out.number("%.4f", s.roll_rad / kDeg);
  if (l.yaw) out.number("%.6f", s.yaw_rad / kDeg);
  for (double phi : s.part_angle_rad) out.number("%.4f", phi / kDeg);
  if (l.conical) out.number("%.6f", s.sun_fraction);
  if (l.moon) {  // the inertial unit vector from the satellite (parallax included)
    const Vec3 m = normalized(s.moon_I - s.state_I.r_m);
    for (double x : {m.x, m.y, m.z}) out.number("%.9f", x);
    out.number("%.4f", s.moon_illumination);
    out.flag(s.moon_hidden);
  }
  if (l.rates) {
    out.number("%.6f", norm(s.rate_B) / kDeg);
    out.flag(s.slewing);
  }
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {  // _sky: delivering (docs/model.md 14)
    const StepVerdicts::Verdict& v = st.trackers[t];
    out.flag(v.sky != 0);
    out.flag((v.cause & 1) != 0);
    out.flag((v.cause & 2) != 0);
    if (l.moon) out.flag((v.cause & 4) != 0);
    if (p.trackers[t].tracker.max_rate_rad_s) out.flag(v.over_limit);
    if (p.spacecraft) out.flag((v.cause & 16) != 0);
    if (p.trackers[t].tracker.stars) out.number("%.0f", v.stars);
  }
  for (const TimelineStep::View& v : st.views) {
    out.number("%.4f", v.sun_rad / kDeg);
    out.number("%.4f", v.limb_rad / kDeg);
    if (l.moon) out.number("%.4f", v.moon_rad / kDeg);
  }
  const Quaternion q = quaternion_of(st.dcm_IB);
  for (double x : {q.w, q.x, q.y, q.z}) out.number("%.9f", x);
  for (double x : device_timeline_values(p, st.devices)) out.number("%.6g", x);
  if (st.knowledge) {
    if (std::isinf(st.knowledge->worst_rad)) {
      out.text("inf");
      out.flag(false);
    } else {
      out.number("%.4f", st.knowledge->worst_rad / kArcsec);
      out.flag(st.knowledge->met);
    }
  }
  out.end_row();
}

// Every row of replication 0, in order.
void timeline_rows(TimelineCells& out, const Problem& p, Timeline& timeline) {
  const TimelineLayout layout(timeline.setup());
  for (std::size_t k = 0; k < timeline.steps(); ++k) timeline_row(out, p, layout, timeline.next());
}

}  // namespace

namespace {

// Per subject and cause, in the intervals' order: count, total and longest, s.
struct IntervalSummary {
  std::string subject, cause;
  std::size_t count = 0;
  double total_s = 0, longest_s = 0;
};

std::vector<IntervalSummary> summarize(const std::vector<TimelineInterval>& intervals) {
  std::vector<IntervalSummary> out;
  for (const TimelineInterval& i : intervals) {
    if (out.empty() || out.back().subject != i.subject || out.back().cause != i.cause)
      out.push_back({i.subject, i.cause});
    IntervalSummary& s = out.back();
    ++s.count;
    s.total_s += i.duration_s();
    s.longest_s = std::max(s.longest_s, i.duration_s());
  }
  return out;
}

}  // namespace

std::string intervals_csv(const Problem& p, const std::vector<TimelineInterval>& intervals) {
  std::ostringstream o;
  o << "subject,cause,start_utc,end_utc,start_s,end_s,duration_s\n";
  for (const TimelineInterval& i : intervals)
    o << plot::csv_field(i.subject) << "," << plot::csv_field(i.cause) << ","
      << format_epoch(p.flight.epoch, i.start_s) << "," << format_epoch(p.flight.epoch, i.end_s)
      << "," << json(i.start_s).dump() << "," << json(i.end_s).dump() << ","
      << json(i.duration_s()).dump() << "\n";
  return o.str();
}

json intervals_json(const Problem& p, const std::vector<TimelineInterval>& intervals) {
  json list = json::array();
  for (const TimelineInterval& i : intervals)
    list.push_back({{"subject", i.subject},
                    {"cause", i.cause},
                    {"start_utc", format_epoch(p.flight.epoch, i.start_s)},
                    {"end_utc", format_epoch(p.flight.epoch, i.end_s)},
                    {"start_s", i.start_s},
                    {"end_s", i.end_s},
                    {"duration_s", i.duration_s()}});
  json summary = json::array();
  for (const IntervalSummary& s : summarize(intervals))
    summary.push_back({{"subject", s.subject},
                       {"cause", s.cause},
                       {"count", s.count},
                       {"total_s", s.total_s},
                       {"longest_s", s.longest_s}});
  return {{"replication", 0},
          {"step_s", p.flight.step_s},
          {"duration_s", static_cast<double>(p.flight.steps()) * p.flight.step_s},
          {"intervals", list},
          {"summary", summary}};
}

std::string intervals_text(const Problem& p, const std::vector<TimelineInterval>& intervals) {
  std::ostringstream o;
  char line[300];
  const double run_s = static_cast<double>(p.flight.steps()) * p.flight.step_s;
  std::snprintf(line, sizeof line,
                "intervals of replication 0: %zu steps of %g s from %s (%.0f s)\n\n",
                p.flight.steps(), p.flight.step_s, format_epoch(p.flight.epoch, 0).c_str(), run_s);
  o << line;
  std::snprintf(line, sizeof line, "%-10s %-24s %7s %12s %8s %12s %7s\n", "subject", "cause",
                "count", "total_s", "% of run", "longest_s", "");
  o << line;
  for (const IntervalSummary& s : summarize(intervals)) {
    std::snprintf(line, sizeof line, "%-10s %-24s %7zu %12.0f %8.2f %12.0f\n", s.subject.c_str(),
                  s.cause.c_str(), s.count, s.total_s, 100 * s.total_s / run_s, s.longest_s);
    o << line;
  }
  o << "\n(causes overlap: a head blinded by the Sun and blocked by the Earth at once counts in "
       "both; an outage is any step without a measurement)\n\n";
  std::snprintf(line, sizeof line, "%-10s %-24s %-24s %-24s %10s\n", "subject", "cause", "start",
                "end", "duration_s");
  o << line;
  for (const TimelineInterval& i : intervals) {
    std::snprintf(line, sizeof line, "%-10s %-24s %-24s %-24s %10.0f\n", i.subject.c_str(),
                  i.cause.c_str(), format_epoch(p.flight.epoch, i.start_s).c_str(),
                  format_epoch(p.flight.epoch, i.end_s).c_str(), i.duration_s());
    o << line;
  }
  return o.str();
}

std::size_t timeline_column_count(const Problem& p) {
  SimulationSetup setup = p.flight;
  setup.body_rate = setup.body_rate || p.slews.has_value();
  return timeline_columns(p, TimelineLayout(setup)).size();
}

void write_timeline_csv(std::ostream& out, const Problem& p, Timeline& timeline) {
  CsvCells cells(out);
  for (const std::string& c : timeline_columns(p, TimelineLayout(timeline.setup()))) cells.text(c);
  cells.end_row();
  timeline_rows(cells, p, timeline);
}

TimelineTable timeline_table(const Problem& p, Timeline& timeline) {
  TimelineTable t;
  t.names = timeline_columns(p, TimelineLayout(timeline.setup()));
  t.numbers.resize(t.names.size());
  t.texts.resize(t.names.size());
  for (auto& c : t.numbers) c.reserve(timeline.steps());
  ColumnCells cells(t);
  timeline_rows(cells, p, timeline);
  return t;
}

json timeline_json(const Problem& p, Timeline& timeline) {
  json j;
  j["columns"] = timeline_columns(p, TimelineLayout(timeline.setup()));
  j["rows"] = json::array();
  JsonCells cells(j["rows"]);
  timeline_rows(cells, p, timeline);
  return j;
}

}  // namespace stplace
