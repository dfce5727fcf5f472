#pragma once
// Physical constants and unit conversions (docs/model.md section 1). SI inside
// the program; degrees and km appear only at the edge (files, output).
#include <numbers>

namespace stplace {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDeg = kPi / 180.0;       ///< one degree in rad: x_deg * kDeg is rad
inline constexpr double kArcsec = kDeg / 3600.0;  ///< one arcsecond in rad
/// The whole sphere in square degrees: 4 pi (180 / pi)^2 = 41 252.96.
inline constexpr double kSphereDeg2 = 4.0 * kPi * (180.0 / kPi) * (180.0 / kPi);
inline constexpr double kKm = 1000.0;  ///< one km in m
inline constexpr double kSecondsPerDay = 86400.0;
inline constexpr double kJ2000JulianDate = 2451545.0;

/// The constants a problem file may override (`constants` block).
struct Constants {
  double earth_radius_m = 6378137.0;           ///< spherical Earth, WGS-84 equatorial radius
  double mu_m3_s2 = 3.986004418e14;            ///< EGM-96 / WGS-84 GM
  double j2 = 1.08262668e-3;                   ///< EGM-96 unnormalised J2
  double earth_rotation_rad_s = 7.2921150e-5;  ///< IERS nominal rotation rate
  double tropical_year_days = 365.2422;        ///< mean tropical year

  /// The node rate of a sun-synchronous orbit, rad/s (360 deg per tropical year).
  double sun_synchronous_rate_rad_s() const {
    return 2.0 * kPi / (tropical_year_days * kSecondsPerDay);
  }
};

}  // namespace stplace
