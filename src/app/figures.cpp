#include "stplace/app/figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "stplace/app/commands.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/model/environment/stars.hpp"
#include "stplace/model/kernels/delivery.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/output/drawing.hpp"
#include "stplace/output/figures.hpp"
#include "stplace/output/study_report.hpp"
#include "stplace/simulation/parallel.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {

void apply_structure(const Problem& problem, std::size_t tracker, SkyMap& map) {
  const TrackerEntry& entry = problem.trackers.at(tracker);
  if (!entry.structure_view && entry.part_views.empty()) return;
  map.obstructed.assign(map.az_deg.size() * map.el_deg.size(), 0);
  for (std::size_t i = 0; i < map.az_deg.size(); ++i)
    for (std::size_t j = 0; j < map.el_deg.size(); ++j) {
      const std::size_t k = i * map.el_deg.size() + j;
      const Vec3 e = boresight_from_az_el(map.az_deg[i] * kDeg, map.el_deg[j] * kDeg);
      const std::optional<double> margin = entry.structure_margin_rad(e);
      map.obstructed[k] = margin && *margin < 0;
      if (!map.obstructed[k] && !entry.part_views.empty()) {
        // docs/model.md 20: a part there at every drive angle, or at some.
        bool every = true, some = false;
        if (const auto table = entry.part_blocked(e))
          for (const PartBlocking& part : *table) {
            const auto n = std::count(part.at_angle.begin(), part.at_angle.end(), 1);
            every = every && n == static_cast<long>(part.at_angle.size());
            some = some || n > 0;
          }
        else
          every = false;
        map.obstructed[k] = every ? 1 : some ? 2 : 0;
      }
      if (map.obstructed[k] == 1 && k < map.gain.size()) map.gain[k] = 0.0;
    }
}

void apply_device_structure(const Problem& problem, std::size_t device, DeviceSkyMap& map) {
  const DeviceEntry& entry = problem.devices.at(device);
  if (!entry.ray_test || entry.device.on_part) return;  // a panel on a part turns with it
  const std::vector<PartDrive>& drives = problem.flight.parts;
  std::size_t samples = 1;
  for (const PartDrive& d : drives) samples = std::max(samples, (d.table_size() + 7) / 8);
  std::vector<double> angles(drives.size());
  map.obstructed.assign(map.az_deg.size() * map.el_deg.size(), 0);
  for (std::size_t i = 0; i < map.az_deg.size(); ++i)
    for (std::size_t j = 0; j < map.el_deg.size(); ++j) {
      const Vec3 d = boresight_from_az_el(map.az_deg[i] * kDeg, map.el_deg[j] * kDeg);
      std::size_t met = 0;
      for (std::size_t s = 0; s < samples; ++s) {
        for (std::size_t p = 0; p < drives.size(); ++p)
          angles[p] = drives[p].table_angle_rad((8 * s) % drives[p].table_size());
        met += entry.ray_test->blocked(d, angles);
      }
      map.obstructed[i * map.el_deg.size() + j] = met == samples ? 1 : met > 0 ? 2 : 0;
    }
}

std::vector<TimelineStep> timeline_steps(const Problem& problem, double duration_s) {
  Timeline timeline(problem.flight, problem.tracker_list(), problem.device_list());
  const std::size_t K = std::min(
      timeline.steps(), static_cast<std::size_t>(std::ceil(duration_s / problem.flight.step_s)));
  std::vector<TimelineStep> steps;
  steps.reserve(K);
  for (std::size_t k = 0; k < K; ++k) steps.push_back(timeline.next());
  return steps;
}

namespace {
std::string decimals(double x, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  return b;
}
}  // namespace

SkyChart sky_chart(const Problem& problem) {
  SkyChart chart;
  // The stars: those of the first head with the star test, else bsc5 to V 5.5.
  const StarField* field = nullptr;
  for (const TrackerEntry& e : problem.trackers)
    if (e.tracker.stars && !field) field = e.tracker.stars->field.get();
  std::shared_ptr<const StarField> own;
  if (!field) {
    own =
        std::make_shared<const StarField>(read_bsc5(kBsc5Path, "stars.catalogue"), 5.5, 10 * kDeg);
    field = own.get();
  }
  chart.stars = field->kept();
  const double period_s = summarize_orbit(problem.flight).keplerian_period_s;
  chart.title = "The star test's sky: each head's boresight over the first orbit";
  chart.subtitle = std::to_string(chart.stars.size()) +
                   " stars of V <= " + decimals(field->vmag_limit(), 1) + " (" +
                   (problem.star_catalogue.empty() || problem.star_catalogue == "bsc5"
                        ? std::string("Yale Bright Star Catalogue, 5th ed.")
                        : problem.star_catalogue) +
                   "), J2000; replication 0, its first " + decimals(period_s / 60, 1) + " min";
  // The attitude in J2000 axes at every step, the star test or not (docs/model.md 21).
  Problem q = problem;
  q.flight.star_attitude = true;
  const std::vector<TimelineStep> steps = timeline_steps(q, period_s);
  for (std::size_t t = 0; t < problem.trackers.size(); ++t) {
    const Tracker& tr = problem.trackers[t].tracker;
    SkyChart::Track track{tr.name, 0.5 * problem.trackers[t].fov_rad, {}, tr.stars.has_value()};
    for (const TimelineStep& s : steps) {
      const Mat3& c = s.flight.dcm_JB;
      const Vec3 e = normalized(tr.boresight_B.x * c.col[0] + tr.boresight_B.y * c.col[1] +
                                tr.boresight_B.z * c.col[2]);
      double ra = std::atan2(e.y, e.x);
      if (ra < 0) ra += 2 * kPi;
      track.points.push_back(
          {ra, std::asin(std::clamp(e.z, -1.0, 1.0)), (s.trackers[t].cause & 32) != 0});
    }
    chart.tracks.push_back(std::move(track));
  }
  return chart;
}

namespace {

// The structure for the view: each triangle's corners, x y z after x y z; the largest
// distance of a corner from the body origin raises `size`.
std::vector<double> triangle_list(const Structure& s, Vec3 offset, double& size) {
  std::vector<double> out;
  for (const auto& t : s.triangles())
    for (const Vec3& v : t) {
      out.insert(out.end(), {v.x, v.y, v.z});
      size = std::max(size, norm(v + offset));
    }
  return out;
}

// A 0.5 m cube about the origin, where the problem has no mesh (small beside the cones,
// which start at the origin then).
std::vector<double> stand_in_cube() {
  std::vector<double> out;
  const double h = 0.25;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-h, h}) {
      const auto corner = [&](double a, double b) {
        double p[3];
        p[axis] = side, p[(axis + 1) % 3] = a, p[(axis + 2) % 3] = b;
        out.insert(out.end(), {p[0], p[1], p[2]});
      };
      corner(-h, -h), corner(h, -h), corner(h, h);
      corner(-h, -h), corner(h, h), corner(-h, h);
    }
  return out;
}

void view_structure(const Problem& problem, ViewData& v) {
  double size = 0;
  if (problem.spacecraft && problem.spacecraft->structure)
    v.body = triangle_list(*problem.spacecraft->structure, {}, size);
  if (problem.spacecraft)
    for (std::size_t p = 0; p < problem.spacecraft->parts.size(); ++p) {
      const SpacecraftPart& part = problem.spacecraft->parts[p];
      // A part sweeps a disc about its axis: its reach from the origin is its own radius
      // about the pivot plus the pivot's distance.
      double reach = 0;
      ViewData::Part out{problem.flight.parts[p].name,
                         triangle_list(*part.structure, -1.0 * part.pivot_m, reach),
                         problem.flight.parts[p].axis_B, part.pivot_m};
      size = std::max(size, reach + norm(part.pivot_m));
      v.parts.push_back(std::move(out));
    }
  if (v.body.empty() && v.parts.empty()) {
    v.body = stand_in_cube();
    size = 1.0;
    v.subtitle += "; no mesh: a 0.5 m cube stands in for the body";
  }
  v.size_m = size > 0 ? size : 1.0;
}

}  // namespace

ViewData view_data(const Problem& problem, double duration_s) {
  ViewData v;
  v.title = problem.name.empty() ? "stplace view" : problem.name;
  v.subtitle = "replication 0, " + decimals(duration_s / 60, 1) + " min at " +
               decimals(problem.flight.step_s, 0) + " s";
  view_structure(problem, v);
  for (const TrackerEntry& e : problem.trackers)
    v.trackers.push_back({e.tracker.name, e.position_m.value_or(Vec3{}), e.tracker.boresight_B,
                          0.5 * e.fov_rad, problem.spacecraft ? e.clearance_rad : 0.0});
  for (const DeviceEntry& d : problem.devices) {
    const DeviceType type = d.device.type;
    v.devices.push_back({d.device.name,
                         type == DeviceType::radiator        ? "Sun-free"
                         : type == DeviceType::relay_antenna ? "linked"
                                                             : "lit",
                         type == DeviceType::radiator        ? "Sun on it"
                         : type == DeviceType::relay_antenna ? "no link"
                                                             : "dark",
                         d.position_m.value_or(Vec3{}), d.device.axis_B});
  }
  const std::vector<TimelineStep> steps = timeline_steps(problem, duration_s);
  v.part_angle_rad.assign(v.parts.size(), {});
  v.states.assign(v.trackers.size(), {});
  v.device_good.assign(v.devices.size(), {});
  v.relays.assign(problem.flight.relays.size(), {});
  for (const TimelineStep& st : steps) {
    const FlightStep& s = st.flight;
    v.t_s.push_back(s.t_s);
    v.mode.push_back(static_cast<int>(s.mode));
    v.eclipse.push_back(s.eclipse ? 1 : 0);
    v.sun.push_back(s.sun_B);
    v.nadir.push_back(s.nadir_B);
    v.moon.push_back(problem.flight.moon.enabled ? s.moon_B : Vec3{});
    v.earth_rad.push_back(
        std::asin(std::min(1.0, problem.flight.constants.earth_radius_m * s.inv_r_per_m)));
    for (std::size_t p = 0; p < v.parts.size(); ++p)
      v.part_angle_rad[p].push_back(s.part_angle_rad[p]);
    for (std::size_t t = 0; t < v.trackers.size(); ++t)
      v.states[t].push_back(tracker_state(st.trackers[t].sky != 0, st.trackers[t].cause));
    for (std::size_t d = 0; d < v.devices.size(); ++d)
      v.device_good[d].push_back(st.devices[d].good ? 1 : 0);
    for (std::size_t r = 0; r < v.relays.size(); ++r)
      v.relays[r].push_back(r < s.relay_B.size() ? s.relay_B[r] : Vec3{});
  }
  return v;
}

namespace {

// The text of a file of Debian's libjs-three, which the view inlines.
std::string three_js_file(const std::string& relative) {
  const std::string path = "/usr/share/javascript/three/" + relative;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot read " + path +
                             ": the 3-D view inlines Debian's three.js (apt-get install "
                             "libjs-three, or run scripts/deps)");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::string view_page(const Problem& problem, double duration_s) {
  return view_html(view_data(problem, duration_s), three_js_file("three.min.js"),
                   three_js_file("examples/js/controls/OrbitControls.js"));
}

std::vector<TimelineInterval> timeline_intervals(const Problem& problem) {
  Timeline timeline(problem.flight, problem.tracker_list(), problem.device_list());
  const double step = problem.flight.step_s;
  const std::size_t n = problem.trackers.size();
  // Each (subject, cause) watched, in the order the report lists them.
  struct Watch {
    std::string subject, cause;
    std::size_t open = 0;
    bool running = false;
    std::vector<TimelineInterval> runs;  ///< closed, in start order
  };
  std::vector<Watch> watches;
  // The verdict's cause bits 1, 2, 4, 8, 16 and 32, in order.
  static const char* kCauses[] = {"sun", "earth", "moon", "no measurement", "structure", "stars"};
  for (const TrackerEntry& e : problem.trackers) {
    for (const char* c : kCauses) watches.push_back({e.tracker.name, c});
    watches.push_back({e.tracker.name, "outage"});
  }
  for (std::size_t m = 1; m <= std::min<std::size_t>(n, 3); ++m)
    watches.push_back({"heads", "fewer than " + std::to_string(m) + " seeing sky"});
  for (const DeviceEntry& d : problem.devices) {
    if (d.device.type == DeviceType::radiator) watches.push_back({d.device.name, "Sun on it"});
    if (d.device.type == DeviceType::relay_antenna) watches.push_back({d.device.name, "no link"});
  }
  const auto close = [&](Watch& w, std::size_t k) {
    if (!w.running) return;
    w.runs.push_back({w.subject, w.cause, w.open, k - w.open, static_cast<double>(w.open) * step,
                      static_cast<double>(k) * step});
    w.running = false;
  };
  const auto watch = [&](Watch& w, bool holds, std::size_t k) {
    if (holds && !w.running) w.open = k, w.running = true;
    if (!holds) close(w, k);
  };
  const std::size_t K = timeline.steps();
  for (std::size_t k = 0; k < K; ++k) {
    const TimelineStep& s = timeline.next();
    std::size_t i = 0, delivering = 0;
    for (std::size_t t = 0; t < n; ++t) {
      const auto& v = s.trackers[t];
      delivering += v.sky;
      for (int c = 0; c < 6; ++c) watch(watches[i++], (v.cause >> c) & 1, k);
      watch(watches[i++], !v.sky, k);
    }
    for (std::size_t m = 1; m <= std::min<std::size_t>(n, 3); ++m)
      watch(watches[i++], delivering < m, k);
    for (std::size_t d = 0; d < problem.devices.size(); ++d) {
      const DeviceType type = problem.devices[d].device.type;
      if (type == DeviceType::radiator || type == DeviceType::relay_antenna)
        watch(watches[i++], !s.devices[d].good, k);
    }
  }
  for (Watch& w : watches) close(w, K);
  // By watch, each watch's runs in start order.
  std::vector<TimelineInterval> out;
  for (Watch& w : watches) out.insert(out.end(), w.runs.begin(), w.runs.end());
  return out;
}

std::string timeline_strip(const Problem& problem, double duration_s) {
  return timeline_strip_svg(problem, timeline_steps(problem, duration_s));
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
    // With a rate limit or re-acquisition, c_k counts the delivering trackers (docs/model.md
    // 14), as evaluate does.
    PlacementDelivery delivery(trackers, f.step_s);
    std::vector<std::uint64_t> bits(n * kTileWords), delivering(n), over(n), structure(n);
    fly_in_tiles(f, r, kTileSteps, [&](const AttitudeHistory& tile) {
      evaluate_trackers(tile, 0, tile.steps, tests, c_k.data(), unused.data(), true, nullptr,
                        delivery.any() ? bits.data() : nullptr);
      if (delivery.any()) {
        delivery.apply(tile, 0, tile.steps, bits.data(), delivering.data(), over.data(),
                       structure.data());
        for (std::size_t k = 0; k < tile.steps; ++k) {
          std::uint8_t c = 0;
          for (std::size_t t = 0; t < n; ++t)
            c = static_cast<std::uint8_t>(c + ((bits[t * kTileWords + k / 64] >> (k % 64)) & 1u));
          c_k[k] = c;
        }
      }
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

std::vector<double> knowledge_errors_arcsec(const Problem& problem, std::size_t replication,
                                            std::size_t steps) {
  const SimulationSetup& f = problem.flight;
  if (!f.accuracy) throw InputError("accuracy", "the problem has no accuracy requirement");
  const std::vector<Tracker> trackers = problem.tracker_list();
  const KnowledgeModel model(trackers, *f.accuracy);
  FlightSetup part = f;
  part.duration_s = std::min(f.duration_s, static_cast<double>(steps) * f.step_s);
  const AttitudeHistory h = build_history(part, replication);
  std::vector<std::uint32_t> sets(h.steps, 0);
  std::vector<std::uint8_t> sky(h.steps);
  for (std::size_t t = 0; t < trackers.size(); ++t) {
    evaluate_tracker(h, trackers[t], f.constants.earth_radius_m, sky.data());
    std::uint64_t run = first_delivery_run(trackers[t], f.step_s), over = 0;
    if (trackers[t].has_delivery_rule())
      apply_delivery_rule(trackers[t], f.step_s,
                          h.rate_rad_s.empty() ? nullptr : h.rate_rad_s.data(), sky.data(), h.steps,
                          run, over);
    for (std::size_t k = 0; k < h.steps; ++k) sets[k] |= std::uint32_t{sky[k]} << t;
  }
  std::vector<std::optional<double>> of_set(std::size_t{1} << trackers.size());
  std::vector<double> out(h.steps);
  for (std::size_t k = 0; k < h.steps; ++k) {
    std::optional<double>& e = of_set[sets[k]];
    if (!e) e = model.knowledge(sets[k]).worst_rad / kArcsec;
    out[k] = *e;
  }
  return out;
}

std::vector<Vec3> sunlit_sun_directions(const Problem& problem) {
  SimulationSetup f = problem.flight;
  f.moon.enabled = false;
  Timeline timeline(f, {}, {});
  const std::size_t K = timeline.steps(), every = std::max<std::size_t>(1, K / 150);
  std::vector<Vec3> suns;
  for (std::size_t k = 0; k < K; ++k) {
    const FlightStep& st = timeline.next().flight;
    if (k % every == 0 && !st.eclipse) suns.push_back(st.sun_B);
  }
  return suns;
}

std::string draw_spacecraft(const Problem& problem) {
  if (!problem.spacecraft) throw InputError("spacecraft.mesh", "the problem has no mesh to draw");
  return spacecraft_svg(problem, sunlit_sun_directions(problem));
}

StudyReportData study_report_data(const nlohmann::json& result, const ExecutionContext& run) {
  if (!result.contains("problem") || !result.contains("trackers"))
    throw InputError("", "not an `optimize --json` result (no \"problem\" or \"trackers\")");
  StudyReportData data;
  data.problem = load_problem(result["problem"]);
  const Problem& p = data.problem;
  data.orbit = summarize_orbit(p.flight);
  const int threads = run.threads;
  data.sun = sun_sides(p, threads, true);
  for (std::size_t d = 0; d < p.devices.size(); ++d) {
    if (p.devices[d].fixed) continue;
    SkyMapRequest q;
    q.grid_deg = 5;
    DeviceSkyMap map = compute_device_map(p.flight, p.devices[d].device, q, threads, true);
    apply_device_structure(p, d, map);
    data.device_maps.emplace_back(d, std::move(map));
  }
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    if (p.trackers[t].fixed) continue;
    SkyMapRequest q;
    q.tracker = t;
    q.grid_deg = 3;
    if (p.trackers.size() >= 2) q.gain_term = ObjectiveTerm{ObjectiveTerm::Kind::at_least, 2, 1.0};
    SkyMap map = compute_sky_map(p.flight, p.tracker_list(), q, threads);
    apply_structure(p, t, map);
    data.tracker_maps.emplace_back(t, std::move(map));
  }
  for (const TrackerEntry& e : p.trackers)
    if (e.tracker.stars && !data.sky) data.sky = sky_chart(p);  // docs/model.md 21
  try {  // the 3-D view of the first orbit (docs/view.md), where three.js is installed
    data.view = view_page(p, data.orbit.keplerian_period_s);
  } catch (const std::runtime_error&) {
    data.view.clear();
  }
  const double three_orbits_s = 3 * data.orbit.keplerian_period_s;
  data.strip = timeline_steps(p, three_orbits_s);
  data.outages = outage_durations(p, 2, threads);
  if (p.flight.accuracy && result.contains("accuracy")) {
    data.knowledge_first = knowledge_errors_arcsec(
        p, 0, static_cast<std::size_t>(std::ceil(three_orbits_s / p.flight.step_s)));
    data.knowledge.resize(p.flight.replications);
    parallel_for(p.flight.replications, threads, [&](std::size_t r, std::size_t) {
      data.knowledge[r] = knowledge_errors_arcsec(p, r, p.flight.steps());
    });
  }
  if (p.spacecraft) data.suns = sunlit_sun_directions(p);
  return data;
}

std::string study_report(const nlohmann::json& result, const ExecutionContext& run) {
  return study_report_html(result, study_report_data(result, run));
}

}  // namespace stplace
