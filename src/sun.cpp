#include "stplace/sun.hpp"

#include <cmath>

#include "stplace/constants.hpp"

namespace stplace {

SunEphemeris::SunEphemeris(SunModel model, const Epoch& epoch) : model_(model) {
  paper_reference_days_ = days_since_j2000(epoch.year, 3, 21, 0, 0, 0.0);
}

Vec3 SunEphemeris::direction_I(double days) const {
  if (model_ == SunModel::paper) {
    // The source method: a 365-day circle from 21 March, obliquity 23.5 deg.
    const double a = 2.0 * kPi * (days - paper_reference_days_) / 365.0;
    const double delta = 23.5 * kDeg;
    return {std::cos(a), std::sin(a) * std::cos(delta), std::sin(a) * std::sin(delta)};
  }
  // Astronomical Almanac, section C (low-precision Sun): n days from J2000.0,
  // mean longitude L, mean anomaly g, ecliptic longitude lambda, obliquity eps.
  const double n = days;
  const double L = 280.460 + 0.9856474 * n;
  const double g = (357.528 + 0.9856003 * n) * kDeg;
  const double sg = std::sin(g), cg = std::cos(g);
  const double lambda =
      (L + 1.915 * sg + 0.020 * (2.0 * sg * cg)) * kDeg;  // sin 2g = 2 sin g cos g
  // eps = eps0 + d with d = -4e-7 n deg, at most 2.6e-4 rad over 1950..2050: its sine and
  // cosine to second order in d (error below d^3/6 < 3e-12 rad) save two trigonometric calls.
  constexpr double kEps0 = 23.439 * kDeg;
  static const double kSinEps0 = std::sin(kEps0), kCosEps0 = std::cos(kEps0);
  const double d = -4e-7 * n * kDeg;
  const double sin_eps = kSinEps0 * (1.0 - 0.5 * d * d) + kCosEps0 * d;
  const double cos_eps = kCosEps0 * (1.0 - 0.5 * d * d) - kSinEps0 * d;
  const double sl = std::sin(lambda), cl = std::cos(lambda);
  return {cl, cos_eps * sl, sin_eps * sl};
}

double right_ascension(Vec3 d) {
  const double a = std::atan2(d.y, d.x);
  return a < 0 ? a + 2.0 * kPi : a;
}

double declination(Vec3 d) {
  return std::atan2(d.z, std::hypot(d.x, d.y));
}

}  // namespace stplace
