#include "problem/readers.hpp"

#include <cmath>

#include "stplace/core/error.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/model/sensors/tracker.hpp"

namespace stplace {

Vec3 read_vector(const json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 3)
    throw InputError(path, "expected a vector [x, y, z], got " + show(value));
  Vec3 v{as_number(value[0], join_path(path, 0), Range::any()),
         as_number(value[1], join_path(path, 1), Range::any()),
         as_number(value[2], join_path(path, 2), Range::any())};
  const double length = norm(v);
  if (!(length > 1e-12) || !std::isfinite(length))
    throw InputError(path, "vector must be non-zero and finite, got " + show(value));
  return (1.0 / length) * v;
}

// A position [x, y, z] (not normalised), each finite; `unit` names it in messages.
Vec3 read_position(const json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 3)
    throw InputError(path, "expected a position [x, y, z] in m, got " + show(value));
  return {as_number(value[0], join_path(path, 0), Range::any()),
          as_number(value[1], join_path(path, 1), Range::any()),
          as_number(value[2], join_path(path, 2), Range::any())};
}

namespace {

Ring read_ring(const json& value, const std::string& path) {
  if (!value.is_array())
    throw InputError(path, "expected a list of [az_deg, el_deg] vertices, got " + show(value));
  Ring ring;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string at = join_path(path, i);
    if (!value[i].is_array() || value[i].size() != 2)
      throw InputError(at, "expected a vertex [az_deg, el_deg], got " + show(value[i]));
    ring.push_back({as_number(value[i][0], join_path(at, 0), Range::closed(-360, 360, "deg")),
                    as_number(value[i][1], join_path(at, 1), Range::closed(-90, 90, "deg"))});
  }
  // A closed ring (the last vertex repeats the first: the GeoJSON and CAD convention)
  // is the same ring.
  if (ring.size() >= 4 && ring.front() == ring.back()) ring.pop_back();
  return ring;
}

PolygonWithHoles read_polygon(const json& value, const std::string& path) {
  const ObjectReader r(value, path, {"outer", "holes"});
  PolygonWithHoles polygon;
  polygon.outer = read_ring(r.require("outer"), r.path_of("outer"));
  if (const json* holes = r.find("holes")) {
    if (!holes->is_array()) throw InputError(r.path_of("holes"), "expected a list of rings");
    for (std::size_t h = 0; h < holes->size(); ++h)
      polygon.holes.push_back(read_ring((*holes)[h], join_path(r.path_of("holes"), h)));
  }
  return polygon;
}

}  // namespace

Region read_region(const json& value, const std::string& path) {
  std::vector<PolygonWithHoles> polygons;
  if (value.is_array()) {
    if (value.empty()) throw InputError(path, "a list of polygons must not be empty");
    for (std::size_t i = 0; i < value.size(); ++i)
      polygons.push_back(read_polygon(value[i], join_path(path, i)));
  } else {
    polygons.push_back(read_polygon(value, path));
  }
  try {
    return Region(std::move(polygons));
  } catch (const RegionError& e) {
    throw InputError(e.where.empty() ? path : join_path(path, e.where), e.message);
  }
}

std::optional<GivenDirection> read_direction(const ObjectReader& r, const std::string& vector_key) {
  if (r.has(vector_key) && (r.has("az_deg") || r.has("el_deg")))
    throw InputError(r.path_of(vector_key),
                     "give either " + vector_key + " or az_deg/el_deg, not both");
  if (const json* v = r.find(vector_key))
    return GivenDirection{read_vector(*v, r.path_of(vector_key)), true};
  if (!r.has("az_deg") && !r.has("el_deg")) return std::nullopt;
  const double az =
      as_number(r.require("az_deg"), r.path_of("az_deg"), Range::closed(-360, 360, "deg"));
  const double el =
      as_number(r.require("el_deg"), r.path_of("el_deg"), Range::closed(-90, 90, "deg"));
  return GivenDirection{boresight_from_az_el(az * kDeg, el * kDeg), false};
}

}  // namespace stplace
