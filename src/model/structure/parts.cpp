// Moving parts seen from an aperture (docs/model.md 20).
#include "stplace/model/structure/parts.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "stplace/model/constants.hpp"

namespace stplace {
namespace {

// The cells of cell_states, square in azimuth and elevation: every direction of a cell
// lies within `radius` of its centre (the half-diagonal, largest at the equator).
struct CellGrid {
  double deg, radius;
};
constexpr CellGrid kGrids[] = {{4.0, 2.83 * kDeg}, {1.0, 0.71 * kDeg}};
constexpr int kFineGrid = 1;
constexpr double kCellRadius = kGrids[0].radius;  // the widest a cell asks about

// The angles whose caps are joined in one (cell_states skips such a group at once).
constexpr std::size_t kGroupAngles = 16;

// The cosine of the widest cone asked about, the clearance plus a cell's radius
// (cell_states), round a cap of `radius`: -2 when it reaches everywhere, 2 for an empty cap.
double cos_reach(double radius, double clearance_rad) {
  if (radius < 0) return 2.0;
  const double reach = radius + clearance_rad + kCellRadius + 1e-9;  // never cull a hit
  return reach >= kPi ? -2.0 : std::cos(reach);
}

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
  seen_.reserve(angles_.size() * part_->triangles().size());  // no regrowth: 7 MB an aperture
  angle_caps_.reserve(angles_.size());
  std::vector<Cap> members, group;  // one angle's triangles' caps; a group's angles' caps
  for (double phi : angles_) {
    members.clear();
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
      if (radius >= 0.5 * kPi) radius = kPi;  // no cap under a hemisphere: none at all
      x.cos_reach = cos_reach(radius, clearance_rad);
      members.push_back({x.centre, radius});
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
    angle_caps_.push_back(union_cap(members));
    angle_caps_.back().cos_reach = cos_reach(angle_caps_.back().radius, clearance_rad);
    group.push_back(angle_caps_.back());
    if (group.size() == kGroupAngles || angle_caps_.size() == angles_.size()) {
      group_caps_.push_back(union_cap(group));
      group_caps_.back().cos_reach = cos_reach(group_caps_.back().radius, clearance_rad);
      group.clear();
    }
  }
}

PartView::Cap PartView::union_cap(const std::vector<Cap>& caps) {
  // Every direction of cap k is within its radius of its centre, which is within
  // angle(centre, c_k) of the joint centre (the triangle inequality on the sphere).
  Vec3 sum{0, 0, 0};
  for (const Cap& c : caps)
    if (c.radius >= 0) sum = sum + c.centre;
  Cap out;
  out.radius = -1;  // empty
  if (norm(sum) <= 1e-9) {
    for (const Cap& c : caps) out.radius = std::max(out.radius, c.radius < 0 ? -1.0 : kPi);
    return out;
  }
  out.centre = normalized(sum);
  for (const Cap& c : caps)
    if (c.radius >= 0)
      out.radius = std::max(out.radius,
                            std::min(kPi, c.radius + std::atan2(norm(cross(c.centre, out.centre)),
                                                                dot(c.centre, out.centre))));
  return out;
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
  if (dot(e, angle_caps_[i].centre) <= angle_caps_[i].cos_reach) return false;
  const double cos_r = std::cos(r), sin_r = std::sin(r);
  for (std::size_t k = first_[i]; k < first_[i + 1]; ++k) {
    const Seen& x = seen_[k];
    if (dot(e, x.centre) <= x.cos_reach) continue;  // no cone up to the widest reaches it
    if (reaches(x, e, cos_r, sin_r)) return true;
  }
  return false;
}

const std::vector<std::uint8_t>& PartView::cell_states(Vec3 e, int level) const {
  const CellGrid& grid = kGrids[level];
  const double cell = grid.deg * kDeg;
  const double az = std::atan2(e.y, e.x), el = std::atan2(-e.z, std::hypot(e.x, e.y));
  const double az_cells = 360.0 / grid.deg, el_cells = 180.0 / grid.deg;
  const double i_az = std::min(az_cells - 1.0, std::floor((az + kPi) / cell));
  const double i_el = std::min(el_cells - 1.0, std::floor((el + 0.5 * kPi) / cell));
  const auto key = static_cast<std::uint32_t>(i_az * el_cells + i_el);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = cells_[level].find(key); it != cells_[level].end()) return *it->second;
  }
  // The cell's centre; every direction of the cell lies within its grid's radius of it.
  const double caz = -kPi + (i_az + 0.5) * cell, cel = -0.5 * kPi + (i_el + 0.5) * cell;
  const Vec3 centre{std::cos(cel) * std::cos(caz), std::cos(cel) * std::sin(caz), -std::sin(cel)};
  auto states = std::make_shared<std::vector<std::uint8_t>>(angle_count(), 0);
  // A fine cell lies inside its coarse cell: only the coarse cell's undecided angles are
  // worked out again.
  const std::vector<std::uint8_t>* coarse = level > 0 ? &cell_states(e, level - 1) : nullptr;
  for (std::size_t i = 0; i < angle_count(); ++i) {
    if (coarse) {
      if ((*coarse)[i] != 2) {
        (*states)[i] = (*coarse)[i];
        continue;
      }
    } else if (const Cap& g = group_caps_[i / kGroupAngles]; dot(centre, g.centre) <= g.cos_reach) {
      i = std::min(angle_count(), (i / kGroupAngles + 1) * kGroupAngles) - 1;  // all clear
      continue;
    }
    if (!angle_reaches(i, centre, clearance_rad_ + grid.radius)) continue;  // clear throughout
    (*states)[i] = angle_reaches(i, centre, clearance_rad_ - grid.radius) ? 1 : 2;
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  return *cells_[level].emplace(key, std::move(states)).first->second;
}

std::vector<std::uint8_t> PartView::blocked(Vec3 e) const {
  prepare();
  const std::vector<std::uint8_t>& states = cell_states(e, kFineGrid);
  std::vector<std::uint8_t> out(angle_count(), 0);
  for (std::size_t i = 0; i < angle_count(); ++i)
    out[i] = states[i] == 2 ? (angle_reaches(i, e, clearance_rad_) ? 1 : 0) : states[i];
  return out;
}

}  // namespace stplace
