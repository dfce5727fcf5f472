#include "stplace/output/figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include <span>
#include "output/format.hpp"
#include "stplace/core/error.hpp"
#include "stplace/core/version.hpp"
#include "stplace/model/kernels/delivery.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/output/plot.hpp"
#include "stplace/output/report.hpp"
#include "stplace/simulation/simulation.hpp"
#include "stplace/simulation/timeline.hpp"

namespace stplace {
namespace {

using nlohmann::json;

constexpr const char* kSky = "#59a14f";
constexpr const char* kSun = "#f28e2b";
constexpr const char* kEarth = "#4e79a7";
constexpr const char* kBoth = "#b07aa1";
constexpr const char* kMoon = "#e15759";
constexpr const char* kSlewing = "#76b7b2";
// The devices' rows (docs/model.md 17): the Sun on a radiator, a relay link.
constexpr const char* kRadiatorSun = "#ff9da7";
constexpr const char* kLinked = "#6b4c9a";
// Clear, but over the rate limit or re-acquiring: a colour of its own (it shared the
// radiator's pink, issue 35).
constexpr const char* kNoMeasurement = "#17becf";
// The structure in the field of view (the fixed mesh, a moving part; docs/model.md 16, 20).
constexpr const char* kStructure = "#bcbd22";
// Too few catalogue stars in the field (docs/model.md 21).
constexpr const char* kStarPoor = "#1a1a6e";

const char* cause_colour(std::uint8_t sky, std::uint8_t cause) {
  return state_colour(tracker_state(sky != 0, cause));
}

using format::fmt;

}  // namespace

int tracker_state(bool sky, unsigned cause) {
  if (sky) return 0;
  if (cause & 16) return 4;                        // the structure: no sky gets past it
  if (cause == 32 || cause == (32 | 8)) return 5;  // a clear sky, too few stars
  switch (cause) {
    case 1:
      return 1;
    case 2:
      return 2;
    case 4:
      return 3;
    case 8:
      return 6;
    default:
      return 7;
  }
}

const char* state_colour(int state) {
  static const char* const colours[kTrackerStates] = {kSky,       kSun,      kEarth,         kMoon,
                                                      kStructure, kStarPoor, kNoMeasurement, kBoth};
  return colours[state];
}

const char* state_name(int state) {
  static const char* const names[kTrackerStates] = {
      "sky", "sun", "earth", "moon", "structure", "stars", "no measurement", "several"};
  return names[state];
}

std::string mode_colour(AttitudeMode m) {
  switch (m) {
    case AttitudeMode::imaging:
      return "#9c755f";
    case AttitudeMode::sun_pointing:
      return "#edc948";
    case AttitudeMode::eclipse:
      return "#2f2f2f";
    case AttitudeMode::nadir:
      return "#bab0ac";
  }
  return "#bab0ac";
}

namespace {

// What every map over body directions says around its data: the subtitle (what is mapped,
// the problem's name where the line has room for it, about 110 characters, and the run),
// the axes, the contour levels, the azimuth seam.
void frame_body_map(plot::HeatMap& h, const Problem& problem, const std::string& what,
                    std::size_t steps, std::size_t replications, const std::vector<double>& az,
                    const std::vector<double>& levels) {
  const std::string run = std::to_string(steps) + " steps x " + std::to_string(replications) +
                          (replications == 1 ? " replication, " : " replications, ") +
                          fmt("%g", az.size() > 1 ? az[1] - az[0] : 0) + " deg grid";
  h.subtitle = what + "; " +
               (!problem.name.empty() && what.size() + problem.name.size() + run.size() < 106
                    ? problem.name + "; "
                    : std::string()) +
               run;
  h.x_label = "azimuth (deg, from +X_B towards +Y_B)";
  h.y_label = "elevation (deg, towards the zenith -Z_B)";
  h.levels = levels;
  h.x_wrap = 360;
}

// A region's outline (white) and its holes (dashed red) over a map.
void add_region(plot::HeatMap& h, const std::optional<Region>& region) {
  if (!region) return;
  for (const PolygonWithHoles& p : region->polygons()) {
    plot::Polygon outer;
    for (const AzElPoint& v : p.outer) outer.ring.push_back({v[0], v[1]});
    outer.stroke = "#ffffff";
    h.polygons.push_back(outer);
    for (const Ring& hole : p.holes) {
      plot::Polygon ph;
      for (const AzElPoint& v : hole) ph.ring.push_back({v[0], v[1]});
      ph.stroke = "#ff2d55";
      ph.dashed = true;
      h.polygons.push_back(ph);
    }
  }
}

// Every tracker and device where the problem mounts it, the mapped one highlighted
// (tracker index `tracker`, or device index `device`; out of range: none).
void add_markers(plot::HeatMap& h, const Problem& problem, std::size_t tracker,
                 std::size_t device) {
  const auto mark = [&](Vec3 axis, const std::string& name, bool highlighted) {
    double az, el;
    az_el_from_boresight(axis, az, el);
    h.markers.push_back({{az / kDeg, el / kDeg}, name, highlighted});
  };
  for (std::size_t t = 0; t < problem.trackers.size(); ++t)
    mark(problem.trackers[t].tracker.boresight_B, problem.trackers[t].tracker.name, t == tracker);
  for (std::size_t d = 0; d < problem.devices.size(); ++d)
    mark(problem.devices[d].device.axis_B, problem.devices[d].device.name, d == device);
}

}  // namespace

std::string sky_map_svg(const Problem& problem, const SkyMap& map, std::size_t tracker,
                        const std::string& what, const std::vector<double>& levels) {
  plot::HeatMap h;
  h.x = map.az_deg;
  h.y = map.el_deg;
  const Tracker& tr = problem.trackers[tracker].tracker;
  // The title names the tracker; its exclusion angles open the subtitle, which a long
  // problem name would otherwise push past the figure's edge.
  const std::string who = tr.name;
  std::string angles = "Sun " + fmt("%.0f", tr.sun_exclusion_rad / kDeg) + " deg, Earth limb + " +
                       fmt("%.0f", tr.earth_exclusion_rad / kDeg);
  if (tr.earth_dark_exclusion_rad)
    angles += fmt(" lit / %.0f dark", *tr.earth_dark_exclusion_rad / kDeg);
  angles += " deg";
  if (tr.moon_exclusion_rad) angles += fmt(", Moon %.0f deg", *tr.moon_exclusion_rad / kDeg);
  if (what == "moon") {
    h.values = map.moon_blinded;
    h.value_label = "fraction of time Moon-blinded";
    h.title = "Moon-blinded fraction over body directions, " + who;
    double top = 0;
    for (double v : map.moon_blinded) top = std::max(top, v);
    h.vmax = top > 0 ? top : 1;
  } else if (what == "stars" && tr.stars) {  // docs/model.md 21
    h.values = map.stars;
    h.value_label = "fraction of time with at least " + std::to_string(tr.stars->min_stars) +
                    " stars of V <= " + fmt("%.1f", tr.stars->magnitude_limit);
    h.title = "Star-rich fraction over body directions, " + who;
  } else if (what == "sun") {
    h.values = map.sun_blinded;
    h.value_label = "fraction of time Sun-blinded";
    h.title = "Sun-blinded fraction over body directions, " + who;
  } else if (what == "earth") {
    h.values = map.earth_blocked;
    h.value_label = "fraction of time Earth-blocked";
    h.title = "Earth-blocked fraction over body directions, " + who;
  } else if (what == "gain") {
    h.values = map.gain;
    h.value_label =
        "gain of " + map.gain_term + " (others alone: " + fmt("%.4f", map.gain_baseline) + ")";
    h.title =
        "Where should " + tr.name + " go? Gain of " + map.gain_term + " with the others fixed";
    double top = 0;
    for (double v : map.gain) top = std::max(top, v);
    h.vmax = top > 0 ? top : 1;
  } else {
    h.values = map.t_rel;
    h.value_label = tr.stars ? "T_rel (fraction of time seeing sky with enough stars)"
                             : "T_rel (fraction of time seeing sky)";
    h.title = "T_rel over body directions, " + who;
  }
  frame_body_map(h, problem, angles, map.steps, map.replications, map.az_deg, levels);
  add_region(h, problem.trackers[tracker].region);
  add_markers(h, problem, tracker, problem.devices.size());
  // The directions this tracker's clearance cone finds obstructed by the structure.
  const TrackerEntry& entry = problem.trackers[tracker];
  if (!map.obstructed.empty()) {  // apply_structure marked them
    h.masked = map.obstructed;
    const std::size_t count =
        static_cast<std::size_t>(std::count(h.masked.begin(), h.masked.end(), 1)) +
        static_cast<std::size_t>(std::count(h.masked.begin(), h.masked.end(), 2));
    if (!entry.part_views.empty())
      h.partial_label =
          "a moving part in the cone at some drive angles only (the map counts the sky alone)";
    h.mask_label = "obstructed by the structure for " + tr.name + " (aperture at " +
                   fmt("[%.2f, ", entry.position_m->x) + fmt("%.2f, ", entry.position_m->y) +
                   fmt("%.2f] m", entry.position_m->z) +
                   fmt(", %.0f deg clearance cone)", entry.clearance_rad / kDeg);
    if (count == 0) h.mask_label = "no direction of this map is obstructed by the structure";
  }
  return plot::heat_map_svg(h);
}

std::string device_map_svg(const Problem& problem, const DeviceSkyMap& map, std::size_t device,
                           DeviceField field, const std::vector<double>& levels) {
  const DeviceEntry& e = problem.devices.at(device);
  const Device& d = e.device;
  plot::HeatMap h;
  h.x = map.az_deg;
  h.y = map.el_deg;
  h.values = map.layer(field);
  std::string settings;
  switch (field) {
    case DeviceField::sun_free:
      h.value_label = "fraction of time Sun-free";
      h.title = "Where is " + d.name + " out of the Sun? Sun-free fraction over its normal";
      break;
    case DeviceField::earth_view_factor: {
      h.value_label = "mean view factor to the Earth (Howell, plate to sphere)";
      h.title = "How much Earth does " + d.name + " see? Mean Earth view factor over its normal";
      double top = 0;
      for (double v : h.values) top = std::max(top, v);
      h.vmax = top > 0 ? top : 1;
      break;
    }
    case DeviceField::linked: {
      h.value_label = "fraction of time linked to a relay";
      h.title = "Where should " + d.name + " point? Fraction of time linked to a relay";
      double top = 0;  // links are a minority of the time: the scale to the best direction
      for (double v : h.values) top = std::max(top, v);
      h.vmax = top > 0 ? top : 1;
      break;
    }
    case DeviceField::contacts_per_orbit:
    case DeviceField::longest_gap_s: {
      const bool gap = field == DeviceField::longest_gap_s;
      h.value_label = gap ? "longest time without a link (s, max over replications)"
                          : "linked runs per Keplerian period";
      h.title =
          (gap ? "Longest gap without a relay link, " : "Relay contacts per orbit, ") + d.name;
      double top = 0;
      for (double v : h.values) top = std::max(top, v);
      h.vmax = top > 0 ? top : 1;
      break;
    }
    case DeviceField::power_factor:
      h.value_label = "mean power factor max(0, n . S), 0 in eclipse";
      h.title = "Where should " + d.name + " face? Mean power factor over its normal";
      break;
  }
  if (d.type == DeviceType::relay_antenna) {
    settings = "relays at";
    for (double lon : e.relay_longitudes_rad) settings += fmt(" %.1f", lon / kDeg);
    settings += fmt(" deg E, cone %.0f deg", d.cone_half_angle_rad / kDeg);
  } else if (d.type == DeviceType::radiator) {
    settings = "radiator: Sun-free in eclipse or with the Sun beyond " +
               fmt("%.0f", 90 + d.sun_margin_rad / kDeg) + " deg of the normal";
  } else {
    settings = "solar panel";
  }
  frame_body_map(h, problem, settings, map.steps, map.replications, map.az_deg, levels);
  add_region(h, e.region);
  add_markers(h, problem, problem.trackers.size(), device);
  if (!map.obstructed.empty()) {  // apply_device_structure marked them
    h.masked = map.obstructed;
    const bool any = std::any_of(h.masked.begin(), h.masked.end(), [](char c) { return c != 0; });
    if (!problem.flight.parts.empty())
      h.partial_label = "the ray meets a moving part at some drive angles only";
    h.mask_label = any ? "the ray from " + d.name + " (at " + fmt("[%.2f, ", e.position_m->x) +
                             fmt("%.2f, ", e.position_m->y) + fmt("%.2f] m)", e.position_m->z) +
                             " along this axis meets the structure" +
                             (problem.flight.parts.empty() ? "" : " at every drive angle")
                       : "no direction of this map meets the structure from " + d.name;
  }
  return plot::heat_map_svg(h);
}

// The strip's legend: the modes, the slews, the trackers' verdicts and the devices' states
// the problem can show.
std::vector<plot::LegendEntry> timeline_legend(const Problem& problem, bool slews, bool delivery) {
  plot::Timeline t;
  t.legend = {{"imaging", mode_colour(AttitudeMode::imaging)},
              {"Sun pointing", mode_colour(AttitudeMode::sun_pointing)},
              {"eclipse (nadir)", mode_colour(AttitudeMode::eclipse)},
              {"nadir", mode_colour(AttitudeMode::nadir)}};
  if (slews) t.legend.push_back({"slewing", kSlewing});
  t.legend.insert(t.legend.end(),
                  {{"sees sky", kSky}, {"Sun-blinded", kSun}, {"Earth-blocked", kEarth}});
  if (problem.flight.moon.enabled) t.legend.push_back({"Moon-blinded", kMoon});
  if (delivery) t.legend.push_back({"no measurement (rate limit, re-acquisition)", kNoMeasurement});
  if (problem.spacecraft) t.legend.push_back({"structure in the field", kStructure});
  if (std::any_of(problem.trackers.begin(), problem.trackers.end(),
                  [](const TrackerEntry& e) { return e.tracker.stars.has_value(); }))
    t.legend.push_back({"too few stars in the field", kStarPoor});
  t.legend.push_back({"several", kBoth});
  const auto has = [&](DeviceType type) {
    return std::any_of(problem.devices.begin(), problem.devices.end(),
                       [&](const DeviceEntry& e) { return e.device.type == type; });
  };
  if (has(DeviceType::radiator)) t.legend.push_back({"Sun on a radiator", kRadiatorSun});
  if (has(DeviceType::relay_antenna)) t.legend.push_back({"relay linked", kLinked});
  return t.legend;
}

std::string timeline_strip_svg(const Problem& problem, std::span<const TimelineStep> steps) {
  const FlightSetup& f = problem.flight;
  const std::size_t K = steps.size();
  plot::Timeline t;
  t.title = std::string(problem.devices.empty() ? "Attitude mode and sky visibility"
                                                : "Attitude mode, sky visibility and devices") +
            ", first " + fmt("%.0f", static_cast<double>(K) * f.step_s / 60) +
            " min of replication 0";
  t.t_min = 0;
  t.t_max = static_cast<double>(K) * f.step_s / 60.0;
  // With slews, a row of their own between the eclipse and the trackers.
  const bool slews = f.attitude.slew.has_value();
  const std::size_t first_tracker = slews ? 3 : 2;
  std::vector<plot::TimelineRow> rows(first_tracker + problem.trackers.size());
  rows[0].label = "attitude mode";
  rows[1].label = "eclipse";
  if (slews) rows[2].label = "slewing";
  for (std::size_t i = 0; i < problem.trackers.size(); ++i)
    rows[first_tracker + i].label = problem.trackers[i].tracker.name;
  // A row for each radiator (the Sun on it) and relay antenna (linked), under the trackers.
  std::vector<std::size_t> strip_devices;
  for (std::size_t d = 0; d < problem.devices.size(); ++d)
    if (problem.devices[d].device.type != DeviceType::solar_panel) {
      strip_devices.push_back(d);
      plot::TimelineRow row;
      row.label = problem.devices[d].device.name;
      rows.push_back(row);
    }
  const std::size_t first_device = first_tracker + problem.trackers.size();
  bool delivery = false;
  for (const TrackerEntry& e : problem.trackers)
    delivery = delivery || e.tracker.max_rate_rad_s || e.tracker.reacquisition_s > 0;
  // Merge consecutive steps of the same colour into one segment per row.
  std::vector<std::string> current(rows.size());
  std::vector<double> since(rows.size(), 0);
  auto extend = [&](std::size_t row, const std::string& colour, double t_min) {
    if (colour == current[row]) return;
    if (!current[row].empty()) rows[row].segments.push_back({since[row], t_min, current[row]});
    current[row] = colour;
    since[row] = t_min;
  };
  for (std::size_t k = 0; k < K; ++k) {
    const TimelineStep& step = steps[k];
    const FlightStep& s = step.flight;
    const std::vector<StepVerdicts::Verdict>& v = step.trackers;
    const double t_min = static_cast<double>(k) * f.step_s / 60.0;
    extend(0, mode_colour(s.mode), t_min);
    extend(1, s.eclipse ? "#2f2f2f" : "", t_min);
    if (slews) extend(2, s.slewing ? kSlewing : "", t_min);
    for (std::size_t i = 0; i < v.size(); ++i)
      extend(first_tracker + i, cause_colour(v[i].sky, v[i].cause), t_min);
    for (std::size_t i = 0; i < strip_devices.size(); ++i) {
      const Device& d = problem.devices[strip_devices[i]].device;
      const bool good = step.devices[strip_devices[i]].good;
      extend(first_device + i,
             d.type == DeviceType::radiator ? (good ? "" : kRadiatorSun) : (good ? kLinked : ""),
             t_min);
    }
  }
  for (std::size_t row = 0; row < rows.size(); ++row)
    if (!current[row].empty()) rows[row].segments.push_back({since[row], t.t_max, current[row]});
  t.rows = rows;
  t.legend = timeline_legend(problem, slews, delivery);
  return plot::timeline_svg(t);
}

std::string convergence_svg(const std::vector<double>& best) {
  plot::LineChart c;
  c.title = "Search convergence: best feasible objective";
  c.x_label = "objective evaluations (log scale)";
  c.log_x = true;
  c.y_label = "best feasible objective";
  plot::Series s;
  s.label = "best so far";
  for (std::size_t i = 0; i < best.size(); ++i) s.points.push_back({double(i + 1), best[i]});
  c.series.push_back(s);
  return plot::line_chart_svg(c);
}

std::string outage_histogram_svg(const std::vector<std::vector<double>>& by_m, double step_s) {
  plot::Histogram h;
  h.title = "Outages: runs of steps with fewer than m trackers seeing sky (all replications)";
  h.x_label = "outage duration (s)";
  h.y_label = "number of outages";
  double longest = 0;
  for (const auto& d : by_m)
    for (double v : d) longest = std::max(longest, v);
  // Durations are whole numbers of steps: bins of whole steps, centred on them.
  const double w = step_s * std::max(1.0, std::ceil(longest / step_s / 24.0));
  const int bins = std::max(1, static_cast<int>(std::ceil((longest - 0.5 * step_s) / w)));
  for (int i = 0; i <= bins; ++i) h.edges.push_back(0.5 * step_s + i * w);
  const char* colours[] = {"#e15759", "#4e79a7", "#59a14f", "#b07aa1"};
  for (std::size_t m = 0; m < by_m.size(); ++m) {
    plot::Series s;
    s.label = "m = " + std::to_string(m + 1) + " (" + std::to_string(by_m[m].size()) + " outages)";
    s.color = colours[m % 4];
    std::vector<double> counts(static_cast<std::size_t>(bins), 0);
    for (double v : by_m[m]) {
      std::size_t i = 0;
      while (i + 1 < static_cast<std::size_t>(bins) && v >= h.edges[i + 1]) ++i;
      counts[i] += 1;
    }
    for (int i = 0; i < bins; ++i)
      s.points.push_back(
          {h.edges[static_cast<std::size_t>(i)], counts[static_cast<std::size_t>(i)]});
    h.bars.push_back(s);
  }
  return plot::histogram_svg(h);
}

std::string knowledge_timeline_svg(const Problem& problem, const std::vector<double>& e) {
  const SimulationSetup& f = problem.flight;
  plot::LineChart c;
  c.title = "Attitude knowledge: worst-direction error, 1 sigma (replication 0; gaps: no tracker)";
  c.x_label = "time from the start (min)";
  c.y_label = "error (arcsec, 1 sigma)";
  plot::Series s;
  s.label = "worst direction";
  for (std::size_t k = 0; k < e.size(); ++k)
    s.points.push_back({static_cast<double>(k) * f.step_s / 60.0, e[k]});
  c.series.push_back(s);
  if (f.accuracy->worst_rad) {
    plot::Series r;
    r.color = "#e15759";
    const double limit = *f.accuracy->worst_rad / kArcsec / f.accuracy->sigma_multiple;
    // The requirement is stated at k sigma; the axis is 1 sigma, so the line is drawn at the
    // requirement divided by k, and the label says so.
    r.label = "requirement " + fmt("%g", *f.accuracy->worst_rad / kArcsec) + " arcsec (" +
              fmt("%g", f.accuracy->sigma_multiple) + " sigma) = " + fmt("%.3g", limit) +
              " arcsec at 1 sigma";
    r.points = {{0.0, limit}, {static_cast<double>(e.size()) * f.step_s / 60.0, limit}};
    c.series.push_back(r);
  }
  return plot::line_chart_svg(c);
}

std::string knowledge_histogram_svg(const std::vector<std::vector<double>>& per) {
  std::vector<double> all;
  std::size_t none = 0;
  for (const auto& v : per)
    for (double x : v) {
      if (std::isinf(x))
        ++none;
      else
        all.push_back(x);
    }
  plot::Histogram h;
  h.title = "Attitude knowledge: worst-direction error over every step of every replication";
  if (none)
    h.title +=
        " (" +
        fmt("%.2f", 100.0 * static_cast<double>(none) / static_cast<double>(none + all.size())) +
        " % without a tracker, not shown)";
  h.x_label = "worst-direction error (arcsec, 1 sigma)";
  h.y_label = "steps";
  const double top = all.empty() ? 1.0 : *std::max_element(all.begin(), all.end());
  const int bins = 30;
  for (int i = 0; i <= bins; ++i) h.edges.push_back(top * 1.0001 * i / bins);
  plot::Series s;
  s.label = "steps";
  std::vector<double> counts(bins, 0);
  for (double x : all)
    counts[static_cast<std::size_t>(
        std::min(bins - 1, static_cast<int>(x / (top * 1.0001) * bins)))] += 1;
  for (int i = 0; i < bins; ++i)
    s.points.push_back({h.edges[static_cast<std::size_t>(i)], counts[static_cast<std::size_t>(i)]});
  h.bars.push_back(s);
  return plot::histogram_svg(h);
}

}  // namespace stplace
