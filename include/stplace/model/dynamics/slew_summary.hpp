#pragma once
// The turns a user sizes the attitude control by (docs/model.md 14), what `check` and
// `evaluate` print about the slews: the widest retarget the imaging draw allows and the
// first turn into Sun pointing of replication 0, each with its rest-to-rest duration.
#include <optional>

#include "stplace/model/dynamics/flight.hpp"

namespace stplace {

struct SlewSummary {
  double retarget_rad = 0, retarget_s = 0;         ///< 2 x max off-nadir about pitch (imaging on)
  std::optional<double> sun_turn_rad, sun_turn_s;  ///< none when no such turn is flown
};

/// The summary of setup.attitude.slew (which must be set): the retarget from the profile,
/// the Sun-pointing turn from replication 0 flown without slews (the commanded attitudes'
/// angle), within its first day.
SlewSummary summarize_slews(const FlightSetup& setup);

}  // namespace stplace
