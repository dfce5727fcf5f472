#include "stplace/figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>

#include <nlohmann/json.hpp>

#include "stplace/error.hpp"
#include "stplace/plot.hpp"
#include "stplace/report.hpp"
#include "stplace/simulation.hpp"
#include "stplace/version.hpp"

namespace stplace {
namespace {

using nlohmann::json;

constexpr const char* kSky = "#59a14f";
constexpr const char* kSun = "#f28e2b";
constexpr const char* kEarth = "#4e79a7";
constexpr const char* kBoth = "#b07aa1";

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

std::string fmt(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

std::string esc(const std::string& s) {
  return plot::xml_escape(s);
}

}  // namespace

std::string sky_map_svg(const Problem& problem, const SkyMap& map, std::size_t tracker,
                        const std::string& what, const std::vector<double>& levels) {
  plot::HeatMap h;
  h.x = map.az_deg;
  h.y = map.el_deg;
  const Tracker& tr = problem.trackers[tracker].tracker;
  const std::string who = tr.name + " (Sun " + fmt("%.0f", tr.sun_half_angle_rad / kDeg) +
                          " deg, Earth limb + " + fmt("%.0f", tr.earth_extra_rad / kDeg) + " deg)";
  if (what == "sun") {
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
    h.value_label = "T_rel (fraction of time seeing sky)";
    h.title = "T_rel over body directions, " + who;
  }
  h.subtitle = (problem.name.empty() ? std::string("") : problem.name + "; ") +
               std::to_string(map.steps) + " steps x " + std::to_string(map.replications) +
               (map.replications == 1 ? " replication, " : " replications, ") +
               fmt("%g", map.az_deg.size() > 1 ? map.az_deg[1] - map.az_deg[0] : 0) + " deg grid";
  h.x_label = "azimuth (deg, from +X_B towards +Y_B)";
  h.y_label = "elevation (deg, towards the zenith -Z_B)";
  h.levels = levels;
  h.x_wrap = 360;
  if (const auto& region = problem.trackers[tracker].region) {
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
  for (std::size_t t = 0; t < problem.trackers.size(); ++t) {
    double az, el;
    az_el_from_boresight(problem.trackers[t].tracker.boresight_B, az, el);
    h.markers.push_back({{az / kDeg, el / kDeg}, problem.trackers[t].tracker.name, t == tracker});
  }
  return plot::heat_map_svg(h);
}

std::string timeline_strip_svg(const Problem& problem, double duration_s) {
  const FlightSetup& f = problem.flight;
  const std::size_t K =
      std::min(f.steps(), static_cast<std::size_t>(std::ceil(duration_s / f.step_s)));
  plot::Timeline t;
  t.title = "Attitude mode and sky visibility, first " +
            fmt("%.0f", static_cast<double>(K) * f.step_s / 60) + " min of replication 0";
  t.t_min = 0;
  t.t_max = static_cast<double>(K) * f.step_s / 60.0;
  std::vector<plot::TimelineRow> rows(2 + problem.trackers.size());
  rows[0].label = "attitude mode";
  rows[1].label = "eclipse";
  for (std::size_t i = 0; i < problem.trackers.size(); ++i)
    rows[2 + i].label = problem.trackers[i].tracker.name;
  Flight flight(f, 0);
  AttitudeHistory one = allocate_history(1);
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
    const FlightStep s = flight.next();
    record_step(one, 0, s, f);
    const double t_min = static_cast<double>(k) * f.step_s / 60.0;
    extend(0, mode_colour(s.mode), t_min);
    extend(1, s.eclipse ? "#2f2f2f" : "", t_min);
    for (std::size_t i = 0; i < problem.trackers.size(); ++i) {
      std::uint8_t sky = 0, cause = 0;
      evaluate_tracker(one, problem.trackers[i].tracker, f.constants.earth_radius_m, &sky, &cause);
      extend(2 + i, sky ? kSky : cause == 1 ? kSun : cause == 2 ? kEarth : kBoth, t_min);
    }
  }
  for (std::size_t row = 0; row < rows.size(); ++row)
    if (!current[row].empty()) rows[row].segments.push_back({since[row], t.t_max, current[row]});
  t.rows = rows;
  t.legend = {{"imaging", mode_colour(AttitudeMode::imaging)},
              {"Sun pointing", mode_colour(AttitudeMode::sun_pointing)},
              {"eclipse (nadir)", mode_colour(AttitudeMode::eclipse)},
              {"nadir", mode_colour(AttitudeMode::nadir)},
              {"sees sky", kSky},
              {"Sun-blinded", kSun},
              {"Earth-blocked", kEarth},
              {"both", kBoth}};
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

std::vector<std::vector<double>> outage_durations(const Problem& problem, int max_m, int threads) {
  const FlightSetup& f = problem.flight;
  const std::vector<Tracker> trackers = problem.tracker_list();
  const std::size_t R = f.replications, n = trackers.size();
  const std::size_t M = std::min<std::size_t>(static_cast<std::size_t>(max_m), n);
  std::vector<std::vector<std::vector<double>>> per(R, std::vector<std::vector<double>>(M));
  const PlacementTests tests(trackers, f.constants.earth_radius_m);
  parallel_for(R, threads, [&](std::size_t r, std::size_t) {
    // Streamed tile by tile; a run open at a tile's end goes on into the next.
    std::vector<std::uint8_t> c_k(kTileSteps);
    std::vector<TrackerCounts> unused(n);
    std::vector<std::size_t> run(M, 0);
    auto close = [&](std::size_t m) {
      if (run[m - 1]) per[r][m - 1].push_back(static_cast<double>(run[m - 1]) * f.step_s);
      run[m - 1] = 0;
    };
    fly_in_tiles(f, r, kTileSteps, [&](const AttitudeHistory& tile) {
      evaluate_trackers(tile, 0, tile.steps, tests, c_k.data(), unused.data(), true);
      for (std::size_t k = 0; k < tile.steps; ++k)
        for (std::size_t m = 1; m <= M; ++m) {
          if (c_k[k] < m)
            ++run[m - 1];
          else
            close(m);
        }
    });
    for (std::size_t m = 1; m <= M; ++m) close(m);  // runs cut by the window's end count
  });
  std::vector<std::vector<double>> out(M);
  for (std::size_t r = 0; r < R; ++r)
    for (std::size_t m = 0; m < M; ++m)
      out[m].insert(out[m].end(), per[r][m].begin(), per[r][m].end());
  return out;
}

std::string study_report_html(const json& result, int threads) {
  if (!result.contains("problem") || !result.contains("trackers"))
    throw InputError("", "not an `optimize --json` result (no \"problem\" or \"trackers\")");
  const Problem p = load_problem(result["problem"]);
  const OrbitSummary orbit = summarize_orbit(p.flight);
  std::ostringstream o;
  auto row = [&](const std::string& k, const std::string& v) {
    o << "<tr><th>" << esc(k) << "</th><td>" << esc(v) << "</td></tr>\n";
  };
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>stplace study: "
    << esc(p.name)
    << "</title>\n<style>\n"
       "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1000px;margin:24px "
       "auto;"
       "color:#222;line-height:1.4;padding:0 16px}\n"
       "h1{font-size:24px;border-bottom:3px solid #4e79a7;padding-bottom:6px}"
       "h2{font-size:19px;margin-top:34px;border-bottom:1px solid #ccc;padding-bottom:4px}\n"
       "table{border-collapse:collapse;margin:10px 0 18px 0;font-size:14px}"
       "th,td{border:1px solid #ccc;padding:4px 9px;text-align:right}"
       "th{background:#f0f3f8;text-align:left}td.l{text-align:left}\n"
       "table.kv td{text-align:left}.warn{background:#fff3cd;border:1px solid #e0c060;padding:8px}"
       "figure{margin:12px 0 26px "
       "0}figcaption{font-size:13px;color:#555}svg{max-width:100%;height:auto}"
       ".muted{color:#666;font-size:13px}\n</style></head><body>\n";
  o << "<h1>Star-tracker placement study: " << esc(p.name.empty() ? "(unnamed)" : p.name)
    << "</h1>\n";
  if (!p.description.empty()) o << "<p>" << esc(p.description) << "</p>\n";

  // Problem summary.
  const double per_day = kSecondsPerDay / kDeg;
  // Beta range over every replication's window, sampled every 10 minutes.
  double beta_min = 1e9, beta_max = -1e9;
  {
    const Orbit orb(p.flight.elements, p.flight.constants, p.flight.j2);
    const SunEphemeris sun(p.flight.sun_model, p.flight.epoch);
    for (std::size_t r = 0; r < p.flight.replications; ++r) {
      const double t0 = p.flight.replication_start_s(r);
      for (double t = t0; t <= t0 + p.flight.duration_s; t += 600) {
        const double b =
            beta_angle(orb.state_I(t),
                       sun.direction_I(p.flight.epoch.days_since_j2000 + t / kSecondsPerDay)) /
            kDeg;
        beta_min = std::min(beta_min, b);
        beta_max = std::max(beta_max, b);
      }
    }
  }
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
      fmt("%.2f", beta_min) + " to " + fmt("%.2f", beta_max) + " deg over the simulated windows");
  row("eclipse", fmt("%.1f", 100 * orbit.eclipse_fraction) + " % of the first orbit");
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
  o << "</table>\n<table><tr><th>tracker</th><th>fixed</th><th>Sun half-angle (deg)</th><th>Earth "
       "limb + (deg)</th>"
       "<th>atmosphere (km)</th><th>region</th></tr>\n";
  for (const TrackerEntry& e : p.trackers)
    o << "<tr><td class=\"l\">" << esc(e.tracker.name) << "</td><td>" << (e.fixed ? "yes" : "no")
      << "</td><td>" << fmt("%.1f", e.tracker.sun_half_angle_rad / kDeg) << "</td><td>"
      << fmt("%.1f", e.tracker.earth_extra_rad / kDeg) << "</td><td>"
      << fmt("%g", e.tracker.atmosphere_m / kKm) << "</td><td>"
      << (e.region ? fmt("%.0f", e.region->area_deg2()) + " deg^2" : "anywhere") << "</td></tr>\n";
  o << "</table>\n";

  // Results.
  o << "<h2>Result</h2>\n";
  for (const json& w : result.value("warnings", json::array()))
    o << "<p class=\"warn\">" << esc(w.get<std::string>()) << "</p>\n";
  o << "<table><tr><th>tracker</th><th>az (deg)</th><th>el "
       "(deg)</th><th>T_rel</th><th>Sun-blinded</th>"
       "<th>Earth-blocked</th><th>T_rel, validation</th></tr>\n";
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
      << pm(tr["earth_blocked"], tr["earth_blocked_se"]) << "</td><td>"
      << pm(val["trackers"][t]["t_rel"], val["trackers"][t]["t_rel_se"]) << "</td></tr>\n";
  }
  o << "</table>\n<table><tr><th>m</th><th>A_m: at least m see "
       "sky</th><th>validation</th><th>outages</th>"
       "<th>longest (s)</th><th>mean (s)</th></tr>\n";
  const json& joint = result["joint"];
  for (std::size_t m = 0; m < joint["at_least"].size(); ++m) {
    const json& out = joint["outages"][m];
    o << "<tr><td>" << m + 1 << "</td><td>" << fmt("%.4f", joint["at_least"][m].get<double>())
      << "</td><td>" << fmt("%.4f", val["joint"]["at_least"][m].get<double>()) << "</td><td>"
      << out["count"].get<long long>() << "</td><td>" << fmt("%.0f", out["longest_s"].get<double>())
      << "</td><td>" << fmt("%.1f", out["mean_s"].get<double>()) << "</td></tr>\n";
  }
  o << "</table>\n<table class=\"kv\">\n";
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

  // Figures.
  o << "<h2>Sky maps</h2>\n<p class=\"muted\">Each map is the T_rel a tracker of these exclusion "
       "angles would have at "
       "every body direction (3 deg grid, the study's own random streams). White outline: the "
       "allowed region; dashed "
       "red: its holes; red ring: the chosen boresight. Contours at 0.5, 0.8, 0.9 and 0.95.</p>\n";
  std::vector<std::string> drawn;  // exclusion angles and region already shown in a T_rel map
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    if (p.trackers[t].fixed) continue;
    const Tracker& tr = p.trackers[t].tracker;
    std::string signature = fmt("%.9g", tr.sun_half_angle_rad) + fmt(" %.9g", tr.earth_extra_rad) +
                            fmt(" %.9g", tr.atmosphere_m);
    if (const auto& region = p.trackers[t].region)
      for (const PolygonWithHoles& poly : region->polygons()) {
        for (const AzElPoint& v : poly.outer) signature += fmt(" %.9g", v[0]) + fmt(",%.9g", v[1]);
        for (const Ring& hole : poly.holes)
          for (const AzElPoint& v : hole) signature += fmt(" h%.9g", v[0]) + fmt(",%.9g", v[1]);
      }
    const bool new_map = std::find(drawn.begin(), drawn.end(), signature) == drawn.end();
    if (new_map) drawn.push_back(signature);
    std::string sharing;
    for (std::size_t u = t + 1; u < p.trackers.size(); ++u)
      if (!p.trackers[u].fixed &&
          p.trackers[u].tracker.sun_half_angle_rad == tr.sun_half_angle_rad &&
          p.trackers[u].tracker.earth_extra_rad == tr.earth_extra_rad)
        sharing += ", " + p.trackers[u].tracker.name;
    SkyMapRequest q;
    q.tracker = t;
    q.grid_deg = 3;
    if (p.trackers.size() >= 2) q.gain_term = ObjectiveTerm{ObjectiveTerm::Kind::at_least, 2, 1.0};
    const SkyMap map = compute_sky_map(p, q, threads);
    if (new_map)
      o << "<figure>" << sky_map_svg(p, map, t, "t_rel", {0.5, 0.8, 0.9, 0.95})
        << "<figcaption>T_rel over the body sphere for the exclusion angles of " << esc(tr.name)
        << esc(sharing.empty()
                   ? std::string()
                   : " (the same for the later heads with the same angles" + sharing + ")")
        << ".</figcaption></figure>\n";
    if (q.gain_term)
      o << "<figure>" << sky_map_svg(p, map, t, "gain", {})
        << "<figcaption>Gain map: how much A_2 (time with at least two trackers seeing sky) would "
           "rise with "
        << esc(p.trackers[t].tracker.name)
        << " at each direction, the other trackers where they are. Its "
           "chosen boresight should sit on a bright spot inside its "
           "region.</figcaption></figure>\n";
  }
  o << "<h2>Timeline</h2>\n<figure>" << timeline_strip_svg(p, 3 * orbit.keplerian_period_s)
    << "<figcaption>The first three orbits of replication 0: the attitude mode, the shadow, and "
       "for each tracker "
       "whether it sees sky, and if not why.</figcaption></figure>\n";
  if (result.contains("trace")) {
    std::vector<double> trace;
    for (const json& v : result["trace"]) trace.push_back(v.is_number() ? v.get<double>() : NAN);
    o << "<h2>Convergence</h2>\n<figure>" << convergence_svg(trace) << "</figure>\n";
  }
  o << "<h2>Outages</h2>\n<figure>"
    << outage_histogram_svg(outage_durations(p, 2, threads), p.flight.step_s)
    << "<figcaption>Durations of the outages with fewer than one (m = 1) and fewer than two (m = "
       "2) trackers seeing "
       "sky, over every replication.</figcaption></figure>\n";
  o << "<p class=\"muted\">stplace " << esc(version()) << "; input SHA-256 "
    << esc(result.value("provenance", json::object()).value("input_sha256", std::string("-")))
    << ".</p>\n";
  o << "</body></html>\n";
  return o.str();
}

}  // namespace stplace
