#include "stplace/model/dynamics/slew_summary.hpp"

#include <algorithm>
#include <cstddef>

namespace stplace {

SlewSummary summarize_slews(const FlightSetup& setup) {
  SlewSummary out;
  const SlewLimits& limits = *setup.attitude.slew;
  const AttitudeProfile& a = setup.attitude;
  if (a.imaging) {
    out.retarget_rad = rotation_between(dcm_LB_imaging(-a.max_off_nadir_rad, 0),
                                        dcm_LB_imaging(a.max_off_nadir_rad, 0))
                           .angle_rad;
    out.retarget_s = SlewProfile(out.retarget_rad, limits).duration_s();
  }
  FlightSetup instant = setup;
  instant.attitude.slew.reset();
  Flight flight(instant, 0);
  FlightStep previous = flight.next();
  const auto steps = std::min<std::size_t>(
      instant.steps(), static_cast<std::size_t>(kSecondsPerDay / instant.step_s) + 1);
  for (std::size_t k = 1; k < steps; ++k) {
    const FlightStep s = flight.next();
    if (s.mode == AttitudeMode::sun_pointing && previous.mode != AttitudeMode::sun_pointing &&
        previous.mode != AttitudeMode::eclipse) {
      out.sun_turn_rad = rotation_between(previous.dcm_LB, s.dcm_LB).angle_rad;
      out.sun_turn_s = SlewProfile(*out.sun_turn_rad, limits).duration_s();
      break;
    }
    previous = s;
  }
  return out;
}

}  // namespace stplace
