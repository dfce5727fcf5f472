#pragma once
// The flight and trackers every benchmark measures: the default problem's
// 500 km SSO (LTAN 10:30, node 337.86 deg) with retargeting, and its three heads.
#include <cstddef>
#include <vector>

#include "stplace/flight.hpp"
#include "stplace/orbit.hpp"
#include "stplace/tracker.hpp"

namespace stplace::bench {

inline FlightSetup default_flight(std::size_t steps, double step_s = 10) {
  FlightSetup f;
  f.epoch = parse_epoch("2026-03-21T00:00:00Z");
  const double r = f.constants.earth_radius_m + 500e3;
  f.elements = elements_from_radii(r, r);
  f.elements.inclination_rad = sun_synchronous_inclination(r, 0, f.constants);
  f.elements.raan_rad = 337.856 * kDeg;
  f.step_s = step_s;
  f.duration_s = static_cast<double>(steps) * step_s;
  f.replications = 2;
  return f;
}

inline std::vector<Tracker> three_trackers() {
  return {{"ST1", boresight_from_az_el(-90 * kDeg, 20 * kDeg), 35 * kDeg, 20 * kDeg, 0},
          {"ST2", boresight_from_az_el(-40 * kDeg, 40 * kDeg), 35 * kDeg, 20 * kDeg, 0},
          {"ST3", boresight_from_az_el(-140 * kDeg, 40 * kDeg), 35 * kDeg, 20 * kDeg, 0}};
}

}  // namespace stplace::bench
