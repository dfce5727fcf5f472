// The problem file's `spacecraft` block (docs/problem-files.md, docs/model.md 16): the mesh and
// each tracker's view of it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "problem/readers.hpp"
#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/structure/structure.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

namespace {

std::string metres(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", x);
  return text;
}

// The mistakes of units seen: an aperture far outside the mesh's box (millimetres typed
// as metres), a mesh far smaller or larger than the apertures' spread (a wrong
// mesh_unit).
void warn_units(Problem& p, const Spacecraft& sc) {
  const std::array<Vec3, 2> box = sc.structure->bounds_m();
  const double size = norm(box[1] - box[0]);
  double spread = 0;
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    const Vec3 q = *p.trackers[t].position_m;
    const Vec3 nearest{std::clamp(q.x, box[0].x, box[1].x), std::clamp(q.y, box[0].y, box[1].y),
                       std::clamp(q.z, box[0].z, box[1].z)};
    const double outside = norm(q - nearest);
    if (outside > std::max(1.0, 2.0 * size))
      p.warnings.push_back(join_path(join_path("trackers", t), "position_m") +
                           ": the aperture lies " + metres(outside) +
                           " m outside the mesh's bounding box (" + metres(size) +
                           " m across): positions are in metres (millimetres typed?)");
    for (std::size_t u = 0; u < t; ++u)
      spread = std::max(spread, norm(q - *p.trackers[u].position_m));
  }
  if (spread > 0 && (size < spread / 20.0 || size > 1000.0 * spread))
    p.warnings.push_back("spacecraft.mesh_unit: the mesh is " + metres(size) + " m across in \"" +
                         sc.mesh_unit + "\", but the apertures are " + metres(spread) +
                         " m apart: a wrong mesh_unit (mm, cm, m, in)?");
}

// A mesh file of the spacecraft (the body's or a part's): hashed for the fingerprint and
// read once with CGAL; errors name `key`.
std::shared_ptr<const Structure> read_mesh(const std::string& path, double unit_m,
                                           const std::string& key, Problem& p,
                                           const InputLimits& limits) {
  try {
    // Read once for its hash and the size limit (a regular file within --max-input-mib)
    // before CGAL reads it.
    const std::string bytes = read_input_file(path, limits.max_file_bytes);
    p.input_files.push_back({key, path, sha256_hex(bytes)});
    return std::make_shared<const Structure>(Structure::read(path, unit_m));
  } catch (const StructureError& e) {
    throw InputError(key, e.what());
  } catch (const InputError& e) {
    throw InputError(key, e.what());
  }
}

double unit_of(const std::string& unit) {
  return unit == "mm" ? 1e-3 : unit == "cm" ? 1e-2 : unit == "in" ? 0.0254 : 1.0;
}

// The `mesh` and `mesh_unit` keys of a mesh's block (the body's, a part's): the file as
// resolved against the problem's folder, and its unit.
std::pair<std::string, std::string> mesh_keys(const ObjectReader& r,
                                              const std::string& base_directory) {
  const std::string given = as_string(r.require("mesh"), r.path_of("mesh"));
  if (given.empty()) throw InputError(r.path_of("mesh"), "must not be empty");
  return {resolve_path(given, base_directory), r.choice("mesh_unit", "m", {"m", "cm", "mm", "in"})};
}

// The name of part `i` (default P1, P2, ...), unique among the trackers, devices and parts.
std::string part_name(const ObjectReader& r, std::size_t i, const Problem& p,
                      const std::vector<PartDrive>& before) {
  const std::string name = r.string("name", "P" + std::to_string(i + 1));
  if (name.empty()) throw InputError(r.path_of("name"), "must not be empty");
  bool clash = false;
  for (const TrackerEntry& t : p.trackers) clash = clash || t.tracker.name == name;
  for (const DeviceEntry& d : p.devices) clash = clash || d.device.name == name;
  for (const PartDrive& d : before) clash = clash || d.name == name;
  if (clash)
    throw InputError(r.path_of("name"), "\"" + name +
                                            "\" is already the name of a tracker, a device or "
                                            "another part: names must be unique");
  return name;
}

// One entry of spacecraft.parts (docs/model.md 20): its mesh, axis, pivot, normal and law.
void read_part(const json& value, std::size_t i, Problem& p, const std::string& base_directory,
               const InputLimits& limits, Spacecraft& sc) {
  const ObjectReader r(
      value, join_path("spacecraft.parts", i),
      {"name", "mesh", "mesh_unit", "axis_body", "pivot_m", "normal_body", "law", "comment"});
  PartDrive drive;
  drive.name = part_name(r, i, p, p.flight.parts);
  SpacecraftPart part;
  std::tie(part.mesh_path, part.mesh_unit) = mesh_keys(r, base_directory);
  if (const json* v = r.find("axis_body")) drive.axis_B = read_vector(*v, r.path_of("axis_body"));
  if (const json* v = r.find("normal_body"))
    drive.normal0_B = read_vector(*v, r.path_of("normal_body"));
  if (std::abs(dot(drive.axis_B, drive.normal0_B)) > 1e-6)
    throw InputError(r.path_of("normal_body"),
                     "must be perpendicular to axis_body (within 1e-6): the cells' normal "
                     "turns about the axis, so it cannot have a component along it");
  if (const json* v = r.find("pivot_m")) part.pivot_m = read_position(*v, r.path_of("pivot_m"));
  if (const json* law = r.find("law")) {
    if (law->is_object()) {
      const ObjectReader lr(*law, r.path_of("law"), {"fixed_deg"});
      drive.fixed_rad = lr.number("fixed_deg", 0, Range::closed(-360, 360, "deg")) * kDeg;
      if (!lr.has("fixed_deg"))
        throw InputError(lr.path_of("fixed_deg"), "required key is missing");
    } else if (!law->is_string() || law->get<std::string>() != "sun_tracking") {
      throw InputError(r.path_of("law"),
                       "expected \"sun_tracking\" or {\"fixed_deg\": angle}, got " + show(*law));
    }
  }
  part.structure = read_mesh(part.mesh_path, unit_of(part.mesh_unit), r.path_of("mesh"), p, limits);
  sc.parts.push_back(std::move(part));
  p.flight.parts.push_back(std::move(drive));
}

// Each tracker's view of the fixed mesh and of every part, from its aperture.
void trackers_see(Problem& p, const Spacecraft& sc) {
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    TrackerEntry& e = p.trackers[t];
    const std::string at = join_path(join_path("trackers", t), "position_m");
    if (!e.position_m)
      throw InputError(at, std::string("needed with ") +
                               (sc.structure ? "spacecraft.mesh" : "spacecraft.parts") +
                               ": the centre of the tracker's aperture in body axes, m");
    const Vec3 q = *e.position_m;
    if (sc.structure && sc.structure->is_inside(q)) {
      char where[96];
      std::snprintf(where, sizeof where, "[%.4g, %.4g, %.4g]", q.x, q.y, q.z);
      throw InputError(at, std::string("the aperture ") + where +
                               " m lies inside the spacecraft's structure (the mesh is closed "
                               "there); put it on the outside of its face");
    }
    if (sc.structure)
      e.structure_view = std::make_shared<const Structure::View>(sc.structure->seen_from(q));
    for (std::size_t k = 0; k < sc.parts.size(); ++k) {
      const PartDrive& d = p.flight.parts[k];
      std::vector<double> angles;
      for (std::size_t i = 0; i < d.table_size(); ++i) angles.push_back(d.table_angle_rad(i));
      e.part_views.push_back(std::make_shared<const PartView>(
          sc.parts[k].structure, d.axis_B, sc.parts[k].pivot_m, angles, q, e.clearance_rad));
    }
  }
}

}  // namespace

// The `spacecraft` block: the mesh and the moving parts, read relative to the problem
// file's folder, and each tracker's view of them from its aperture.
void read_spacecraft(const json* value, Problem& p, const std::string& base_directory,
                     const InputLimits& limits) {
  if (!value) {
    for (std::size_t t = 0; t < p.trackers.size(); ++t)
      if (p.trackers[t].position_m)
        p.warnings.push_back(join_path(join_path("trackers", t), "position_m") +
                             ": has no effect without spacecraft.mesh");
    return;
  }
  const ObjectReader r(*value, "spacecraft", {"mesh", "mesh_unit", "parts", "comment"});
  Spacecraft sc;
  if (!r.has("mesh") && !r.has("parts"))
    throw InputError(r.path_of("mesh"),
                     "required key is missing (a spacecraft needs a mesh, its moving parts, or "
                     "both)");
  if (r.has("mesh")) {
    std::tie(sc.mesh_path, sc.mesh_unit) = mesh_keys(r, base_directory);
    sc.unit_m = unit_of(sc.mesh_unit);
    sc.structure = read_mesh(sc.mesh_path, sc.unit_m, r.path_of("mesh"), p, limits);
  }
  if (const json* parts = r.find("parts")) {  // docs/model.md 20
    if (!parts->is_array() || parts->empty())
      throw InputError(r.path_of("parts"),
                       "expected a list of parts, such as [{\"name\": "
                       "\"WING\", \"mesh\": \"wing.off\", ...}]");
    for (std::size_t i = 0; i < parts->size(); ++i)
      read_part((*parts)[i], i, p, base_directory, limits, sc);
  }
  trackers_see(p, sc);
  if (sc.structure) warn_units(p, sc);
  p.spacecraft = std::move(sc);
}

void write_spacecraft(const Problem& p, json& j) {
  if (!p.spacecraft) return;
  const Spacecraft& sc = *p.spacecraft;
  j["spacecraft"] = json::object();
  if (sc.structure) j["spacecraft"] = {{"mesh", sc.mesh_path}, {"mesh_unit", sc.mesh_unit}};
  if (sc.parts.empty()) return;
  json parts = json::array();
  for (std::size_t k = 0; k < sc.parts.size(); ++k) {
    const PartDrive& d = p.flight.parts[k];
    parts.push_back(
        {{"name", d.name},
         {"mesh", sc.parts[k].mesh_path},
         {"mesh_unit", sc.parts[k].mesh_unit},
         {"axis_body", vector_json(d.axis_B)},
         {"pivot_m", vector_json(sc.parts[k].pivot_m)},
         {"normal_body", vector_json(d.normal0_B)},
         {"law", d.fixed_rad ? json{{"fixed_deg", *d.fixed_rad / kDeg}} : json("sun_tracking")}});
  }
  j["spacecraft"]["parts"] = parts;
}

}  // namespace stplace
