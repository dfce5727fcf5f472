// A problem file read into a Problem, section by section (the section_*.cpp files: each
// reads its block, writes it back resolved and warns about it), and the resolved problem
// written back in the same order.
#include "stplace/problem/problem.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "problem/devices.hpp"
#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

std::string resolve_path(const std::string& given, const std::string& base_directory) {
  std::filesystem::path path(given);
  if (path.is_relative() && !base_directory.empty())
    path = std::filesystem::path(base_directory) / path;
  return std::filesystem::absolute(path).lexically_normal().string();
}

std::string warning_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

json vector_json(Vec3 v) {
  return json::array({v.x, v.y, v.z});
}

std::string closest_name(std::string_view name, const std::vector<std::string>& allowed) {
  return closest_key(name, allowed);
}

namespace {

// Free heads without a boresight start spread over their regions, not stacked on the
// one deepest point two heads of the same region share: the first at its region's
// deepest point (a head without a region at the zenith), each next one on a 1 deg grid
// of its region at
// the point farthest from the heads before it, up to the separation asked for plus 10
// deg (beyond that, the deepest such point), so evaluate's first look and the search's
// start respect the separations where the regions allow.
void spread_default_starts(Problem& p) {
  const double target_rad = std::max(p.constraints.min_separation_rad + 10 * kDeg, 30 * kDeg);
  std::vector<Vec3> placed;
  for (const TrackerEntry& e : p.trackers)
    if (!e.boresight_defaulted) placed.push_back(e.tracker.boresight_B);
  for (TrackerEntry& e : p.trackers) {
    if (!e.boresight_defaulted) continue;
    if (placed.empty() || !e.region) {          // the first, or one without a region: as it starts
      placed.push_back(e.tracker.boresight_B);  // the deepest point (or the zenith)
      continue;
    }
    double best_sep = -1, best_depth = -1e300;
    Vec3 best = e.tracker.boresight_B;
    for (int el = -90; el <= 90; ++el)
      for (int az = -180; az < 180; ++az) {
        const double depth = -e.region->signed_distance_deg(az, el);
        if (depth < 0) continue;
        const Vec3 d = boresight_from_az_el(az * kDeg, el * kDeg);
        double sep = kPi;
        for (const Vec3& q : placed) sep = std::min(sep, angle_between(d, q));
        sep = std::min(sep, target_rad);
        if (sep > best_sep + 1e-9 || (std::abs(sep - best_sep) <= 1e-9 && depth > best_depth)) {
          best_sep = sep, best_depth = depth, best = d;
        }
        if (el == -90 || el == 90) break;  // a pole is one point
      }
    double sep = kPi;
    for (const Vec3& q : placed) sep = std::min(sep, angle_between(best, q));
    e.tracker.boresight_B = best;
    e.start_spread = sep;
    placed.push_back(best);
  }
}

}  // namespace

std::vector<std::string> problem_warnings(const Problem& p) {
  std::vector<std::string> w;
  warn_simulation(p, w);
  warn_orbit(p, w);
  warn_trackers(p, w);
  warn_goals(p, w);
  for (std::string& d : device_warnings(p)) w.push_back(std::move(d));
  return w;
}

namespace {

// What the loader chose: where a free tracker or device without a direction starts.
void note_starts(Problem& p) {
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
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    const TrackerEntry& e = p.trackers[t];
    if (!e.boresight_defaulted) continue;
    if (!e.start_spread) {
      note_start(join_path("trackers", t), "boresight", e.tracker.boresight_B, e.region.has_value(),
                 "evaluate, map and timeline");
      continue;
    }
    double az, el;
    az_el_from_boresight(e.tracker.boresight_B, az, el);
    char where[200];
    std::snprintf(where, sizeof where,
                  "az %.2f, el %.2f deg, %s %.1f deg from the heads before it (spread, not "
                  "stacked on one point)",
                  az / kDeg, el / kDeg, "inside its region and", *e.start_spread / kDeg);
    p.notes.push_back(join_path("trackers", t) + ": no boresight given: it starts at " + where +
                      "; optimize searches it, evaluate, map and timeline use this start");
  }
  for (std::size_t d = 0; d < p.devices.size(); ++d)
    if (p.devices[d].axis_defaulted)
      note_start(join_path("devices", d), "mounting direction", p.devices[d].device.axis_B,
                 p.devices[d].region.has_value(), "evaluate and timeline");
}

}  // namespace

Problem load_problem(const json& document, const InputLimits& limits,
                     const std::string& base_directory) {
  const ObjectReader root(
      document, "",
      {"name", "description", "comment", "epoch", "preset", "orbit", "models", "simulation",
       "attitude", "trackers", "devices", "spacecraft", "accuracy", "constraints", "objective",
       "optimizer", "constants", "stars"});
  Problem p;
  p.name = root.string("name", "");
  p.description = root.string("description", root.string("comment", ""));
  p.preset = root.choice("preset", "default", {"default", "paper"});
  Preset preset;
  if (p.preset == "paper") preset = {SunModel::paper, false, true};

  read_constants(root.find("constants"), p.flight.constants);
  p.epoch_text = root.string("epoch", "2026-03-21T00:00:00Z");
  // A date and time without a zone ("2026-03-21T00:00:00", as CCSDS writes them) is read
  // as UTC, and a note says so.
  const std::string& e_text = p.epoch_text;
  const bool zoneless = e_text.size() >= 19 && e_text[10] == 'T' &&
                        e_text.find_first_of("Zz+", 10) == std::string::npos &&
                        e_text.find('-', 10) == std::string::npos;
  try {
    p.flight.epoch = parse_epoch(zoneless ? e_text + "Z" : e_text);
    if (zoneless) {
      p.notes.push_back("epoch: " + show(json(e_text)) + " has no time zone: read as UTC (" +
                        e_text + "Z)");
      p.epoch_text = e_text + "Z";
    }
  } catch (const std::invalid_argument& e) {
    throw InputError("epoch", std::string(e.what()) + ", got " + show(json(p.epoch_text)));
  }
  read_models(root.find("models"), preset, p);
  read_orbit(root.find("orbit"), p, base_directory, limits);
  read_simulation(root.find("simulation"), p, limits);
  read_attitude(root.find("attitude"), p, base_directory, limits);
  check_tables_cover(p);
  if (p.flight.attitude.slew) p.slews = summarize_slews(p.flight);
  read_trackers(root.find("trackers"), p);
  read_stars(root.find("stars"), p, base_directory);
  read_devices(root.find("devices"), p);
  read_spacecraft(root.find("spacecraft"), p, base_directory, limits);
  resolve_device_parts(p);  // docs/model.md 20: a panel turning with a part
  read_accuracy(root.find("accuracy"), p);
  read_constraints(root.find("constraints"), p);
  read_objective(root.find("objective"), p);
  read_optimizer(root.find("optimizer"), p);
  spread_default_starts(p);
  for (std::string& w : problem_warnings(p)) p.warnings.push_back(std::move(w));
  note_starts(p);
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

json resolved_json(const Problem& p) {
  json j;
  j["name"] = p.name;
  if (!p.description.empty()) j["description"] = p.description;
  j["epoch"] = p.epoch_text;
  j["preset"] = p.preset;
  write_orbit(p, j);
  write_simulation(p, j);
  write_attitude(p, j);
  write_trackers(p, j);
  write_goals(p, j);
  if (!p.devices.empty()) j["devices"] = devices_resolved_json(p);
  write_optimizer(p, j);
  write_spacecraft(p, j);
  write_stars(p, j);
  tidy_numbers(j);
  return j;
}

std::string problem_fingerprint(const Problem& p) {
  std::string text = resolved_json(p).dump();
  for (const InputFile& f : p.input_files) text += "\n" + f.key + " sha256 " + f.sha256;
  return sha256_hex(text);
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
