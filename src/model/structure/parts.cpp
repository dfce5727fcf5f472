// Moving parts seen from an aperture (docs/model.md 20).
#include "stplace/model/structure/parts.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "stplace/model/constants.hpp"

namespace stplace {
namespace {

// The cells of cell_states: 0.5 deg square in azimuth and elevation; every direction of a
// cell lies within kCellRadius of its centre (the half-diagonal is 0.354 deg at most).
constexpr double kCellDeg = 0.5;
constexpr double kCellRadius = 0.36 * kDeg;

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
                   const std::vector<double>& angles_rad, Vec3 aperture_m, double clearance_rad)
    : part_(std::move(part)),
      axis_(axis),
      pivot_(pivot_m),
      aperture_(aperture_m),
      angles_(angles_rad),
      clearance_rad_(clearance_rad) {}

void PartView::prepare() const {
  std::call_once(prepared_, [this] { turn_triangles(); });
}

void PartView::turn_triangles() const {
  const Vec3 axis = axis_, pivot_m = pivot_, aperture_m = aperture_;
  const double clearance_rad = clearance_rad_;
  first_.push_back(0);
  for (double phi : angles_) {
    const double c = std::cos(phi), s = std::sin(phi);
    for (const auto& t : part_->triangles()) {
      Seen x;
      x.a = pivot_m + turned(t[0] - pivot_m, axis, c, s) - aperture_m;
      x.b = pivot_m + turned(t[1] - pivot_m, axis, c, s) - aperture_m;
      x.c = pivot_m + turned(t[2] - pivot_m, axis, c, s) - aperture_m;
      if (distance_to_triangle({0, 0, 0}, x.a, x.b, x.c) < kOwnMountDistance_m) continue;
      // A cap around the vertices' mean direction holds the triangle's directions when it
      // is under a hemisphere (such a cap is convex); wider, no culling.
      const Vec3 ua = normalized(x.a), ub = normalized(x.b), uc = normalized(x.c);
      const Vec3 sum = ua + ub + uc;
      double radius = kPi;
      if (norm(sum) > 1e-9) {
        x.centre = normalized(sum);
        radius = 0;
        for (const Vec3& u : {ua, ub, uc})
          radius = std::max(radius, std::atan2(norm(cross(u, x.centre)), dot(u, x.centre)));
      }
      // The widest cone asked about: the clearance plus a cell's radius (cell_states).
      const double reach = radius + clearance_rad + kCellRadius + 1e-9;  // never cull a hit
      x.cos_reach = radius >= 0.5 * kPi || reach >= kPi ? -2.0 : std::cos(reach);
      x.u[0] = ua, x.u[1] = ub, x.u[2] = uc;
      for (int k = 0; k < 3; ++k) {
        const Vec3 u = x.u[k], v = x.u[(k + 1) % 3];
        const Vec3 n = cross(u, v);
        x.n[k] = norm(n) > 0 ? normalized(n) : Vec3{};
        x.from[k] = cross(x.n[k], u);
        x.to[k] = cross(v, x.n[k]);
      }
      const double det = dot(ua, cross(ub, uc));
      x.orientation = det > 0 ? 1.0 : det < 0 ? -1.0 : 0.0;
      seen_.push_back(x);
    }
    first_.push_back(seen_.size());
  }
}

double PartView::angular_distance(Vec3 e, std::size_t index) const {
  prepare();
  double best = kPi;
  for (std::size_t k = first_[index]; k < first_[index + 1]; ++k) {
    const Seen& x = seen_[k];
    best = std::min(best, angular_distance_to_triangle(e, x.a, x.b, x.c));
    if (best == 0.0) break;
  }
  return best;
}

bool PartView::reaches(const Seen& x, Vec3 e, double cos_r, double sin_r) {
  if (x.orientation != 0.0) {  // inside: on the inner side of all three great circles
    bool inside = true;
    for (int k = 0; k < 3; ++k) inside = inside && x.orientation * dot(e, x.n[k]) >= 0.0;
    if (inside) return true;
  }
  for (int k = 0; k < 3; ++k) {
    if (dot(e, x.u[k]) > cos_r) return true;  // a vertex within r
    // The arc's nearest point is inside it when e lies between its ends around n; then the
    // distance to it is asin |e . n| (r is under 90 deg).
    if (dot(e, x.from[k]) >= 0.0 && dot(e, x.to[k]) >= 0.0 && std::abs(dot(e, x.n[k])) < sin_r)
      return true;
  }
  return false;
}

bool PartView::angle_reaches(std::size_t i, Vec3 e, double r) const {
  if (r <= 0) return false;
  if (r >= 0.5 * kPi) return angular_distance(e, i) < r;  // wider than the test's reach
  const double cos_r = std::cos(r), sin_r = std::sin(r);
  for (std::size_t k = first_[i]; k < first_[i + 1]; ++k) {
    const Seen& x = seen_[k];
    if (dot(e, x.centre) <= x.cos_reach) continue;  // no cone up to the widest reaches it
    if (reaches(x, e, cos_r, sin_r)) return true;
  }
  return false;
}

const std::vector<std::uint8_t>& PartView::cell_states(Vec3 e) const {
  const double cell = kCellDeg * kDeg;
  const double az = std::atan2(e.y, e.x), el = std::atan2(-e.z, std::hypot(e.x, e.y));
  const auto i_az = static_cast<std::uint32_t>(std::min(719.0, std::floor((az + kPi) / cell)));
  const auto i_el =
      static_cast<std::uint32_t>(std::min(359.0, std::floor((el + 0.5 * kPi) / cell)));
  const std::uint32_t key = i_az * 360 + i_el;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = cells_.find(key); it != cells_.end()) return *it->second;
  }
  // The cell's centre; every direction of the cell lies within kCellRadius of it.
  const double caz = -kPi + (i_az + 0.5) * cell, cel = -0.5 * kPi + (i_el + 0.5) * cell;
  const Vec3 centre{std::cos(cel) * std::cos(caz), std::cos(cel) * std::sin(caz), -std::sin(cel)};
  auto states = std::make_shared<std::vector<std::uint8_t>>(angle_count(), 0);
  for (std::size_t i = 0; i < angle_count(); ++i) {
    if (!angle_reaches(i, centre, clearance_rad_ + kCellRadius)) continue;  // clear throughout
    (*states)[i] = angle_reaches(i, centre, clearance_rad_ - kCellRadius) ? 1 : 2;
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  return *cells_.emplace(key, std::move(states)).first->second;
}

std::vector<std::uint8_t> PartView::blocked(Vec3 e) const {
  prepare();
  const std::vector<std::uint8_t>& states = cell_states(e);
  std::vector<std::uint8_t> out(angle_count(), 0);
  for (std::size_t i = 0; i < angle_count(); ++i)
    out[i] = states[i] == 2 ? (angle_reaches(i, e, clearance_rad_) ? 1 : 0) : states[i];
  return out;
}

}  // namespace stplace
