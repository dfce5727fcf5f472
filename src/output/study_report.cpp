// The study report: one self-contained HTML file from an `optimize --json`
// result, and what `optimize` prints (JSON, text, the evaluation history).
#include "stplace/output/study_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "output/format.hpp"
#include "stplace/core/error.hpp"
#include "stplace/core/version.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/output/drawing.hpp"
#include "stplace/output/figures.hpp"
#include "stplace/output/map_report.hpp"
#include "stplace/output/plot.hpp"
#include "stplace/output/report.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/simulation/skymap.hpp"

namespace stplace {
namespace {

using nlohmann::json;

using format::fmt;

std::string esc(const std::string& s) {
  return plot::xml_escape(s);
}

constexpr const char* kReportCss =
    "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1000px;margin:24px "
    "auto;"
    "color:#222;line-height:1.4;padding:0 16px}\n"
    "h1{font-size:24px;border-bottom:3px solid #4e79a7;padding-bottom:6px}"
    "h2{font-size:19px;margin-top:34px;border-bottom:1px solid #ccc;padding-bottom:4px}\n"
    "table{border-collapse:collapse;margin:10px 0 18px 0;font-size:14px}"
    "th,td{border:1px solid #ccc;padding:4px 9px;text-align:right}"
    "th{background:#f0f3f8;text-align:left}td.l{text-align:left}td.bad{color:#b00020;font-weight:"
    "bold}\n"
    "table.kv td{text-align:left}.warn{background:#fff3cd;border:1px solid #e0c060;padding:8px}"
    "figure{margin:12px 0 26px "
    "0}figcaption{font-size:13px;color:#555}svg{max-width:100%;height:auto}"
    ".muted{color:#666;font-size:13px}\n";

// The Sun's angle above the orbit plane over every replication's window, sampled
// every 10 minutes: {min, max}, deg.
std::array<double, 2> beta_range_deg(const Problem& p) {
  double beta_min = 1e9, beta_max = -1e9;
  const Orbit orb(p.flight.elements, p.flight.constants, p.flight.j2);
  const SunEphemeris sun(p.flight.sun_model, p.flight.epoch);
  for (std::size_t r = 0; r < p.flight.replications; ++r) {
    const double t0 = p.flight.replication_start_s(r);
    for (double t = t0; t <= t0 + p.flight.duration_s; t += 600) {
      const double b = beta_angle(orb.state_I(t), sun.direction_I(p.flight.epoch.days_since_j2000 +
                                                                  t / kSecondsPerDay)) /
                       kDeg;
      beta_min = std::min(beta_min, b);
      beta_max = std::max(beta_max, b);
    }
  }
  return {beta_min, beta_max};
}

void problem_section(std::ostream& o, const Problem& p, const OrbitSummary& orbit) {
  auto row = [&](const std::string& k, const std::string& v) {
    o << "<tr><th>" << esc(k) << "</th><td>" << esc(v) << "</td></tr>\n";
  };
  const std::array<double, 2> beta = beta_range_deg(p);
  const double per_day = kSecondsPerDay / kDeg;
  o << "<h2>Problem</h2>\n<table class=\"kv\">\n";
  row("epoch", p.epoch_text + " (preset " + p.preset + ")");
  row("orbit", fmt("%.1f", orbit.perigee_altitude_m / kKm) + " x " +
                   fmt("%.1f", orbit.apogee_altitude_m / kKm) +
                   " km, a = " + fmt("%.3f", orbit.semi_major_axis_m / kKm) +
                   " km, e = " + fmt("%.5f", orbit.eccentricity));
  row("inclination, node", fmt("%.4f", orbit.inclination_rad / kDeg) + " deg, RAAN " +
                               fmt("%.3f", orbit.raan_rad / kDeg) + " deg");
  row("period", fmt("%.2f", orbit.keplerian_period_s / 60) + " min Keplerian, " +
                    fmt("%.2f", orbit.nodal_period_s / 60) + " min nodal");
  row("node drift", fmt("%.5f", orbit.rates.raan_rad_s * per_day) + " deg/day" +
                        (orbit.sun_synchronous ? " (sun-synchronous)" : " (not sun-synchronous)"));
  row("beta angle",
      fmt("%.2f", beta[0]) + " to " + fmt("%.2f", beta[1]) + " deg over the simulated windows");
  row("eclipse", fmt("%.1f", 100 * orbit.eclipse_fraction) + " % of the first orbit" +
                     (p.flight.eclipse == EclipseModel::conical
                          ? " in the umbra, " +
                                fmt("%.1f", orbit.penumbra_fraction * orbit.keplerian_period_s) +
                                " s in the penumbra"
                          : ""));
  row("exclusions modelled", exclusions_text(p));
  row("simulation",
      std::to_string(p.flight.steps()) + " steps of " + fmt("%g", p.flight.step_s) + " s x " +
          std::to_string(p.flight.replications) +
          (p.flight.replications == 1 ? " replication" : " replications") +
          (p.flight.epoch_spread_days > 0
               ? ", starts spread over " + fmt("%g", p.flight.epoch_spread_days) + " days"
               : ""));
  const AttitudeProfile& a = p.flight.attitude;
  row("attitude",
      std::string(a.imaging
                      ? "imaging when the ground's Sun elevation >= " +
                            fmt("%g", a.min_sun_elevation_rad / kDeg) + " deg, targets within " +
                            fmt("%g", a.max_off_nadir_rad / kDeg) + " deg off nadir every " +
                            fmt("%g", a.retarget_interval_s) + " s; "
                      : "no imaging; ") +
          (a.sun_pointing ? "Sun pointing otherwise; " : "nadir otherwise; ") + "nadir in eclipse");
  std::string objective;
  for (const ObjectiveTerm& t : p.objective)
    objective += (objective.empty() ? "" : " + ") + fmt("%g", t.weight) + " x " + t.key();
  row("objective (maximised)", objective);
  o << "</table>\n";
}

void tracker_table(std::ostream& o, const Problem& p) {
  o << "<table><tr><th>tracker</th><th>fixed</th><th>Sun half-angle (deg)</th><th>Earth "
       "limb + (deg), lit / dark</th><th>Moon half-angle (deg)</th>"
       "<th>atmosphere (km)</th><th>region</th></tr>\n";
  for (const TrackerEntry& e : p.trackers) {
    const Tracker& t = e.tracker;
    o << "<tr><td class=\"l\">" << esc(t.name) << "</td><td>" << (e.fixed ? "yes" : "no")
      << "</td><td>" << fmt("%.1f", t.sun_exclusion_rad / kDeg) << "</td><td>"
      << fmt("%.1f", t.earth_exclusion_rad / kDeg) << " / "
      << fmt("%.1f", t.dark_exclusion_rad() / kDeg) << "</td><td>"
      << (t.moon_exclusion_rad ? fmt("%.1f", *t.moon_exclusion_rad / kDeg) : std::string("-"))
      << "</td><td>" << fmt("%g", t.atmosphere_m / kKm) << "</td><td>"
      << (e.region ? fmt("%.0f", e.region->solid_angle_deg2()) + " deg^2 of sky (" +
                         fmt("%.1f", 100 * e.region->solid_angle_deg2() / kSphereDeg2) + " %)"
                   : "anywhere")
      << "</td></tr>\n";
  }
  o << "</table>\n";
}

// Where the Sun is in body axes: the Sun side and the cold side, each face's share of
// sunlit time per mode, and each head's and radiator's mounting against it.
void sun_section(std::ostream& o, const SunSides& s) {
  if (!s.sun.all.sunlit_steps) return;
  const int sun = s.sun.side_sun_face(), cold = s.sun.cold_face();
  o << "<h2>The Sun in body axes</h2>\n<p><b>Sun side: " << face_name(sun) << "</b>, "
    << fmt("%.0f", 100 * s.sun.all.lit_fraction(sun))
    << " % of sunlit time; <b>cold side: " << face_name(cold) << "</b>, "
    << fmt("%.0f", 100 * s.sun.all.lit_fraction(cold)) << " % (of the side faces; the zenith face "
    << face_name(s.sun.earth_face() ^ 1) << " sees the Sun "
    << fmt("%.0f", 100 * s.sun.all.lit_fraction(s.sun.earth_face() ^ 1)) << " %). Over "
    << s.sun.replications << " replications, " << s.sun.all.sunlit_steps
    << " sunlit steps.</p>\n<table><tr><th>mode</th>";
  for (int f = 0; f < kFaces; ++f) o << "<th>" << face_name(f) << " (%)</th>";
  o << "<th>mean Sun direction (body)</th></tr>\n";
  const auto row = [&](const std::string& label, const SunTally& t) {
    o << "<tr><td>" << esc(label) << "</td>";
    for (int f = 0; f < kFaces; ++f) o << "<td>" << fmt("%.0f", 100 * t.lit_fraction(f)) << "</td>";
    const Vec3 m = t.mean_B();
    o << "<td>" << fmt("[%.3f, ", m.x) << fmt("%.3f, ", m.y) << fmt("%.3f]", m.z) << "</td></tr>\n";
  };
  row("all", s.sun.all);
  for (std::size_t m = 0; m < s.sun.by_mode.size(); ++m)
    if (s.sun.by_mode[m].sunlit_steps)
      row(std::string(mode_name(static_cast<AttitudeMode>(m))), s.sun.by_mode[m]);
  o << "</table>\n<table><tr><th>mounting</th><th>direction</th><th>Sun above its horizon "
       "(% of sunlit time)</th><th>mirrored to the other side (%)</th><th></th></tr>\n";
  for (const MountingSun& m : s.mountings) {
    double az = 0, el = 0;
    az_el_from_boresight(m.direction_B, az, el);
    o << "<tr><td>" << esc(m.name) << "</td><td>" << (m.region ? "region centre" : "axis")
      << fmt(" az %.1f", az / kDeg) << fmt(", el %.1f deg", el / kDeg) << "</td><td>"
      << fmt("%.0f", 100 * m.sun_above_fraction) << "</td><td>"
      << fmt("%.0f", 100 * m.mirrored_sun_above_fraction) << "</td><td>"
      << (m.on_sun_side ? "<b>on the Sun side</b>" : "") << "</td></tr>\n";
  }
  o << "</table>\n";
}

void placement_table(std::ostream& o, const json& result) {
  // Results.
  o << "<h2>Result</h2>\n";
  for (const json& w : result.value("warnings", json::array()))
    o << "<p class=\"warn\">" << esc(w.get<std::string>()) << "</p>\n";
  // The Moon's column whenever evaluate prints it (the Moon modelled).
  const bool moon = !result["trackers"].empty() && result["trackers"][0].contains("moon_blinded");
  const bool parts =  // docs/model.md 20: the moving parts in the field
      !result["trackers"].empty() && result["trackers"][0].contains("structure_blinded");
  o << "<table><tr><th>tracker</th><th>az (deg)</th><th>el "
       "(deg)</th><th>T_rel</th><th>Sun-blinded</th>"
       "<th>Earth-blocked</th>"
    << (moon ? "<th>Moon-blinded</th>" : "") << (parts ? "<th>structure in the field</th>" : "")
    << "<th>T_rel, validation</th></tr>\n";
  const json& val = result["validation"];
  for (std::size_t t = 0; t < result["trackers"].size(); ++t) {
    const json& tr = result["trackers"][t];
    auto pm = [](const json& v, const json& se) {
      return fmt("%.4f", v.get<double>()) +
             (se.is_number() ? " &plusmn; " + fmt("%.4f", se.get<double>()) : "");
    };
    o << "<tr><td class=\"l\">" << esc(tr["name"].get<std::string>())
      << (tr.value("fixed", false) ? " (fixed)" : "") << "</td><td>"
      << fmt("%.2f", tr["az_deg"].get<double>()) << "</td><td>"
      << fmt("%.2f", tr["el_deg"].get<double>()) << "</td><td>" << pm(tr["t_rel"], tr["t_rel_se"])
      << "</td><td>" << pm(tr["sun_blinded"], tr["sun_blinded_se"]) << "</td><td>"
      << pm(tr["earth_blocked"], tr["earth_blocked_se"]) << "</td>"
      << (moon ? "<td>" + pm(tr["moon_blinded"], tr["moon_blinded_se"]) + "</td>" : "")
      << (parts ? "<td>" + pm(tr["structure_blinded"], tr["structure_blinded_se"]) + "</td>" : "")
      << "<td>" << pm(val["trackers"][t]["t_rel"], val["trackers"][t]["t_rel_se"])
      << "</td></tr>\n";
  }
  o << "</table>\n<p class=\"muted\">" << kCausesOverlap << "</p>\n";
}

void joint_table(std::ostream& o, const json& result) {
  o << "<table><tr><th>m</th><th>A_m: at least m see "
       "sky</th><th>validation</th><th>outages</th>"
       "<th>longest (s)</th><th>mean (s)</th></tr>\n";
  const json& joint = result["joint"];
  const json& val = result["validation"];
  for (std::size_t m = 0; m < joint["at_least"].size(); ++m) {
    const json& out = joint["outages"][m];
    o << "<tr><td>" << m + 1 << "</td><td>" << fmt("%.4f", joint["at_least"][m].get<double>())
      << "</td><td>" << fmt("%.4f", val["joint"]["at_least"][m].get<double>()) << "</td><td>"
      << out["count"].get<long long>() << "</td><td>" << fmt("%.0f", out["longest_s"].get<double>())
      << "</td><td>" << fmt("%.1f", out["mean_s"].get<double>()) << "</td></tr>\n";
  }
  o << "</table>\n";
}

// The devices (docs/model.md 17): each one's measures in-sample and on fresh streams, and
// for each free one the map of its first field with the placement marked.
void device_section(std::ostream& o, const StudyReportData& data, const json& result) {
  const Problem& p = data.problem;
  if (!result.contains("devices") || result["devices"].empty()) return;
  o << "<h2>Devices</h2>\n<table><tr><th>device</th><th>type</th><th>az (deg)</th><th>el "
       "(deg)</th><th>nearest tracker (deg)</th><th>measure</th><th>in-sample</th>"
       "<th>validation</th></tr>\n";
  const json& fresh = result["validation"].value("devices", json::array());
  for (std::size_t d = 0; d < result["devices"].size(); ++d) {
    const json& dev = result["devices"][d];
    const json fresh_dev = d < fresh.size() ? fresh[d] : json::object();
    std::vector<std::string> fields;
    for (const char* f : {"sun_free", "earth_view_factor", "linked", "contacts_per_orbit",
                          "longest_gap_s", "power_factor"})
      if (dev.contains(f)) fields.push_back(f);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string& f = fields[i];
      auto cell = [&](const json& from) {
        if (!from.contains(f) || !from[f].is_number()) return std::string("-");
        const bool seconds = f == "longest_gap_s";
        std::string v = fmt(seconds ? "%.0f s" : "%.4f", from[f].get<double>());
        if (from.contains(f + "_se") && from[f + "_se"].is_number())
          v += " &plusmn; " + fmt("%.4f", from[f + "_se"].get<double>());
        return v;
      };
      o << "<tr>";
      if (i == 0) {
        const auto rows = std::to_string(fields.size());
        o << "<td class=\"l\" rowspan=\"" << rows << "\">" << esc(dev["name"].get<std::string>())
          << (dev.value("fixed", false) ? " (fixed)" : "") << "</td><td class=\"l\" rowspan=\""
          << rows << "\">" << esc(dev["type"].get<std::string>()) << "</td><td rowspan=\"" << rows
          << "\">" << fmt("%.2f", dev["az_deg"].get<double>()) << "</td><td rowspan=\"" << rows
          << "\">" << fmt("%.2f", dev["el_deg"].get<double>()) << "</td><td rowspan=\"" << rows
          << "\">" << fmt("%.1f", dev.value("nearest_tracker_deg", 0.0)) << "</td>";
      }
      o << "<td class=\"l\">" << esc(f) << "</td><td>" << cell(dev) << "</td><td>"
        << cell(fresh_dev) << "</td></tr>\n";
    }
  }
  o << "</table>\n";
  for (const auto& [d, map] : data.device_maps) {
    const Device& dev = p.devices[d].device;
    const DeviceField field = device_fields(dev.type)[0];
    o << "<figure>"
      << device_map_svg(p, map, d, field, default_map_levels(std::string(device_field_name(field))))
      << "<figcaption>" << esc(std::string(device_field_name(field))) << " of " << esc(dev.name)
      << " over every mounting direction (5 deg grid, the study's own random streams); the "
         "ring marks where the search put it.</figcaption></figure>\n";
  }
}

// The requirements found unreachable before the search and dropped from it.
void dropped_section(std::ostream& o, const json& result) {
  const json dropped = result.value("requirements_dropped", json::array());
  if (dropped.empty()) return;
  o << "<p class=\"warn\">Dropped before the search: no placement can meet these, even with "
       "each head or device at its own best direction in its region (a bound from a grid). "
       "The search went on without them.</p>\n<table><tr><th>requirement</th><th>bound</th>"
       "<th>best alone</th><th>at the result (fresh streams)</th></tr>\n";
  for (const json& d : dropped)
    o << "<tr><td class=\"l\">" << esc(d["key"].get<std::string>()) << "</td><td>"
      << fmt("%.4g", d["bound"].get<double>()) << "</td><td>"
      << fmt("%.4g", d["best_alone"].get<double>()) << "</td><td class=\"bad\">"
      << fmt("%.4g", d["value"].get<double>()) << (d["met"].get<bool>() ? " met" : " MISSED")
      << "</td></tr>\n";
  o << "</table>\n";
}

void search_summary(std::ostream& o, const json& result) {
  auto row = [&](const std::string& k, const std::string& v) {
    o << "<tr><th>" << esc(k) << "</th><td>" << esc(v) << "</td></tr>\n";
  };
  const json& val = result["validation"];
  o << "<table class=\"kv\">\n";
  row("objective", fmt("%.6f", result["objective"].get<double>()) +
                       (result["objective_se"].is_number()
                            ? " \u00b1 " + fmt("%.6f", result["objective_se"].get<double>())
                            : "") +
                       " in-sample; " + fmt("%.6f", val["objective"].get<double>()) +
                       " on fresh random streams");
  row("search", result.value("method", std::string()) + ": " +
                    std::to_string(result.value("evaluations", 0)) + " evaluations, " +
                    fmt("%.1f", result.value("wall_s", 0.0)) + " s, NLopt " +
                    result.value("result_code", std::string()) +
                    (result.value("interrupted", false) ? ", INTERRUPTED" : ""));
  o << "</table>\n";
  if (result.contains("constraints") && !result["constraints"].empty()) {
    o << "<table><tr><th>constraint</th><th>value at the best placement (deg, &le; 0 "
         "holds)</th></tr>\n";
    for (const json& c : result["constraints"])
      o << "<tr><td class=\"l\">" << esc(c["name"].get<std::string>()) << "</td><td>"
        << fmt("%.3f", c["value_deg"].get<double>()) << "</td></tr>\n";
    o << "</table>\n";
  }
  if (result.contains("requirements")) {  // each with its value in-sample and on fresh streams
    // With optimize --requirement-costs: what each cost, the objective of the same search
    // with it relaxed less the study's.
    std::map<std::string, double> costs;
    for (const json& c : result.value("requirement_costs", json::array()))
      costs[c["key"].get<std::string>()] = c["cost"].get<double>();
    o << "<table><tr><th>requirement</th><th>bound</th><th>in-sample</th><th>fresh "
         "streams</th>"
      << (costs.empty() ? "" : "<th>cost to the objective</th>") << "</tr>\n";
    const json& fresh = result["validation"].value("requirements", json::array());
    for (std::size_t i = 0; i < result["requirements"].size(); ++i) {
      const json& q = result["requirements"][i];
      const bool seconds = q.value("unit", std::string()) == "s";
      auto cell = [&](const json& r) {
        if (!r.is_object() || !r["value"].is_number()) return std::string("<td>-</td>");
        const std::string v = seconds ? fmt("%.0f s", r["value"].get<double>())
                                      : fmt("%.4f", r["value"].get<double>());
        return std::string(r.value("met", false) ? "<td>" : "<td class=\"bad\">") + v +
               (r.value("met", false) ? " met" : " MISSED") + "</td>";
      };
      const double bound =
          q.contains("at_most") ? q["at_most"].get<double>() : q.value("at_least", 0.0);
      o << "<tr><td class=\"l\">" << esc(q.value("key", std::string())) << "</td><td>"
        << (q.contains("at_most") ? "&le; " : "&ge; ")
        << (seconds ? fmt("%.0f s", bound) : fmt("%.4f", bound)) << "</td>" << cell(q)
        << cell(i < fresh.size() ? fresh[i] : json());
      if (!costs.empty()) {
        const auto c = costs.find(q.value("key", std::string()));
        o << "<td>" << (c == costs.end() ? std::string("-") : fmt("%+.6f", c->second)) << "</td>";
      }
      o << "</tr>\n";
    }
    o << "</table>\n";
    if (costs.empty())
      o << "<p class=\"muted\">What each requirement costs the objective: optimize "
           "--requirement-costs (one more search each, with that requirement relaxed).</p>\n";
  }
  dropped_section(o, result);
}

// Whether the study's best placement meets every constraint and requirement: some
// evaluation was feasible, and the requirements are met at the reported placement.
bool study_feasible(const json& result) {
  const json trace = result.value("trace", json::array());
  return std::any_of(trace.begin(), trace.end(), [](const json& v) { return v.is_number(); }) &&
         result.value("requirements_met", true);
}

void sky_map_section(std::ostream& o, const StudyReportData& data, bool feasible) {
  const Problem& p = data.problem;
  // Figures.
  o << "<h2>Sky maps</h2>\n<p class=\"muted\">Each map is the T_rel a tracker of these exclusion "
       "angles would have at "
       "every body direction (3 deg grid, the study's own random streams). White outline: the "
       "allowed region; dashed "
       "red: its holes; red ring: the chosen boresight. Contours at 0.5, 0.8, 0.9 and 0.95.</p>\n";
  std::vector<std::string> drawn;  // exclusion angles and region already shown in a T_rel map
  for (const auto& [t, map] : data.tracker_maps) {
    const Tracker& tr = p.trackers[t].tracker;
    std::string signature = fmt("%.9g", tr.sun_exclusion_rad) +
                            fmt(" %.9g", tr.earth_exclusion_rad) + fmt(" %.9g", tr.atmosphere_m);
    if (const auto& region = p.trackers[t].region)
      for (const PolygonWithHoles& poly : region->polygons()) {
        for (const AzElPoint& v : poly.outer) signature += fmt(" %.9g", v[0]) + fmt(",%.9g", v[1]);
        for (const Ring& hole : poly.holes)
          for (const AzElPoint& v : hole) signature += fmt(" h%.9g", v[0]) + fmt(",%.9g", v[1]);
      }
    // With a mesh each aperture sees the structure differently: a map of its own.
    if (const auto& q = p.trackers[t].position_m; q && p.trackers[t].structure_view)
      signature += fmt(" p%.9g", q->x) + fmt(",%.9g", q->y) + fmt(",%.9g", q->z) +
                   fmt(" c%.9g", p.trackers[t].clearance_rad);
    const bool new_map = std::find(drawn.begin(), drawn.end(), signature) == drawn.end();
    if (new_map) drawn.push_back(signature);
    std::string sharing;
    for (std::size_t u = t + 1; u < p.trackers.size(); ++u)
      if (!p.trackers[u].fixed && !p.trackers[u].structure_view &&
          p.trackers[u].tracker.sun_exclusion_rad == tr.sun_exclusion_rad &&
          p.trackers[u].tracker.earth_exclusion_rad == tr.earth_exclusion_rad)
        sharing += ", " + p.trackers[u].tracker.name;
    if (new_map)
      o << "<figure>" << sky_map_svg(p, map, t, "t_rel", {0.5, 0.8, 0.9, 0.95})
        << "<figcaption>T_rel over the body sphere for the exclusion angles of " << esc(tr.name)
        << esc(sharing.empty()
                   ? std::string()
                   : " (the same for the later heads with the same angles" + sharing + ")")
        << ".</figcaption></figure>\n";
    if (!map.gain.empty())
      o << "<figure>" << sky_map_svg(p, map, t, "gain", {})
        << "<figcaption>Gain map: how much A_2 (time with at least two trackers seeing sky) would "
           "rise with "
        << esc(p.trackers[t].tracker.name)
        << " at each direction, the other trackers where they are. "
        << (feasible ? "Its chosen boresight should sit on a bright spot inside its region."
                     : "The search found no placement meeting every constraint and "
                       "requirement, so the ring marks the least-bad placement it found and "
                       "need not sit on a bright spot.")
        << "</figcaption></figure>\n";
  }
}

void timeline_and_outages(std::ostream& o, const StudyReportData& data, const json& result) {
  const Problem& p = data.problem;
  o << "<h2>Timeline</h2>\n<figure>" << timeline_strip_svg(p, data.strip)
    << "<figcaption>The first three orbits of replication 0: the attitude mode, the shadow, and "
       "for each tracker "
       "whether it sees sky, and if not why.</figcaption></figure>\n";
  if (!data.view.empty()) {  // docs/view.md: the page in a frame of its own
    o << "<h2>3-D view</h2>\n<p class=\"muted\">The first orbit of replication 0 in body axes "
         "(the same page as <code>stplace view</code>): drag to turn, play, or pick a step on "
         "the strip; each head's field of view is coloured by its state.</p>\n"
      << "<iframe title=\"3-D view\" sandbox=\"allow-scripts\" "
         "style=\"width:100%;height:640px;border:1px solid #ccc\" srcdoc=\""
      << esc(data.view) << "\"></iframe>\n";
  }
  if (data.sky) {  // docs/model.md 21
    o << "<h2>Stars in the field</h2>\n<figure>" << sky_chart_svg(*data.sky)
      << "<figcaption>Where each head looks on the sky over the first orbit of replication 0, "
         "against the catalogue's stars to the limit: an open circle marks a step with fewer "
         "than its min_stars stars in the field (it delivers nothing there). Fields far from "
         "the galactic plane are the sparse ones.</figcaption></figure>\n";
  }
  if (result.contains("trace")) {
    std::vector<double> trace;
    for (const json& v : result["trace"]) trace.push_back(v.is_number() ? v.get<double>() : NAN);
    o << "<h2>Convergence</h2>\n";
    // A chart of nothing would read as a rendering fault: say what happened instead.
    if (std::none_of(trace.begin(), trace.end(), [](double v) { return std::isfinite(v); }))
      o << "<p class=\"warn\">No feasible placement in " << trace.size()
        << " evaluations: every one broke a constraint (a region, a separation, the structure) "
           "or a requirement, so there is no best feasible objective to plot. The tables above "
           "say which and by how much.</p>\n";
    else
      o << "<figure>" << convergence_svg(trace) << "</figure>\n";
  }
  o << "<h2>Outages</h2>\n<figure>" << outage_histogram_svg(data.outages, p.flight.step_s)
    << "<figcaption>Durations of the outages with fewer than one (m = 1) and fewer than two (m = "
       "2) trackers seeing "
       "sky, over every replication.</figcaption></figure>\n";
}

// docs/model.md 15: the knowledge over time, its distribution, and the N-1 table.
void accuracy_section(std::ostream& o, const StudyReportData& data, const json& result) {
  const Problem& p = data.problem;
  if (!p.flight.accuracy || !result.contains("accuracy")) return;
  const json& a = result["accuracy"];
  o << "<h2>Attitude knowledge</h2>\n<p>Requirement: " << esc(a.value("requirement", "")) << ". "
    << "Met " << fmt("%.4f", a["met"].get<double>()) << " of the time; worst-direction error "
    << "(1 sigma) mean " << fmt("%.2f", a["mean_worst_arcsec"].get<double>()) << " arcsec, 95th "
    << "percentile "
    << (a["p95_worst_arcsec"].is_number() ? fmt("%.2f", a["p95_worst_arcsec"].get<double>())
                                          : std::string("infinite (no tracker)"))
    << " arcsec.</p>\n<figure>" << knowledge_timeline_svg(p, data.knowledge_first)
    << "<figcaption>The first three orbits of replication 0.</figcaption></figure>\n<figure>"
    << knowledge_histogram_svg(data.knowledge) << "</figure>\n";
  o << "<table>\n<tr><th>if this tracker fails</th><th>accuracy_met</th><th>drop</th></tr>\n";
  for (const json& n : a["n_minus_1"])
    o << "<tr><td>" << esc(n["tracker"].get<std::string>()) << "</td><td>"
      << fmt("%.4f", n["met"].get<double>()) << "</td><td>" << fmt("%.4f", n["drop"].get<double>())
      << "</td></tr>\n";
  o << "</table>\n";
}

}  // namespace

std::string study_report_html(const json& result, const StudyReportData& data) {
  const Problem& p = data.problem;
  const OrbitSummary& orbit = data.orbit;
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>stplace study: "
    << esc(p.name) << "</title>\n<style>\n"
    << kReportCss << "</style></head><body>\n";
  o << "<h1>Star-tracker placement study: " << esc(p.name.empty() ? "(unnamed)" : p.name)
    << "</h1>\n";
  if (!p.description.empty()) o << "<p>" << esc(p.description) << "</p>\n";
  problem_section(o, p, orbit);
  tracker_table(o, p);
  sun_section(o, data.sun);
  placement_table(o, result);
  joint_table(o, result);
  device_section(o, data, result);
  search_summary(o, result);
  sky_map_section(o, data, study_feasible(result));
  if (p.spacecraft) {  // the structure in the way (docs/model.md 16), the heads as placed
    o << "<h2>The spacecraft</h2>\n<p class=\"muted\">The mesh with each head's field of view "
         "and the cone that must clear the structure, at the best placement; the sky maps "
         "hatch the directions the structure obstructs.</p>\n<figure>"
      << spacecraft_svg(p, data.suns) << "</figure>\n";
  }
  timeline_and_outages(o, data, result);
  accuracy_section(o, data, result);
  o << "<p class=\"muted\">stplace " << esc(version()) << "; input SHA-256 "
    << esc(result.value("provenance", json::object()).value("input_sha256", std::string("-")))
    << ".</p>\n";
  o << "</body></html>\n";
  return o.str();
}

nlohmann::json study_json(const StudyResult& st) {
  using nlohmann::json;
  json j = evaluation_json(st.best_problem, st.best);
  j["evaluations"] = st.search.evaluations;
  j["algorithm"] = st.best_problem.optimizer.algorithm;
  j["method"] = st.search.method;
  j["result_code"] = st.search.result_code;
  j["interrupted"] = st.search.interrupted;
  if (!st.best_problem.requirements.empty()) {
    j["requirements_met"] = requirements_met(st.best_problem, st.best);
    j["validation_requirements_met"] = requirements_met(st.best_problem, st.validation);
  }
  j["wall_s"] = st.wall_s;
  json v = evaluation_json(st.best_problem, st.validation);
  v["seed"] = st.validation_seed;
  v.erase("name");
  j["validation"] = v;
  json constraints = json::array();
  for (std::size_t i = 0; i < st.constraint_names.size(); ++i)
    constraints.push_back(
        {{"name", st.constraint_names[i]}, {"value_deg", st.constraint_values_deg[i]}});
  j["constraints"] = constraints;
  j["warnings"] = st.warnings;
  json x = json::object();
  for (std::size_t i = 0; i < st.variable_names.size(); ++i)
    x[st.variable_names[i]] = st.search.best_x[i];
  j["best_x"] = x;
  json trace = json::array();
  for (double b : st.search.best_so_far)
    trace.push_back(std::isfinite(b) ? json(b) : json(nullptr));
  j["trace"] = trace;
  j["problem"] = resolved_json(st.best_problem);
  for (std::size_t t = 0; t < st.best_problem.trackers.size(); ++t)
    j["trackers"][t]["fixed"] = st.best_problem.trackers[t].fixed;
  return j;
}

std::string study_text(const StudyResult& st) {
  std::ostringstream o;
  o << evaluation_text(st.best_problem, st.best);
  char line[256];
  std::snprintf(
      line, sizeof line,
      "\nvalidation on fresh random streams: objective %.6f +- %.6f (in-sample %.6f +- %.6f)\n",
      st.validation.objective, st.validation.objective_se, st.best.objective, st.best.objective_se);
  o << line;
  for (const Requirement& q : st.best_problem.requirements)
    o << "  " << (q.shortfall(st.validation) <= 0 ? "met   " : "MISSED") << "  "
      << q.describe(st.validation) << "\n";
  for (std::size_t t = 0; t < st.validation.trackers.size(); ++t) {
    std::snprintf(line, sizeof line, "  %-10s T_rel %.4f +- %.4f\n",
                  st.best_problem.trackers[t].tracker.name.c_str(),
                  st.validation.trackers[t].t_rel.mean, st.validation.trackers[t].t_rel.se);
    o << line;
  }
  o << "\nsearch: " << st.search.method << "\n  " << st.search.evaluations << " evaluations in "
    << std::fixed;
  o.precision(1);
  o << st.wall_s << " s, last NLopt result " << st.search.result_code
    << (st.search.interrupted ? ", INTERRUPTED" : "") << "\n";
  if (!st.constraint_names.empty()) {
    o << "constraints at the best placement (<= 0 holds; deg):\n";
    for (std::size_t i = 0; i < st.constraint_names.size(); ++i) {
      std::snprintf(line, sizeof line, "  %-34s %9.3f\n", st.constraint_names[i].c_str(),
                    st.constraint_values_deg[i]);
      o << line;
    }
  }
  for (const std::string& w : st.warnings) o << "warning: " << w << "\n";
  return o.str();
}

void write_history_csv(std::ostream& out, const StudyResult& st) {
  out << "evaluation,run";
  for (const std::string& name : st.variable_names) out << "," << name;
  out << ",objective,feasible,max_violation_deg,best_feasible_objective\n";
  char buffer[64];
  for (std::size_t i = 0; i < st.search.history.size(); ++i) {
    const EvaluationRecord& e = st.search.history[i];
    out << i + 1 << "," << e.run;
    for (double v : e.x) {
      std::snprintf(buffer, sizeof buffer, ",%.10g", v);
      out << buffer;
    }
    std::snprintf(buffer, sizeof buffer, ",%.10g,%d,%.6g", e.objective,
                  e.max_violation <= 0 ? 1 : 0, e.max_violation);
    out << buffer;
    const double best = st.search.best_so_far[i];
    if (std::isnan(best))
      out << ",";
    else {
      std::snprintf(buffer, sizeof buffer, ",%.10g", best);
      out << buffer;
    }
    out << "\n";
  }
}

}  // namespace stplace
