#pragma once
// The Sun's direction (docs/model.md section 3): geocentric unit vector in the
// inertial frame I (mean equator and equinox of date), the Sun taken as
// infinitely far, so the same from the satellite as from the Earth's centre.
#include "stplace/model/constants.hpp"
#include "stplace/model/environment/time.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

enum class SunModel {
  almanac,  ///< Astronomical Almanac low-precision formula, ~0.01 deg over 1950..2050
  paper,    ///< the source method: 365-day year from 21 March 00:00 UTC, 23.5 deg obliquity
};

class SunEphemeris {
 public:
  /// `epoch` fixes the `paper` model's reference (21 March 00:00 UTC of the epoch's year).
  SunEphemeris(SunModel model, const Epoch& epoch);

  /// Unit vector to the Sun in I at `days_since_j2000` (UTC).
  Vec3 direction_I(double days_since_j2000) const;

  /// The model's angles that are linear in time, at `days_since_j2000`:
  /// almanac, the mean longitude L and the mean anomaly g; paper, the year
  /// angle 2 pi (d - d_21March) / 365 as L (g unused). rad and rad/day.
  struct LinearAngles {
    double L_rad = 0, L_rate_rad_per_day = 0;
    double g_rad = 0, g_rate_rad_per_day = 0;
  };
  LinearAngles linear_angles(double days_since_j2000) const;
  /// The same direction from cos/sin of those angles (a stepper supplies them
  /// without per-step trigonometry, see phase.hpp); `days_since_j2000` for the
  /// slowly drifting obliquity.
  Vec3 direction_I(double days_since_j2000, double cos_L, double sin_L, double cos_g,
                   double sin_g) const;
  /// The same, each model alone (no branch: the history build's vector loop).
  Vec3 almanac_direction_I(double days_since_j2000, double cos_L, double sin_L, double cos_g,
                           double sin_g) const;
  Vec3 paper_direction_I(double cos_L, double sin_L) const {
    return {cos_L, sin_L * cos_paper_obliquity_, sin_L * sin_paper_obliquity_};
  }

  /// The Sun's distance, au: almanac 1.00014 - 0.01671 cos g - 0.00014 cos 2g (g the
  /// mean anomaly, from its cosine); paper 1 (docs/model.md section 13).
  double distance_au(double cos_g) const;
  double distance_au_at(double days_since_j2000) const;

  SunModel model() const { return model_; }

 private:
  SunModel model_;
  double sin_eps0_ = 0, cos_eps0_ = 1;                        ///< of the almanac's 23.439 deg
  double sin_paper_obliquity_ = 0, cos_paper_obliquity_ = 1;  ///< of the paper's 23.5 deg
  double paper_reference_days_ = 0.0;  ///< 21 March 00:00 UTC of the epoch's year, days since J2000
};

// Inline: the history build calls them at every step (docs/performance.md).
inline double SunEphemeris::distance_au(double cos_g) const {
  if (model_ == SunModel::paper) return 1.0;
  return 1.00014 - 0.01671 * cos_g - 0.00014 * (2.0 * cos_g * cos_g - 1.0);
}

inline Vec3 SunEphemeris::direction_I(double n, double cL, double sL, double cg, double sg) const {
  return model_ == SunModel::paper ? paper_direction_I(cL, sL)
                                   : almanac_direction_I(n, cL, sL, cg, sg);
}

inline Vec3 SunEphemeris::almanac_direction_I(double n, double cL, double sL, double cg,
                                              double sg) const {
  // Ecliptic longitude lambda = L + q, q = 1.915 sin g + 0.020 sin 2g deg (|q| < 0.034 rad):
  // cos/sin q by Taylor series to q^9 (remainder < 1e-20), then the angle sum.
  const double q = (1.915 * sg + 0.020 * (2.0 * sg * cg)) * kDeg;
  const double q2 = q * q;
  constexpr double s3 = -1.0 / 6, s5 = 1.0 / 120, s7 = -1.0 / 5040, s9 = 1.0 / 362880;
  constexpr double c2 = -1.0 / 2, c4 = 1.0 / 24, c6 = -1.0 / 720, c8 = 1.0 / 40320;
  const double sq = q * (1.0 + q2 * (s3 + q2 * (s5 + q2 * (s7 + q2 * s9))));
  const double cq = 1.0 + q2 * (c2 + q2 * (c4 + q2 * (c6 + q2 * c8)));
  const double sl = sL * cq + cL * sq, cl = cL * cq - sL * sq;
  // Obliquity eps = 23.439 - 4e-7 n deg: the drift d is below 1.3e-4 rad within 1950..2050,
  // so cos/sin(eps0 + d) to second order in d (error < 4e-13).
  const double d = -4e-7 * n * kDeg;
  const double sin_eps = sin_eps0_ * (1.0 - 0.5 * d * d) + cos_eps0_ * d;
  const double cos_eps = cos_eps0_ * (1.0 - 0.5 * d * d) - sin_eps0_ * d;
  return {cl, cos_eps * sl, sin_eps * sl};
}

/// The astronomical unit, m (IAU 2012 B2).
inline constexpr double kAstronomicalUnit_m = 149597870700.0;

/// Right ascension of a direction in I, rad, in [0, 2 pi).
double right_ascension(Vec3 direction_I);
/// Declination of a direction in I, rad, in [-pi/2, pi/2].
double declination(Vec3 direction_I);

}  // namespace stplace
