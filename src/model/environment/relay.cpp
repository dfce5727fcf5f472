#include "stplace/model/environment/relay.hpp"

#include <algorithm>
#include <cmath>

namespace stplace {

Vec3 relay_position_I(double longitude_rad, double gmst_rad) {
  const double angle = longitude_rad + gmst_rad;
  return {kGeostationaryRadius_m * std::cos(angle), kGeostationaryRadius_m * std::sin(angle), 0.0};
}

bool segment_clears_sphere(Vec3 a_m, Vec3 b_m, double radius_m) {
  // The point of the segment nearest the centre: a + t (b - a), t = -a . (b - a) / |b - a|^2
  // clamped to [0, 1]; compared on squares.
  const Vec3 d = b_m - a_m;
  const double dd = dot(d, d);
  const double t = dd > 0 ? std::clamp(-dot(a_m, d) / dd, 0.0, 1.0) : 0.0;
  const Vec3 p = a_m + t * d;
  return dot(p, p) > radius_m * radius_m;
}

}  // namespace stplace
