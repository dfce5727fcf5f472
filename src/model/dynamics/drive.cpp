#include "stplace/model/dynamics/drive.hpp"

#include <cmath>

#include "stplace/model/constants.hpp"

namespace stplace {

double PartDrive::table_angle_rad(std::size_t index) const {
  if (fixed_rad) return *fixed_rad;
  return 2.0 * kPi * static_cast<double>(index) / static_cast<double>(kDriveTableSize);
}

std::uint16_t PartDrive::table_index(double phi_rad) const {
  if (fixed_rad) return 0;
  const double n = static_cast<double>(kDriveTableSize);
  const double turns = phi_rad / (2.0 * kPi);
  const double nearest = std::round((turns - std::floor(turns)) * n);
  return static_cast<std::uint16_t>(static_cast<std::size_t>(nearest) % kDriveTableSize);
}

std::optional<double> sun_tracking_angle_rad(const PartDrive& d, Vec3 sun_B) {
  const Vec3 a = d.axis_B;
  const Vec3 s = sun_B - dot(sun_B, a) * a;
  if (norm(s) <= 1e-9) return std::nullopt;
  return std::atan2(dot(cross(d.normal0_B, s), a), dot(d.normal0_B, s));
}

Vec3 rotate_about(Vec3 v, Vec3 a, double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  return c * v + s * cross(a, v) + (1.0 - c) * dot(a, v) * a;
}

}  // namespace stplace
