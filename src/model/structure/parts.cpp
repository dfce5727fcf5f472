// Moving parts seen from an aperture (docs/model.md 20).
#include "stplace/model/structure/parts.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace stplace {
namespace {

constexpr double kPiRad = 3.14159265358979323846;

// v turned by phi about the unit axis a (Rodrigues), as the drive turns the part.
Vec3 turned(Vec3 v, Vec3 a, double c, double s) {
  return c * v + s * cross(a, v) + (1.0 - c) * dot(a, v) * a;
}

}  // namespace

double distance_to_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
  // The closest point by the triangle's Voronoi regions (Ericson, Real-Time Collision
  // Detection, 5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return norm(p - a);
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return norm(p - b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return norm(p - (a + (d1 / (d1 - d3)) * ab));
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return norm(p - c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return norm(p - (a + (d2 / (d2 - d6)) * ac));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return norm(p - (b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b)));
  const double denom = 1.0 / (va + vb + vc);
  return norm(p - (a + (vb * denom) * ab + (vc * denom) * ac));
}

PartView::PartView(std::shared_ptr<const Structure> part, Vec3 axis, Vec3 pivot_m,
                   std::vector<double> angles_rad, Vec3 aperture_m)
    : part_(std::move(part)),
      axis_(axis),
      pivot_(pivot_m),
      aperture_(aperture_m),
      angles_(std::move(angles_rad)) {
  // The bounding sphere: the box's centre and the farthest vertex from it.
  const std::array<Vec3, 2> box = part_->bounds_m();
  const Vec3 centre = 0.5 * (box[0] + box[1]);
  double radius = 0;
  for (const auto& t : part_->triangles())
    for (const Vec3& v : t) radius = std::max(radius, norm(v - centre));
  for (double phi : angles_) {
    const Vec3 d =
        pivot_ + turned(centre - pivot_, axis_, std::cos(phi), std::sin(phi)) - aperture_;
    const double distance = norm(d);
    cap_centre_.push_back(distance > 0 ? (1.0 / distance) * d : Vec3{1, 0, 0});
    cap_radius_.push_back(distance <= radius ? kPiRad : std::asin(radius / distance));
  }
}

double PartView::angular_distance(Vec3 e, std::size_t index) const {
  const double c = std::cos(angles_[index]), s = std::sin(angles_[index]);
  double best = kPiRad;
  for (const auto& t : part_->triangles()) {
    const Vec3 a = pivot_ + turned(t[0] - pivot_, axis_, c, s) - aperture_;
    const Vec3 b = pivot_ + turned(t[1] - pivot_, axis_, c, s) - aperture_;
    const Vec3 d = pivot_ + turned(t[2] - pivot_, axis_, c, s) - aperture_;
    if (distance_to_triangle({0, 0, 0}, a, b, d) < kOwnMountDistance_m) continue;
    best = std::min(best, angular_distance_to_triangle(e, a, b, d));
    if (best == 0.0) break;
  }
  return best;
}

std::vector<std::uint8_t> PartView::blocked(Vec3 e, double clearance_rad) const {
  std::vector<std::uint8_t> out(angles_.size(), 0);
  for (std::size_t i = 0; i < angles_.size(); ++i) {
    // Nowhere near the part's bounding cap: clear without a triangle test.
    const double to_centre = std::atan2(norm(cross(e, cap_centre_[i])), dot(e, cap_centre_[i]));
    if (to_centre - cap_radius_[i] >= clearance_rad) continue;
    out[i] = angular_distance(e, i) < clearance_rad ? 1 : 0;
  }
  return out;
}

}  // namespace stplace
