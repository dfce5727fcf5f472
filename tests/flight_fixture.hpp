#pragma once
// A FlightSetup for tests: 500 km circular, chosen inclination, J2 off unless asked.
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/orbit.hpp"

namespace stplace::testing {

inline FlightSetup circular_setup(double altitude_km, double inclination_deg, double raan_deg = 0) {
  FlightSetup f;
  f.epoch = parse_epoch("2026-03-21T00:00:00Z");
  const double r = f.constants.earth_radius_m + altitude_km * kKm;
  f.elements = elements_from_radii(r, r);
  f.elements.inclination_rad = inclination_deg * kDeg;
  f.elements.raan_rad = raan_deg * kDeg;
  f.duration_s = 86400;
  f.step_s = 10;
  f.replications = 4;
  return f;
}

/// Pure nadir pointing at every step.
inline void nadir_only(FlightSetup& f) {
  f.attitude.imaging = false;
  f.attitude.sun_pointing = false;
}

}  // namespace stplace::testing
