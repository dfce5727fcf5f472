#pragma once
// A geostationary data-relay satellite and the line of sight to it (docs/model.md 17):
// what the flight needs to put the direction to each relay into the history.
#include "stplace/model/vec3.hpp"

namespace stplace {

/// The geostationary radius of docs/model.md 17, m.
inline constexpr double kGeostationaryRadius_m = 42164.17e3;

/// One relay a relay antenna may link to: a geostationary satellite at a longitude, and
/// the grazing height its line of sight must clear. Each distinct one is a column of
/// the history (FlightSetup::relays): the direction to it does not depend on mountings.
struct RelaySite {
  double longitude_rad = 0;  ///< east positive
  double graze_m = 100e3;    ///< the line of sight stays above R_E + graze
  bool operator==(const RelaySite&) const = default;
};

/// The relay at `longitude_rad`, fixed in the Earth-fixed frame, in the model's inertial
/// frame (used as the true-of-date frame): R3(-GMST) (cos lon, sin lon, 0) 42164.17 km, m.
Vec3 relay_position_I(double longitude_rad, double gmst_rad);

/// Whether the segment from a to b (m, any frame centred on the Earth) stays farther than
/// radius_m from the centre everywhere: the line of sight of docs/model.md 17.
bool segment_clears_sphere(Vec3 a_m, Vec3 b_m, double radius_m);

}  // namespace stplace
