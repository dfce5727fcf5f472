#pragma once
// Sky maps: T_rel of one tracker over an az/el grid of boresights (and its Sun
// Earth and Moon fractions), or the gain of a redundancy term if it were put at each
// direction with the other trackers where they are. Same common random
// numbers as `evaluate`: each grid value is exactly what `evaluate` gives for
// that boresight.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/sensors/device.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/simulation/metrics.hpp"

namespace stplace {

struct SkyMapRequest {
  std::size_t tracker = 0;  ///< index into the trackers: its exclusion angles are used
  double grid_deg = 5;
  double az_min_deg = -180, az_max_deg = 180;  ///< az = min, min + D, ... below max
  double el_min_deg = -90, el_max_deg = 90;    ///< el = min, min + D, ... up to max included
  /// For a gain map: the term (at_least_m); the tracker counts as the candidate, the
  /// others stay where they are.
  std::optional<ObjectiveTerm> gain_term;
};

struct SkyMap {
  std::vector<double> az_deg, el_deg;  ///< the grid's axes
  /// Values by [i_az * el_deg.size() + i_el], each the mean over replications.
  std::vector<double> t_rel, sun_blinded, earth_blocked;
  std::vector<double> moon_blinded;  ///< 0 everywhere without a Moon test
  /// The tracker's star test (docs/model.md 21; empty without it): the fraction of steps
  /// with at least min_stars stars in its field. t_rel then counts the steps that see sky
  /// and have the stars.
  std::vector<double> stars;
  std::vector<double> gain;  ///< gain maps only: A_m with the candidate minus without
  std::string gain_term;     ///< "at_least_2", ...
  double gain_baseline = 0;  ///< A_m of the other trackers alone
  /// 1 where the spacecraft's structure obstructs the tracker's clearance cone (filled by
  /// apply_structure, figures.hpp; empty without a mesh). Gain is 0 there.
  std::vector<char> obstructed;
  std::size_t steps = 0, replications = 0;

  double at(const std::vector<double>& v, std::size_t i_az, std::size_t i_el) const {
    return v[i_az * el_deg.size() + i_el];
  }
};

/// A device's measures over an az/el grid of mounting directions (`map --device`, docs/model.md
/// 17): each value is what `evaluate` gives for the device mounted there.
struct DeviceSkyMap {
  std::vector<double> az_deg, el_deg;
  std::vector<DeviceField> fields;          ///< the device type's fields (device_fields)
  std::vector<std::vector<double>> layers;  ///< [field][i_az * el_deg.size() + i_el]
  std::size_t steps = 0, replications = 0;
  /// Where the ray from the device's position along the mapped axis meets the structure
  /// (apply_device_structure): 1 at every drive angle, 2 at some; empty: not worked out.
  std::vector<char> obstructed;

  /// The layer of `field` (one of `fields`).
  const std::vector<double>& layer(DeviceField field) const;
};

/// The grid of `request` (its tracker and gain term unused) for `device`; validated as
/// compute_sky_map does, at most 200 000 directions.
/// `first_field_only`: the layer of the device type's first field alone (the report's map;
/// a radiator's Sun-free fraction then skips the view factor, most of its cost).
DeviceSkyMap compute_device_map(const FlightSetup& flight, const Device& device,
                                const SkyMapRequest& request, int threads,
                                bool first_field_only = false);

/// Validates the request (grid in (0, 90], ranges inside [-360, 360] x [-90, 90],
/// at most 2 million directions; a gain term needs another tracker) and computes the map.
/// Throws InputError naming the option.
SkyMap compute_sky_map(const FlightSetup& flight, std::span<const Tracker> trackers,
                       const SkyMapRequest& request, int threads);

}  // namespace stplace
