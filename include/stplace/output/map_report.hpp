#pragma once
// What `map` writes besides its picture: the grid as CSV and as JSON.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "stplace/simulation/skymap.hpp"

namespace stplace {

/// The contour levels a map of layer `what` draws unless told: 0.5, 0.8, 0.9 of T_rel (and
/// of the Sun and Earth fractions); none on a gain or a Moon map, whose scales differ.
std::vector<double> default_map_levels(const std::string& what);

/// `az_deg,el_deg,t_rel,sun_blinded,earth_blocked[,moon_blinded][,gain]`, one row a
/// direction, ordered by az then el; every number in the shortest form that reads back to
/// the same double. `moon`: the mapped tracker has a Moon test.
std::string sky_map_csv(const SkyMap& map, bool moon = false);

/// The grid's axes and values (index = i_az * len(el_deg) + i_el) for the named tracker.
nlohmann::json sky_map_json(const SkyMap& map, const std::string& tracker_name, bool moon = false);

/// `map --device`: `az_deg,el_deg,<the device's fields>`, one row a direction, as above.
std::string device_map_csv(const DeviceSkyMap& map);
/// The same grid as JSON, with the device's name and type.
nlohmann::json device_map_json(const DeviceSkyMap& map, const Device& device);

}  // namespace stplace
