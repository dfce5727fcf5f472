#pragma once
// The Sun's direction (MODEL.md section 3): geocentric unit vector in the
// inertial frame I (mean equator and equinox of date), the Sun taken as
// infinitely far, so the same from the satellite as from the Earth's centre.
#include "stplace/time.hpp"
#include "stplace/vec3.hpp"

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

  SunModel model() const { return model_; }

 private:
  SunModel model_;
  double paper_reference_days_ = 0.0;  ///< 21 March 00:00 UTC of the epoch's year, days since J2000
};

/// Right ascension of a direction in I, rad, in [0, 2 pi).
double right_ascension(Vec3 direction_I);
/// Declination of a direction in I, rad, in [-pi/2, pi/2].
double declination(Vec3 direction_I);

}  // namespace stplace
