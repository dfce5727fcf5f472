#include "stplace/model/environment/sun.hpp"

#include <cmath>

#include "stplace/model/constants.hpp"

namespace stplace {

SunEphemeris::SunEphemeris(SunModel model, const Epoch& epoch) : model_(model) {
  paper_reference_days_ = days_since_j2000(epoch.year, 3, 21, 0, 0, 0.0);
  constexpr double kEps0 = 23.439 * kDeg;        // the almanac's obliquity at J2000
  sin_paper_obliquity_ = std::sin(23.5 * kDeg);  // the source's fixed 23.5 deg
  cos_paper_obliquity_ = std::cos(23.5 * kDeg);
  sin_eps0_ = std::sin(kEps0);
  cos_eps0_ = std::cos(kEps0);
}

SunEphemeris::LinearAngles SunEphemeris::linear_angles(double days) const {
  LinearAngles a;
  if (model_ == SunModel::paper) {
    a.L_rad = 2.0 * kPi * (days - paper_reference_days_) / 365.0;
    a.L_rate_rad_per_day = 2.0 * kPi / 365.0;
    return a;
  }
  a.L_rad = (280.460 + 0.9856474 * days) * kDeg;
  a.L_rate_rad_per_day = 0.9856474 * kDeg;
  a.g_rad = (357.528 + 0.9856003 * days) * kDeg;
  a.g_rate_rad_per_day = 0.9856003 * kDeg;
  return a;
}

double SunEphemeris::distance_au_at(double days) const {
  return distance_au(std::cos(linear_angles(days).g_rad));
}

Vec3 SunEphemeris::direction_I(double days) const {
  const LinearAngles a = linear_angles(days);
  return direction_I(days, std::cos(a.L_rad), std::sin(a.L_rad), std::cos(a.g_rad),
                     std::sin(a.g_rad));
}

double right_ascension(Vec3 d) {
  const double a = std::atan2(d.y, d.x);
  return a < 0 ? a + 2.0 * kPi : a;
}

double declination(Vec3 d) {
  return std::atan2(d.z, std::hypot(d.x, d.y));
}

}  // namespace stplace
