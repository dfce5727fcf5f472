// The problem file's `spacecraft` block (docs/problem-files.md, docs/model.md 16): the mesh and
// each tracker's view of it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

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

}  // namespace

// The `spacecraft` block: the mesh, read relative to the problem file's folder, and each
// tracker's view of it from its aperture.
void read_spacecraft(const json* value, Problem& p, const std::string& base_directory,
                     const InputLimits& limits) {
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
  sc.mesh_path = resolve_path(given, base_directory);
  sc.mesh_unit = r.choice("mesh_unit", "m", {"m", "cm", "mm", "in"});
  sc.unit_m = sc.mesh_unit == "mm"   ? 1e-3
              : sc.mesh_unit == "cm" ? 1e-2
              : sc.mesh_unit == "in" ? 0.0254
                                     : 1.0;
  try {
    // Read once for its hash and the size limit (a regular file within --max-input-mib)
    // before CGAL reads it.
    const std::string bytes = read_input_file(sc.mesh_path, limits.max_file_bytes);
    p.input_files.push_back({r.path_of("mesh"), sc.mesh_path, sha256_hex(bytes)});
    sc.structure = std::make_shared<const Structure>(Structure::read(sc.mesh_path, sc.unit_m));
  } catch (const StructureError& e) {
    throw InputError(r.path_of("mesh"), e.what());
  } catch (const InputError& e) {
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
  warn_units(p, sc);
  p.spacecraft = std::move(sc);
}

void write_spacecraft(const Problem& p, json& j) {
  if (p.spacecraft)
    j["spacecraft"] = {{"mesh", p.spacecraft->mesh_path}, {"mesh_unit", p.spacecraft->mesh_unit}};
}

}  // namespace stplace
