#pragma once
// A rigid part that turns about a body axis (docs/model.md 20: a solar array on its drive),
// seen from one tracker's aperture: at which of its tabulated drive angles it comes within
// the tracker's clearance cone. The angles are the drive's (stplace/model/dynamics/drive.hpp);
// what the part obstructs at each depends on the boresight, so the table is made for each
// placement, a bounding-cap test per angle first and the exact triangle test only near it.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "stplace/model/structure/structure.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

class PartView {
 public:
  /// `part`: its triangles at drive angle 0, body axes, m; it turns by each of `angles_rad`
  /// about the unit `axis` through `pivot_m`: X' = pivot + R(axis, phi) (X - pivot).
  /// `aperture_m`: the tracker's aperture (body, m). Triangles within kOwnMountDistance_m of
  /// the aperture at an angle are its mount and ignored there.
  PartView(std::shared_ptr<const Structure> part, Vec3 axis, Vec3 pivot_m,
           std::vector<double> angles_rad, Vec3 aperture_m);

  /// For each tabulated angle, 1 where the part comes within `clearance_rad` of the unit
  /// boresight e (angular distance from e to a triangle, seen from the aperture, below
  /// clearance_rad), else 0.
  std::vector<std::uint8_t> blocked(Vec3 e, double clearance_rad) const;
  /// The smallest angular distance from e to the part at tabulated angle `index`, rad (pi
  /// when every triangle is the mount).
  double angular_distance(Vec3 e, std::size_t index) const;
  std::size_t angle_count() const { return angles_.size(); }

 private:
  std::shared_ptr<const Structure> part_;
  Vec3 axis_, pivot_, aperture_;
  std::vector<double> angles_;
  /// Per angle: the unit direction from the aperture to the part's bounding sphere's
  /// centre and the sphere's angular radius seen from there (pi when the aperture is in it).
  std::vector<Vec3> cap_centre_;
  std::vector<double> cap_radius_;
};

/// The distance from p to the triangle (a, b, c), m (the closest point on it).
double distance_to_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c);

}  // namespace stplace
