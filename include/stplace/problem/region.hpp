#pragma once
// Allowed mounting regions: polygons with holes in the az/el plane, degrees
// (azimuth on the x axis, elevation on the y axis). CGAL does the geometry;
// it is confined to src/problem/region.cpp, so nothing else compiles its headers.
//
// Azimuth wraps: a polygon may use azimuths beyond +-180 deg (down to -360,
// up to 360) to cross the seam; a direction is tested at az, az - 360 and az + 360.
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace stplace {

using AzElPoint = std::array<double, 2>;  ///< {az_deg, el_deg}
using Ring = std::vector<AzElPoint>;

struct PolygonWithHoles {
  Ring outer;
  std::vector<Ring> holes;
};

/// Thrown by Region::Region for an invalid polygon; `where` is the path inside
/// the region ("outer", "holes.1", "2.outer", ...), for the loader to prefix.
struct RegionError {
  std::string where;
  std::string message;
};

class Region {
 public:
  /// Validates every polygon (>= 3 distinct vertices, finite, az in [-360, 360],
  /// el in [-90, 90], simple, non-zero area; holes simple, strictly inside the
  /// outer ring and not overlapping each other) and normalises orientation.
  /// Throws RegionError.
  explicit Region(std::vector<PolygonWithHoles> polygons);
  ~Region();
  Region(const Region&);
  Region& operator=(const Region&);

  /// Signed distance in degrees of the az/el plane from (az, el) to the region's
  /// boundary: negative inside, positive outside, continuous; the minimum over
  /// the azimuth shifts -360, 0, +360 and over the polygons.
  double signed_distance_deg(double az_deg, double el_deg) const;
  bool contains(double az_deg, double el_deg) const {
    return signed_distance_deg(az_deg, el_deg) <= 0.0;
  }
  /// Total area in the az/el plane, deg^2 (not the sky it covers: see solid_angle_deg2).
  double area_deg2() const;
  /// The solid angle of the directions inside, in square degrees of sky (the whole
  /// sphere is 41 253): the integral of cos(el) over the region, exact for its
  /// straight az/el edges (Green's theorem: minus the contour integral of sin(el) d az).
  double solid_angle_deg2() const;

  /// A point uniformly distributed over the region's area in the az/el plane
  /// (area-weighted over a constrained triangulation), from three uniforms in
  /// [0, 1). Azimuth as in the polygon (may lie beyond +-180 deg).
  AzElPoint sample(double u1, double u2, double u3) const;

  /// Bounding box {az_min, az_max, el_min, el_max}, deg.
  std::array<double, 4> bounds_deg() const;
  /// The point deepest inside the region (largest distance to its boundary in the
  /// az/el plane), deg: where a tracker given no boresight starts. A 64 x 64 grid over
  /// the bounds, then a compass search (eight directions) to 1e-4 deg; deterministic.
  AzElPoint deepest_point_deg() const;

  const std::vector<PolygonWithHoles>& polygons() const { return polygons_; }

 private:
  struct Impl;
  std::vector<PolygonWithHoles> polygons_;  ///< as validated, outer counter-clockwise
  std::shared_ptr<const Impl> impl_;
};

/// The solid angle of az/el polygons with holes, square degrees of sky (the integral of
/// cos(el) over them, exact for straight az/el edges).
double solid_angle_deg2(const std::vector<PolygonWithHoles>& polygons);

/// The part of `region` (of the whole az [-180, 180] x el [-90, 90] rectangle when null)
/// where margin(az_deg, el_deg) >= 0, as polygons with holes: the set where the margin
/// is negative is traced by marching squares on a grid of at most `step_deg` (the
/// margin interpolated linearly along each cell edge), and taken away from the region
/// with CGAL's Boolean set operations (exact constructions). Deterministic.
std::vector<PolygonWithHoles> clear_part(const Region* region,
                                         const std::function<double(double, double)>& margin,
                                         double step_deg);

}  // namespace stplace
