#pragma once
// The orbit's derived figures that `check` prints (docs/model.md sections 4, 6 and 13):
// periods, secular J2 rates, the beta angle and the shadow fractions at the epoch, and
// the largest yaw of a yaw-steered flight (section 19).
#include <optional>

#include "stplace/model/dynamics/flight.hpp"

namespace stplace {

/// What `check` prints about the orbit (SI inside; rates rad/s).
struct OrbitSummary {
  double semi_major_axis_m = 0, eccentricity = 0, inclination_rad = 0, raan_rad = 0;
  double perigee_altitude_m = 0, apogee_altitude_m = 0;
  double keplerian_period_s = 0, nodal_period_s = 0;
  SecularRates rates;
  bool sun_synchronous = false;  ///< |dOmega/dt - 360 deg/yr| <= 0.005 deg/day
  double beta_rad = 0;           ///< at the epoch
  double eclipse_fraction = 0;   ///< first Keplerian period from the epoch, sampled every second
  double umbra_fraction = 0;     ///< the same period: in the umbra (= eclipse_fraction)
  double penumbra_fraction = 0;  ///< partly shadowed (conical model; 0 for the cylinder)
  double moon_illumination = 0;  ///< the Moon's illuminated fraction at the epoch
  /// With yaw steering (docs/model.md 19): the largest |psi| of the first Keplerian period,
  /// sampled every second as the eclipse is, rad, and when (s after the epoch).
  std::optional<double> largest_yaw_rad;
  double largest_yaw_at_s = 0;
};

OrbitSummary summarize_orbit(const FlightSetup& setup);

}  // namespace stplace
