#pragma once
// The Sun's direction (docs/model.md section 3): geocentric unit vector in the
// inertial frame I (mean equator and equinox of date), the Sun taken as
// infinitely far, so the same from the satellite as from the Earth's centre.
#include "stplace/model/time.hpp"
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

/// The astronomical unit, m (IAU 2012 B2).
inline constexpr double kAstronomicalUnit_m = 149597870700.0;

/// Right ascension of a direction in I, rad, in [0, 2 pi).
double right_ascension(Vec3 direction_I);
/// Declination of a direction in I, rad, in [-pi/2, pi/2].
double declination(Vec3 direction_I);

}  // namespace stplace
