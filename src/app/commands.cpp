// Each command's work and JSON result, shared by the command line and the Python module.
#include "stplace/app/commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "stplace/app/figures.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/output/device_report.hpp"
#include "stplace/output/figures.hpp"
#include "stplace/output/map_report.hpp"
#include "stplace/output/study_report.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/problem/json_reader.hpp"
#include "stplace/problem/overrides.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {

using nlohmann::json;
namespace fs = std::filesystem;

LoadedProblem load_problem_text(const std::string& text, const std::string& source,
                                const std::vector<std::string>& overrides,
                                const std::string& base_directory, const InputLimits& limits) {
  LoadedProblem l;
  json document = parse_json_text(text, source, limits);
  for (const std::string& assignment : overrides)
    apply_override(document, assignment, limits.max_nesting);
  l.problem = load_problem(document, limits, base_directory);
  l.provenance = {source, sha256_hex(text), overrides};
  l.document = std::move(document);
  l.text = text;
  l.base_directory = base_directory;
  return l;
}

void refuse_warnings(const Problem& problem) {
  if (problem.warnings.empty()) return;
  const std::string& w = problem.warnings.front();
  const std::size_t colon = w.find(": ");
  throw InputError(
      colon == std::string::npos ? "" : w.substr(0, colon),
      (colon == std::string::npos ? w : w.substr(colon + 2)) + " (a warning, refused by --strict)");
}

void add_problem_warnings(json& j, const Problem& p) {
  if (!j.contains("warnings")) j["warnings"] = json::array();
  for (const std::string& w : p.warnings) j["warnings"].push_back(w);
  if (!p.notes.empty()) j["notes"] = p.notes;
}

namespace {
// A mounting as sun_sides sees it: a free one's region centre (its deepest point), or
// its axis when fixed, without a region, or as placed.
MountingSun mounting_of(std::string key, const std::string& name, Vec3 axis_B,
                        const std::optional<Region>& region, bool fixed, bool at_placement) {
  MountingSun m{std::move(key), name, axis_B};
  if (!at_placement && !fixed && region) {
    const AzElPoint c = region->deepest_point_deg();
    m.direction_B = boresight_from_az_el(c[0] * kDeg, c[1] * kDeg);
    m.region = true;
  }
  return m;
}
}  // namespace

SunSides sun_sides(const Problem& p, int threads, bool at_placement) {
  std::vector<MountingSun> mountings;
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    const TrackerEntry& e = p.trackers[t];
    mountings.push_back(mounting_of(join_path("trackers", t), e.tracker.name, e.tracker.boresight_B,
                                    e.region, e.fixed, at_placement));
  }
  for (std::size_t d = 0; d < p.devices.size(); ++d) {
    const DeviceEntry& e = p.devices[d];
    if (e.device.type != DeviceType::radiator) continue;  // the Sun is what it must avoid
    mountings.push_back(mounting_of(join_path("devices", d), e.device.name, e.device.axis_B,
                                    e.region, e.fixed, at_placement));
  }
  // Each direction, then its mirror images across the body's YZ and XZ planes: which
  // one is the other side is known once the Sun side is.
  std::vector<Vec3> directions;
  for (const MountingSun& m : mountings) {
    const Vec3 d = m.direction_B;
    directions.insert(directions.end(), {d, Vec3{-d.x, d.y, d.z}, Vec3{d.x, -d.y, d.z}});
  }
  SunSides out{sun_in_body(p.flight, threads, directions), std::move(mountings)};
  const int sun = out.sun.side_sun_face(), cold = out.sun.cold_face();
  const int axis = sun / 2;  // 0: the sides are +-X, 1: +-Y
  // Sides that differ: the Sun on one 25 points of sunlit time more than on the other.
  const bool sides_differ = out.sun.all.lit_fraction(sun) - out.sun.all.lit_fraction(cold) > 0.25;
  for (std::size_t i = 0; i < out.mountings.size(); ++i) {
    MountingSun& m = out.mountings[i];
    m.sun_above_fraction = out.sun.all.above_fraction(3 * i);
    m.mirrored_sun_above_fraction = out.sun.all.above_fraction(3 * i + (axis == 0   ? 1
                                                                        : axis == 1 ? 2
                                                                                    : 0));
    // Leaning towards the Sun side by more than about 12 deg (sin 11.5 deg = 0.2).
    m.on_sun_side = sides_differ && dot(m.direction_B, face_normal(sun)) > 0.2;
  }
  return out;
}

std::vector<std::string> sun_side_warnings(const SunSides& s) {
  std::vector<std::string> w;
  const int sun = s.sun.side_sun_face(), cold = s.sun.cold_face();
  for (const MountingSun& m : s.mountings) {
    if (!m.on_sun_side) continue;
    char text[500];
    std::snprintf(text, sizeof text,
                  "%s (%s): %s lies on the Sun side: the Sun is above its horizon %.0f %% of "
                  "sunlit time, %.0f %% at its mirror image towards %s; of the side faces the "
                  "Sun is on %s's side %.0f %% of sunlit time and on %s's %.0f %%: mount it "
                  "towards the cold side, %s",
                  m.key.c_str(), m.name.c_str(), m.region ? "its region" : "its axis",
                  100 * m.sun_above_fraction, 100 * m.mirrored_sun_above_fraction,
                  std::string(face_name(cold)).c_str(), std::string(face_name(sun)).c_str(),
                  100 * s.sun.all.lit_fraction(sun), std::string(face_name(cold)).c_str(),
                  100 * s.sun.all.lit_fraction(cold), std::string(face_name(cold)).c_str());
    w.push_back(text);
  }
  return w;
}

json check_result_json(const LoadedProblem& l, bool resolved, const SunSides* sides) {
  json j = orbit_summary_json(summarize_orbit(l.problem.flight));
  j["slews"] = slews_json(l.problem);
  j["trackers"] = trackers_json(l.problem);
  if (!l.problem.devices.empty()) j["devices"] = devices_json(l.problem);
  j["valid"] = true;
  if (!l.problem.oem_path.empty()) j["orbit_file"] = l.problem.oem_path;
  if (!l.problem.aem_path.empty()) j["attitude_file"] = l.problem.aem_path;
  if (resolved) j["resolved"] = resolved_json(l.problem);
  j["provenance"] = provenance_json(l.provenance, l.problem);
  add_problem_warnings(j, l.problem);
  if (sides) {
    j["sun_in_body"] = sun_sides_json(*sides);
    for (const std::string& w : sun_side_warnings(*sides)) j["warnings"].push_back(w);
  }
  return j;
}

EvaluateOutcome evaluate_loaded(const LoadedProblem& l, bool reference, int threads) {
  EvaluateOutcome o;
  o.reference = reference;
  o.evaluation =
      reference
          ? evaluate_placement_reference(l.problem.flight, l.problem.tracker_list(),
                                         l.problem.objective, threads, l.problem.device_list())
          : evaluate_placement(l.problem.flight, l.problem.tracker_list(), l.problem.objective,
                               threads, l.problem.device_list());
  o.warnings = evaluation_warnings(l.problem, o.evaluation);
  return o;
}

json evaluate_result_json(const LoadedProblem& l, const EvaluateOutcome& o) {
  json j = evaluation_json(l.problem, o.evaluation);
  j["evaluation_path"] = o.reference ? "reference" : "fast";
  j["provenance"] = provenance_json(l.provenance, l.problem);
  j["warnings"] = o.warnings;
  add_problem_warnings(j, l.problem);
  return j;
}

namespace {

Timeline timeline_of(const Problem& p, bool with_trackers) {
  return with_trackers ? Timeline(p.flight, p.tracker_list(), p.device_list())
                       : Timeline(p.flight, {}, {});
}

}  // namespace

void check_timeline_memory(const Problem& p, bool as_json, const InputLimits& limits) {
  const double steps = static_cast<double>(p.flight.steps());
  const double columns = static_cast<double>(timeline_column_count(p));
  const double bytes = steps * columns * (as_json ? 48.0 : 16.0);
  if (bytes <= limits.max_memory_bytes) return;
  char text[400];
  std::snprintf(text, sizeof text,
                "the timeline of %.0f steps x %.0f columns would take about %.1f GiB of memory "
                "as %s before it is written (the limit is %.1f GiB): fly fewer steps (a "
                "coarser simulation.step_s or a shorter duration), or raise the limit with "
                "--max-memory-gib N",
                steps, columns, bytes / 1073741824.0, as_json ? "JSON" : "CSV",
                limits.max_memory_bytes / 1073741824.0);
  throw InputError("simulation.duration_s", text);
}

void timeline_csv(std::ostream& out, const Problem& p) {
  Timeline timeline = timeline_of(p, true);
  write_timeline_csv(out, p, timeline);
}

std::string replay_oem(const Problem& p) {
  Timeline timeline = timeline_of(p, false);
  return timeline_oem(p, timeline);
}

std::string replay_aem(const Problem& p) {
  Timeline timeline = timeline_of(p, false);
  return timeline_aem(p, timeline);
}

json timeline_result_json(const LoadedProblem& l) {
  Timeline timeline = timeline_of(l.problem, true);
  json j = timeline_json(l.problem, timeline);
  j["provenance"] = provenance_json(l.provenance, l.problem);
  add_problem_warnings(j, l.problem);
  return j;
}

TimelineTable timeline_result_table(const LoadedProblem& l) {
  Timeline timeline = timeline_of(l.problem, true);
  return timeline_table(l.problem, timeline);
}

MapOutcome map_loaded(const LoadedProblem& l, const MapOptions& m, int threads) {
  const Problem& p = l.problem;
  MapOutcome out;
  SkyMapRequest& q = out.request;
  if (!m.device.empty()) {  // docs/model.md 17: a device's measures over its mounting directions
    if (!m.tracker.empty())
      throw InputError("--device", "give either --device or --tracker, not both");
    if (!m.gain_term.empty())
      throw InputError("--gain-term", "a gain map is a tracker's: not with --device");
    out.device = device_index(p, m.device, "--device");
    const Device& d = p.devices[out.device].device;
    const std::vector<DeviceField> fields = device_fields(d.type);
    out.what = m.what == "t_rel" ? std::string(device_field_name(fields[0])) : m.what;
    if (!parse_device_field(d.type, out.what)) {
      std::string names;
      for (DeviceField f : fields)
        names += (names.empty() ? "" : ", ") + std::string(device_field_name(f));
      throw InputError("--what", "a " + std::string(device_type_name(d.type)) + " maps " + names +
                                     ", got \"" + m.what + "\"");
    }
    q.grid_deg = m.grid_deg;
    if (m.az_deg) std::tie(q.az_min_deg, q.az_max_deg) = *m.az_deg;
    if (m.el_deg) std::tie(q.el_min_deg, q.el_max_deg) = *m.el_deg;
    out.device_map = compute_device_map(p.flight, d, q, threads);
    apply_device_structure(p, out.device, *out.device_map);
    return out;
  }
  out.what = m.what;
  q.tracker = m.tracker.empty() ? 0 : tracker_index(p, m.tracker, "--tracker");
  q.grid_deg = m.grid_deg;
  if (m.az_deg) std::tie(q.az_min_deg, q.az_max_deg) = *m.az_deg;
  if (m.el_deg) std::tie(q.el_min_deg, q.el_max_deg) = *m.el_deg;
  if (m.what != "t_rel" && m.what != "sun" && m.what != "earth" && m.what != "moon" &&
      m.what != "gain" && m.what != "stars")
    throw InputError("--what",
                     "expected t_rel, sun, earth, moon, stars or gain, got \"" + m.what + "\"");
  out.moon = p.trackers[q.tracker].tracker.moon_exclusion_rad.has_value();
  if (m.what == "moon" && !out.moon)
    throw InputError("--what", "moon: tracker " + p.trackers[q.tracker].tracker.name +
                                   " has no moon_exclusion_deg, so the Moon never blinds it");
  if (m.what == "stars" && !p.trackers[q.tracker].tracker.stars)
    throw InputError("--what", "stars: tracker " + p.trackers[q.tracker].tracker.name +
                                   " has no star test (min_stars and star_magnitude_limit)");
  if (m.what == "gain" || !m.gain_term.empty()) {
    std::string key = m.gain_term;
    if (key.empty()) {
      for (const ObjectiveTerm& t : p.objective)
        if (t.kind == ObjectiveTerm::Kind::at_least && key.empty()) key = t.key();
      if (key.empty()) key = "at_least_2";
    }
    q.gain_term = ObjectiveTerm::parse(key);
    if (!q.gain_term || q.gain_term->kind != ObjectiveTerm::Kind::at_least)
      throw InputError("--gain-term", "expected at_least_<m>, got \"" + key + "\"");
  }
  out.map = compute_sky_map(p.flight, p.tracker_list(), q, threads);
  apply_structure(p, q.tracker, out.map);  // obstructed cells: flagged, gain 0
  return out;
}

std::string map_csv(const MapOutcome& o) {
  return o.device_map ? device_map_csv(*o.device_map) : sky_map_csv(o.map, o.moon);
}

std::string map_svg(const LoadedProblem& l, const MapOutcome& o,
                    const std::vector<double>& levels) {
  if (o.device_map)
    return device_map_svg(l.problem, *o.device_map, o.device,
                          *parse_device_field(l.problem.devices[o.device].device.type, o.what),
                          levels);
  return sky_map_svg(l.problem, o.map, o.request.tracker, o.what, levels);
}

json map_result_json(const LoadedProblem& l, const MapOutcome& o) {
  json j = o.device_map
               ? device_map_json(*o.device_map, l.problem.devices[o.device].device)
               : sky_map_json(o.map, l.problem.trackers[o.request.tracker].tracker.name, o.moon);
  j["provenance"] = provenance_json(l.provenance, l.problem);
  add_problem_warnings(j, l.problem);
  return j;
}

std::vector<std::string> optimizer_overrides(const OptimizeSettings& s) {
  std::vector<std::string> o;
  if (!s.algorithm.empty()) o.push_back("optimizer.algorithm=" + json(s.algorithm).dump());
  if (s.max_evals > 0) o.push_back("optimizer.max_evals=" + std::to_string(s.max_evals));
  if (s.starts > 0) o.push_back("optimizer.starts=" + std::to_string(s.starts));
  if (s.seed >= 0) o.push_back("optimizer.seed=" + std::to_string(s.seed));
  return o;
}

json optimize_result_json(const LoadedProblem& l, const StudyResult& study) {
  json j = study_json(study);
  j["provenance"] = provenance_json(l.provenance, l.problem);
  add_problem_warnings(j, l.problem);
  return j;
}

json with_placement(json document, const StudyResult& study) {
  const auto value = [&](const std::string& name) -> std::optional<double> {
    for (std::size_t i = 0; i < study.variable_names.size(); ++i)
      if (study.variable_names[i] == name) return study.search.best_x[i];
    return std::nullopt;
  };
  json& trackers = document["trackers"];
  for (std::size_t t = 0; t < study.best_problem.trackers.size() && t < trackers.size(); ++t) {
    const std::string& name = study.best_problem.trackers[t].tracker.name;
    const std::optional<double> az = value(name + "_az_deg"), el = value(name + "_el_deg");
    if (!az || !el) continue;  // fixed
    trackers[t].erase("boresight_body");
    trackers[t]["az_deg"] = *az;
    trackers[t]["el_deg"] = *el;
  }
  if (document.contains("devices") && document["devices"].is_array()) {
    json& devices = document["devices"];
    for (std::size_t d = 0; d < study.best_problem.devices.size() && d < devices.size(); ++d) {
      const std::string& name = study.best_problem.devices[d].device.name;
      const std::optional<double> az = value(name + "_az_deg"), el = value(name + "_el_deg");
      if (!az || !el) continue;  // fixed
      devices[d].erase("normal_body");
      devices[d]["az_deg"] = *az;
      devices[d]["el_deg"] = *el;
    }
  }
  return document;
}

namespace {

using ordered = nlohmann::ordered_json;

// `now` with the keys in the order `before` has them (new keys after, in their order):
// the user's layout kept through a round trip by nlohmann::json, whose objects sort keys.
ordered in_the_order_of(const ordered& before, const json& now) {
  if (before.is_object() && now.is_object()) {
    ordered out = ordered::object();
    for (const auto& [key, value] : before.items())
      if (now.contains(key)) out[key] = in_the_order_of(value, now[key]);
    for (const auto& [key, value] : now.items())
      if (!out.contains(key)) out[key] = in_the_order_of(ordered(), value);
    return out;
  }
  if (before.is_array() && now.is_array()) {
    ordered out = ordered::array();
    for (std::size_t i = 0; i < now.size(); ++i)
      out.push_back(in_the_order_of(i < before.size() ? before[i] : ordered(), now[i]));
    return out;
  }
  if (now.is_object()) return in_the_order_of(ordered::object(), now);  // not one before
  if (now.is_array()) return in_the_order_of(ordered::array(), now);
  return ordered::parse(now.dump());  // a scalar: the same value, bit for bit
}

}  // namespace

std::string saved_problem_text(const LoadedProblem& l, const StudyResult& study,
                               const std::string& save_path) {
  json placed = with_placement(l.document, study);
  // Each file the problem reads, as the user wrote it when absolute; a relative one is
  // made relative to the folder the problem is saved to, so that it still resolves there.
  const fs::path folder = fs::absolute(fs::path(save_path)).parent_path();
  for (const InputFile& f : l.problem.input_files) {
    std::string pointer = "/" + f.key;  // spacecraft.mesh -> /spacecraft/mesh
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    const json::json_pointer where(pointer);
    if (!placed.contains(where) || !placed[where].is_string()) continue;
    if (fs::path(placed[where].get<std::string>()).is_absolute()) continue;
    placed[where] = fs::path(f.path)
                        .lexically_normal()
                        .lexically_relative(folder.lexically_normal())
                        .generic_string();
  }
  return in_the_order_of(ordered::parse(l.text), placed).dump(2) + "\n";
}

}  // namespace stplace
