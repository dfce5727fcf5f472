#pragma once
// A rigid part that turns about a body axis (docs/model.md 20: a solar array on its drive),
// seen from one tracker's aperture: at which of its tabulated drive angles it comes within
// the tracker's clearance cone. The angles are the drive's (stplace/model/dynamics/drive.hpp);
// what the part obstructs at each depends on the boresight, so the table is made for each
// placement, a bounding-cap test per angle first and the exact triangle test only near it.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "stplace/model/structure/structure.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

class PartView {
 public:
  /// `part`: its triangles at drive angle 0, body axes, m; it turns by each of `angles_rad`
  /// about the unit `axis` through `pivot_m`: X' = pivot + R(axis, phi) (X - pivot).
  /// `aperture_m`: the tracker's aperture (body, m), `clearance_rad` its clearance cone's
  /// half-angle. Triangles within kOwnMountDistance_m of the aperture at an angle are its
  /// mount and ignored there. Every angle's triangles are turned and culled once per
  /// aperture, at the first question (a command that asks none, such as check, pays
  /// nothing), so that a placement's table costs a dot product per triangle and angle.
  PartView(std::shared_ptr<const Structure> part, Vec3 axis, Vec3 pivot_m,
           const std::vector<double>& angles_rad, Vec3 aperture_m, double clearance_rad);

  /// For each tabulated angle, 1 where the part comes within the clearance cone of the unit
  /// boresight e (an angular distance from e to a triangle, seen from the aperture, below
  /// the clearance), else 0.
  std::vector<std::uint8_t> blocked(Vec3 e) const;
  /// The smallest angular distance from e to the part at tabulated angle `index`, rad (pi
  /// when every triangle is the mount); exact, without the culling.
  double angular_distance(Vec3 e, std::size_t index) const;
  std::size_t angle_count() const { return angles_.size(); }

 private:
  struct Seen {              ///< a triangle at one angle, relative to the aperture
    Vec3 a, b, c;            ///< m
    Vec3 centre;             ///< unit: its vertices' mean direction
    double cos_reach = 0;    ///< cos(angular radius + clearance), -2 when it reaches everywhere
    Vec3 u[3];               ///< the unit vertex directions
    Vec3 n[3];               ///< edge k's great circle (u[k], u[k+1]): unit u[k] x u[k+1]
    Vec3 from[3], to[3];     ///< n[k] x u[k] and u[k+1] x n[k]: e between the edge's ends
    double orientation = 0;  ///< sign of det(u): which side of the edges is inside
  };
  struct Cap {             ///< directions within `radius` of `centre`
    Vec3 centre{1, 0, 0};  ///< unit
    double radius = 0;     ///< rad; pi: everywhere, negative: none
    double cos_reach = 2;  ///< as Seen::cos_reach (2: nothing to reach)
  };
  /// A cap that holds every one of `caps` (their centres' mean direction).
  static Cap union_cap(const std::vector<Cap>& caps);
  /// Whether the cone of half-angle r (cos r, sin r; r under 90 deg) about e reaches the
  /// triangle: e inside it, within r of an edge's arc or of a vertex. No arc tangent.
  static bool reaches(const Seen& x, Vec3 e, double cos_r, double sin_r);
  /// Whether the part at angle i comes within r of e (the triangles' caps culled first;
  /// r at most the clearance plus a cell's radius, the widest the caps allow for).
  bool angle_reaches(std::size_t i, Vec3 e, double r) const;
  /// The cell of directions holding e, 4 deg (level 0) or 1 deg (level 1) square in
  /// azimuth and elevation: for each angle, 0 when no boresight in the cell is reached, 1
  /// when every one is, 2 when it depends on where in the cell (decided then for the
  /// boresight itself). Worked out the first time a boresight falls in the cell, kept for
  /// the next ones (the search returns to the same directions over and over); a 1-degree
  /// cell works out only the angles its 4-degree cell left undecided. The same verdicts
  /// either way.
  const std::vector<std::uint8_t>& cell_states(Vec3 e, int level) const;
  /// Turns every angle's triangles (turn_triangles) the first time it is called.
  void prepare() const;
  void turn_triangles() const;
  std::shared_ptr<const Structure> part_;
  Vec3 axis_, pivot_, aperture_;
  std::vector<double> angles_;
  double clearance_rad_ = 0;
  mutable std::once_flag prepared_;
  mutable std::vector<Seen> seen_;          ///< every angle's kept triangles, angle after angle
  mutable std::vector<std::size_t> first_;  ///< angle i's: seen_[first_[i] .. first_[i + 1])
  mutable std::vector<Cap> angle_caps_;     ///< angle i's triangles together
  mutable std::vector<Cap> group_caps_;     ///< angles 16 g .. 16 g + 15 together
  mutable std::mutex mutex_;  ///< guards cells_ (placements are tabled from any thread)
  mutable std::unordered_map<std::uint32_t, std::shared_ptr<const std::vector<std::uint8_t>>>
      cells_[2];  ///< cell_states of the coarse grid and the fine
};

/// The distance from p to the triangle (a, b, c), m (the closest point on it).
double distance_to_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c);

}  // namespace stplace
