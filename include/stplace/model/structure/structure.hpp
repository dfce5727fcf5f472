#pragma once
// The spacecraft's own structure (docs/model.md section 16): a triangle mesh in
// body axes, metres, and the angular distance from a tracker's boresight to it
// as seen from the tracker's aperture. The structure is fixed to the body, so
// whether it obstructs a field of view depends on the direction alone.
//
// CGAL (mesh files, the AABB tree, point-in-mesh) stays in structure.cpp.
#include <array>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "stplace/model/vec3.hpp"

namespace stplace {

/// A mesh that cannot be used: not found, not a mesh, no triangles, a non-finite
/// vertex. The message says which and where; the caller adds the key path.
class StructureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Triangles closer than this to an aperture are its own mount and ignored, m.
inline constexpr double kOwnMountDistance_m = 0.01;

class Structure {
 public:
  /// Reads an OFF, OBJ, STL or PLY file (by its extension) with CGAL; coordinates are
  /// multiplied by `unit_m` (0.001 for a millimetre CAD export). Polygonal faces are
  /// fan-triangulated; degenerate triangles (zero area) are dropped.
  static Structure read(const std::string& path, double unit_m = 1.0);
  /// From triangles given directly, body axes, m (tests, generated shapes).
  explicit Structure(const std::vector<std::array<Vec3, 3>>& triangles);
  ~Structure();
  Structure(Structure&&) noexcept;
  Structure& operator=(Structure&&) noexcept;

  std::size_t triangle_count() const;
  const std::vector<std::array<Vec3, 3>>& triangles() const;
  /// The bounding box, body axes, m: {min, max}.
  std::array<Vec3, 2> bounds_m() const;
  /// Whether the mesh is closed (every edge shared by two faces): only then has it an
  /// inside, and only then does is_inside() answer.
  bool is_closed() const;
  /// Whether p (body, m) lies strictly inside the closed mesh (false for an open one).
  bool is_inside(Vec3 p_m) const;
  /// The distance from p (body, m) to the nearest triangle, m.
  double distance_m(Vec3 p_m) const;
  /// Whether the half-line from `origin_m` (body, m) along the unit direction e meets a
  /// triangle (its edges count; exact predicates), triangles within `skip_m` of the origin
  /// left out (a device's own mount).
  bool ray_meets(Vec3 origin_m, Vec3 e, double skip_m) const;

  /// The structure seen from one aperture: what a tracker at p needs for every
  /// direction it is asked about (each triangle's projection on the unit sphere
  /// around p, prepared once). Cheap to query from several threads.
  class View {
   public:
    /// The smallest angle between the unit direction e (body) and any point X of a
    /// triangle, angle(e, X - p), rad; pi when no triangle is left (every one is
    /// within kOwnMountDistance_m of p). Exact: 0 when the ray along e meets a
    /// triangle, else the nearest projected edge on the outline as seen from p.
    double angular_distance(Vec3 e) const;
    Vec3 aperture_m() const { return p_; }
    /// Triangles left out as the aperture's own mount.
    std::size_t ignored_triangles() const { return ignored_; }

    struct Data;  ///< the kept edges and the mount's triangles (structure.cpp)

   private:
    friend class Structure;
    View(const Structure& s, Vec3 p_m);
    const Structure* structure_;
    Vec3 p_;
    std::shared_ptr<const Data> data_;
    std::size_t ignored_ = 0;
  };
  /// The view from aperture p (body, m); the structure must outlive it.
  View seen_from(Vec3 p_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Structure();
};

/// The exact angular distance from unit direction e to the triangle (a, b, c) seen from
/// the origin (a, b, c relative to the aperture), rad: 0 when e points into it, else the
/// nearest of its projected edges (great-circle arcs) or vertices. The building block of
/// Structure::View, public for its tests.
double angular_distance_to_triangle(Vec3 e, Vec3 a, Vec3 b, Vec3 c);

}  // namespace stplace
