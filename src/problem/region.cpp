// The only translation unit that includes CGAL (one kernel, here).
#include "stplace/problem/region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_triangulation_decomposition_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include "stplace/model/constants.hpp"

namespace stplace {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;
using Segment = Kernel::Segment_2;
using Polygon = CGAL::Polygon_2<Kernel>;

std::string point_text(const AzElPoint& p) {
  return "[" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + "]";
}

Polygon make_ring(const Ring& ring, const std::string& where) {
  if (ring.size() < 3)
    throw RegionError{where,
                      "a polygon needs at least 3 vertices, got " + std::to_string(ring.size())};
  Polygon polygon;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const AzElPoint& p = ring[i];
    const std::string at = where + "." + std::to_string(i);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
      throw RegionError{at, "vertex must be finite numbers"};
    if (p[0] < -360.0 || p[0] > 360.0)
      throw RegionError{at, "azimuth must be in [-360, 360] deg, got " + point_text(p)};
    if (p[1] < -90.0 || p[1] > 90.0)
      throw RegionError{at, "elevation must be in [-90, 90] deg, got " + point_text(p)};
    polygon.push_back(Point(p[0], p[1]));
  }
  if (!polygon.is_simple())
    throw RegionError{where,
                      "polygon is not simple (its edges cross or touch, or a vertex repeats)"};
  if (polygon.orientation() == CGAL::COLLINEAR || polygon.area() == 0.0)
    throw RegionError{where, "polygon has zero area"};
  if (polygon.orientation() == CGAL::CLOCKWISE) polygon.reverse_orientation();
  return polygon;
}

bool edges_cross(const Polygon& a, const Polygon& b) {
  for (auto ea = a.edges_begin(); ea != a.edges_end(); ++ea)
    for (auto eb = b.edges_begin(); eb != b.edges_end(); ++eb)
      if (CGAL::do_intersect(*ea, *eb)) return true;
  return false;
}

double min_squared_distance(const Polygon& ring, const Point& p) {
  double best = std::numeric_limits<double>::infinity();
  for (auto e = ring.edges_begin(); e != ring.edges_end(); ++e)
    best = std::min(best, CGAL::to_double(CGAL::squared_distance(p, *e)));
  return best;
}

}  // namespace

struct Region::Impl {
  struct Piece {
    Polygon outer;
    std::vector<Polygon> holes;
  };
  std::vector<Piece> pieces;
  struct Triangle {
    Point a, b, c;
  };
  std::vector<Triangle> triangles;  ///< the region's area, triangulated once at load
  std::vector<double> cumulative;   ///< cumulative triangle areas, deg^2
};

Region::Region(std::vector<PolygonWithHoles> polygons) : polygons_(std::move(polygons)) {
  if (polygons_.empty()) throw RegionError{"", "a region needs at least one polygon"};
  auto impl = std::make_shared<Impl>();
  for (std::size_t i = 0; i < polygons_.size(); ++i) {
    const std::string prefix = polygons_.size() > 1 ? std::to_string(i) + "." : "";
    Impl::Piece piece;
    piece.outer = make_ring(polygons_[i].outer, prefix + "outer");
    for (std::size_t h = 0; h < polygons_[i].holes.size(); ++h) {
      const std::string where = prefix + "holes." + std::to_string(h);
      Polygon hole = make_ring(polygons_[i].holes[h], where);
      for (auto v = hole.vertices_begin(); v != hole.vertices_end(); ++v)
        if (piece.outer.bounded_side(*v) != CGAL::ON_BOUNDED_SIDE)
          throw RegionError{where, "hole must lie strictly inside the outer ring"};
      if (edges_cross(hole, piece.outer))
        throw RegionError{where, "hole must lie strictly inside the outer ring"};
      for (std::size_t o = 0; o < piece.holes.size(); ++o) {
        const Polygon& other = piece.holes[o];
        if (edges_cross(hole, other) ||
            other.bounded_side(*hole.vertices_begin()) != CGAL::ON_UNBOUNDED_SIDE ||
            hole.bounded_side(*other.vertices_begin()) != CGAL::ON_UNBOUNDED_SIDE)
          throw RegionError{where, "hole overlaps hole " + std::to_string(o)};
      }
      hole.reverse_orientation();  // holes clockwise, the outer ring counter-clockwise
      piece.holes.push_back(std::move(hole));
    }
    // Keep the normalised orientation in the public copy too.
    auto to_ring = [](const Polygon& poly) {
      Ring ring;
      for (auto v = poly.vertices_begin(); v != poly.vertices_end(); ++v)
        ring.push_back({CGAL::to_double(v->x()), CGAL::to_double(v->y())});
      return ring;
    };
    polygons_[i].outer = to_ring(piece.outer);
    for (std::size_t h = 0; h < piece.holes.size(); ++h)
      polygons_[i].holes[h] = to_ring(piece.holes[h]);
    // Triangulate for area-weighted sampling (once, here: never in a hot loop).
    CGAL::Polygon_with_holes_2<Kernel> with_holes(piece.outer, piece.holes.begin(),
                                                  piece.holes.end());
    std::vector<Polygon> triangles;
    CGAL::Polygon_triangulation_decomposition_2<Kernel>()(with_holes,
                                                          std::back_inserter(triangles));
    for (const Polygon& t : triangles) {
      const double area = std::abs(CGAL::to_double(t.area()));
      if (t.size() != 3 || area <= 0) continue;
      impl->triangles.push_back({t[0], t[1], t[2]});
      impl->cumulative.push_back((impl->cumulative.empty() ? 0.0 : impl->cumulative.back()) + area);
    }
    impl->pieces.push_back(std::move(piece));
  }
  if (impl->triangles.empty()) throw RegionError{"", "region has no area to sample"};
  impl_ = std::move(impl);
}

Region::~Region() = default;
Region::Region(const Region&) = default;
Region& Region::operator=(const Region&) = default;

double Region::signed_distance_deg(double az_deg, double el_deg) const {
  double best = std::numeric_limits<double>::infinity();
  for (const double shift : {-360.0, 0.0, 360.0}) {
    const Point p(az_deg + shift, el_deg);
    for (const Impl::Piece& piece : impl_->pieces) {
      bool inside = piece.outer.bounded_side(p) != CGAL::ON_UNBOUNDED_SIDE;
      double d2 = min_squared_distance(piece.outer, p);
      for (const Polygon& hole : piece.holes) {
        if (hole.bounded_side(p) == CGAL::ON_BOUNDED_SIDE) inside = false;
        d2 = std::min(d2, min_squared_distance(hole, p));
      }
      const double d = std::sqrt(d2);
      best = std::min(best, inside ? -d : d);
    }
  }
  return best;
}

AzElPoint Region::sample(double u1, double u2, double u3) const {
  const std::vector<double>& cumulative = impl_->cumulative;
  const double target = u1 * cumulative.back();
  const auto index = static_cast<std::size_t>(
      std::upper_bound(cumulative.begin(), cumulative.end(), target) - cumulative.begin());
  const Impl::Triangle& t = impl_->triangles[std::min(index, cumulative.size() - 1)];
  // Uniform in a triangle: fold the unit square onto it.
  double s = u2, r = u3;
  if (s + r > 1.0) {
    s = 1.0 - s;
    r = 1.0 - r;
  }
  auto at = [&](int axis) {
    const double a = CGAL::to_double(t.a[axis]), b = CGAL::to_double(t.b[axis]),
                 c = CGAL::to_double(t.c[axis]);
    return a + s * (b - a) + r * (c - a);
  };
  return {at(0), at(1)};
}

std::array<double, 4> Region::bounds_deg() const {
  std::array<double, 4> box{
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const PolygonWithHoles& p : polygons_)
    for (const AzElPoint& v : p.outer) {
      box[0] = std::min(box[0], v[0]);
      box[1] = std::max(box[1], v[0]);
      box[2] = std::min(box[2], v[1]);
      box[3] = std::max(box[3], v[1]);
    }
  return box;
}

double Region::area_deg2() const {
  double area = 0;
  for (const Impl::Piece& piece : impl_->pieces) {
    area += CGAL::to_double(piece.outer.area());
    for (const Polygon& hole : piece.holes) area += CGAL::to_double(hole.area());  // negative
  }
  return area;
}

namespace {

// The contour integral of sin(el) d az around one ring, rad^2: along an edge el is
// linear in az, so each edge integrates in closed form; an edge of constant az adds 0.
double ring_sin_el_daz(const Ring& ring) {
  const double deg = kPi / 180.0;
  double sum = 0;
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const AzElPoint& a = ring[k];
    const AzElPoint& b = ring[(k + 1) % ring.size()];
    const double az0 = a[0] * deg, az1 = b[0] * deg, el0 = a[1] * deg, el1 = b[1] * deg;
    if (az1 == az0) continue;
    const double slope = (el1 - el0) / (az1 - az0);
    sum += std::abs(el1 - el0) < 1e-12 ? std::sin(el0) * (az1 - az0)
                                       : (std::cos(el0) - std::cos(el1)) / slope;
  }
  return sum;
}

}  // namespace

double solid_angle_deg2(const std::vector<PolygonWithHoles>& polygons) {
  double sr = 0;
  for (const PolygonWithHoles& poly : polygons) {
    sr += std::abs(ring_sin_el_daz(poly.outer));
    for (const Ring& hole : poly.holes) sr -= std::abs(ring_sin_el_daz(hole));
  }
  return sr * (180.0 / kPi) * (180.0 / kPi);
}

double Region::solid_angle_deg2() const {
  return stplace::solid_angle_deg2(polygons_);
}

namespace {

using ExactKernel = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactPolygon = CGAL::Polygon_2<ExactKernel>;
using ExactPolygonWithHoles = CGAL::Polygon_with_holes_2<ExactKernel>;
using ExactSet = CGAL::Polygon_set_2<ExactKernel>;

ExactPolygon exact_ring(const Ring& ring, CGAL::Orientation want) {
  ExactPolygon p;
  for (const AzElPoint& v : ring) p.push_back(ExactKernel::Point_2(v[0], v[1]));
  if (p.orientation() != want) p.reverse_orientation();
  return p;
}

Ring double_ring(const ExactPolygon& p) {
  Ring ring;
  for (auto v = p.vertices_begin(); v != p.vertices_end(); ++v)
    ring.push_back({CGAL::to_double(v->x()), CGAL::to_double(v->y())});
  return ring;
}

}  // namespace

namespace {

// The margin on the corners of a grid of cells over `box` (az min, max, el min, max, deg).
struct MarginGrid {
  std::array<double, 4> box;
  int na, ne;             ///< cells along az and el
  std::vector<double> f;  ///< the margin at corner (i, j): f[i * (ne + 1) + j]
  double az_at(int i) const { return box[0] + (box[1] - box[0]) * i / na; }
  double el_at(int j) const { return box[2] + (box[3] - box[2]) * j / ne; }
  double at(int i, int j) const { return f[static_cast<std::size_t>(i * (ne + 1) + j)]; }
};

MarginGrid margin_grid(const std::array<double, 4>& box,
                       const std::function<double(double, double)>& margin, double step_deg) {
  MarginGrid g{box,
               std::max(1, static_cast<int>(std::ceil((box[1] - box[0]) / step_deg))),
               std::max(1, static_cast<int>(std::ceil((box[3] - box[2]) / step_deg))),
               {}};
  g.f.resize(static_cast<std::size_t>((g.na + 1) * (g.ne + 1)));
  for (int i = 0; i <= g.na; ++i)
    for (int j = 0; j <= g.ne; ++j)
      g.f[static_cast<std::size_t>(i * (g.ne + 1) + j)] = margin(g.az_at(i), g.el_at(j));
  return g;
}

// The blocked set (margin < 0): whole blocked cells merged into runs along azimuth,
// and in each cell the contour crosses, the convex polygon of its blocked corners and
// the edge points where the interpolated margin is 0 (all on the cell's boundary, in
// order: always convex, the saddle joined through the middle).
std::vector<ExactPolygon> blocked_polygons(const MarginGrid& g) {
  const int na = g.na, ne = g.ne;
  auto az_at = [&](int i) { return g.az_at(i); };
  auto el_at = [&](int j) { return g.el_at(j); };
  auto at = [&](int i, int j) { return g.at(i, j); };
  std::vector<ExactPolygon> blocked;
  auto add = [&](const std::vector<std::array<double, 2>>& pts) {
    ExactPolygon p;
    for (const auto& q : pts) {
      const ExactKernel::Point_2 v(q[0], q[1]);
      if (p.is_empty() || (v != *(p.vertices_end() - 1) && v != *p.vertices_begin()))
        p.push_back(v);
    }
    if (p.size() >= 3 && p.is_simple() && p.area() != 0) {
      if (p.orientation() != CGAL::COUNTERCLOCKWISE) p.reverse_orientation();
      blocked.push_back(std::move(p));
    }
  };
  for (int j = 0; j < ne; ++j) {
    int run = -1;  // first cell of a run of wholly blocked cells
    for (int i = 0; i <= na; ++i) {
      const bool whole =
          i < na && at(i, j) < 0 && at(i + 1, j) < 0 && at(i + 1, j + 1) < 0 && at(i, j + 1) < 0;
      if (whole && run < 0) run = i;
      if (!whole && run >= 0) {
        add({{az_at(run), el_at(j)},
             {az_at(i), el_at(j)},
             {az_at(i), el_at(j + 1)},
             {az_at(run), el_at(j + 1)}});
        run = -1;
      }
      if (i == na || whole) continue;
      const std::array<std::array<double, 2>, 4> corner = {{{az_at(i), el_at(j)},
                                                            {az_at(i + 1), el_at(j)},
                                                            {az_at(i + 1), el_at(j + 1)},
                                                            {az_at(i), el_at(j + 1)}}};
      const std::array<double, 4> v = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
      if (v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[3] >= 0) continue;
      std::vector<std::array<double, 2>> pts;
      for (int k = 0; k < 4; ++k) {
        const int n = (k + 1) % 4;
        if (v[k] < 0) pts.push_back(corner[k]);
        if ((v[k] < 0) != (v[n] < 0)) {
          const double t = v[k] / (v[k] - v[n]);
          pts.push_back({corner[k][0] + t * (corner[n][0] - corner[k][0]),
                         corner[k][1] + t * (corner[n][1] - corner[k][1])});
        }
      }
      add(pts);
    }
  }
  return blocked;
}

// The region (or the box, without one) as an exact polygon set.
ExactSet region_set(const Region* region, const std::array<double, 4>& box) {
  ExactSet set;
  if (region) {
    for (const PolygonWithHoles& poly : region->polygons()) {
      ExactPolygonWithHoles p(exact_ring(poly.outer, CGAL::COUNTERCLOCKWISE));
      for (const Ring& h : poly.holes) p.add_hole(exact_ring(h, CGAL::CLOCKWISE));
      set.join(p);
    }
  } else {
    set.insert(exact_ring({{box[0], box[2]}, {box[1], box[2]}, {box[1], box[3]}, {box[0], box[3]}},
                          CGAL::COUNTERCLOCKWISE));
  }
  return set;
}

// A polygon set in double precision, polygon by polygon.
std::vector<PolygonWithHoles> polygons_of(const ExactSet& set) {
  std::vector<ExactPolygonWithHoles> pieces;
  set.polygons_with_holes(std::back_inserter(pieces));
  std::vector<PolygonWithHoles> out;
  for (const ExactPolygonWithHoles& p : pieces) {
    PolygonWithHoles q{double_ring(p.outer_boundary()), {}};
    for (auto h = p.holes_begin(); h != p.holes_end(); ++h) q.holes.push_back(double_ring(*h));
    out.push_back(std::move(q));
  }
  return out;
}

}  // namespace

std::vector<PolygonWithHoles> clear_part(const Region* region,
                                         const std::function<double(double, double)>& margin,
                                         double step_deg) {
  std::array<double, 4> box{-180, 180, -90, 90};
  if (region) box = region->bounds_deg();
  const std::vector<ExactPolygon> blocked = blocked_polygons(margin_grid(box, margin, step_deg));
  ExactSet set = region_set(region, box);
  if (!blocked.empty()) {
    ExactSet mask;
    mask.join(blocked.begin(), blocked.end());
    set.difference(mask);
  }
  return polygons_of(set);
}

AzElPoint Region::deepest_point_deg() const {
  const std::array<double, 4> b = bounds_deg();
  constexpr int kGrid = 64;
  AzElPoint best{0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3])};
  double depth = signed_distance_deg(best[0], best[1]);
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j) {
      const AzElPoint p{b[0] + (i + 0.5) / kGrid * (b[1] - b[0]),
                        b[2] + (j + 0.5) / kGrid * (b[3] - b[2])};
      const double d = signed_distance_deg(p[0], p[1]);
      if (d < depth) depth = d, best = p;
    }
  // The distance is continuous and piecewise smooth: a compass search polishes the grid's best.
  double step = std::max(b[1] - b[0], b[3] - b[2]) / kGrid;
  while (step > 1e-4) {
    bool moved = false;
    // Eight directions: the deepest point often sits on a ridge at 45 deg (two edges).
    for (const auto& [da, de] :
         {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}}) {
      const AzElPoint p{best[0] + da * step, best[1] + de * step};
      const double d = signed_distance_deg(p[0], p[1]);
      if (d < depth) depth = d, best = p, moved = true;
    }
    if (!moved) step *= 0.5;
  }
  return best;
}

}  // namespace stplace
