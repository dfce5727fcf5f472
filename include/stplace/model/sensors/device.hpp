#pragma once
// The satellite's other external devices (docs/model.md section 17): radiators, relay
// antennas and solar panels, mounted like a tracker and evaluated on the same flight.
// Nothing here depends on the trackers; a device's measures depend on its own mounting
// vector and on the history alone.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stplace/model/dynamics/drive.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/environment/relay.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

enum class DeviceType { radiator, relay_antenna, solar_panel };
/// "radiator", "relay_antenna", "solar_panel".
std::string_view device_type_name(DeviceType type);
std::optional<DeviceType> parse_device_type(std::string_view name);

/// What a device measures (docs/model.md 17): the fields of `evaluate --json` and the
/// objective terms "<device name>.<field>".
enum class DeviceField {
  sun_free,            ///< radiator: fraction of steps with no Sun on its face
  earth_view_factor,   ///< radiator: mean configuration factor to the Earth
  linked,              ///< relay antenna: fraction of steps linked to a relay
  contacts_per_orbit,  ///< relay antenna: maximal linked runs per Keplerian period
  longest_gap_s,       ///< relay antenna: the longest run without a link, s
  power_factor,        ///< solar panel: mean of max(0, d . S_B), 0 in eclipse
};
std::string_view device_field_name(DeviceField field);
/// The fields a device of `type` has, in output order.
std::vector<DeviceField> device_fields(DeviceType type);
/// The field named `name`, when a device of `type` has it.
std::optional<DeviceField> parse_device_field(DeviceType type, std::string_view name);

/// The configuration factor from a differential planar element to a sphere (Howell's
/// catalogue of radiation configuration factors, "plane element to sphere", the plate
/// tilted): H = |r| / R (> 1, the centre's distance in radii), cos_phi the cosine of the
/// angle between the plate's normal and the direction to the sphere's centre.
/// cos(phi) / H^2 with the whole disc in view, 0 with none of it, the partial-view form
/// between (docs/model.md 17).
double plate_to_sphere_view_factor(double cos_phi, double H);

/// plate_to_sphere_view_factor from a table, for the evaluations' inner loop: bilinear in
/// u = 1/H and cos phi on a 4096 x 2048 grid (within 1.7e-6 of the exact form at 200 000
/// random points with u in [0.1, 0.99], 3e-8 on average), each row (16 KiB) built once for
/// the process the first time a flight needs it. Keeps the two rows it last used.
class ViewFactorLookup {
 public:
  static constexpr std::size_t kRows = 4096, kColumns = 2048;  ///< intervals in u, cos phi

  /// F at cos phi and u = R / |r| (both clamped to their ranges).
  double operator()(double cos_phi, double inv_H) {
    const double fu = std::clamp(inv_H, 0.0, 1.0) * kRows;
    const std::size_t j = std::min(static_cast<std::size_t>(fu), kRows - 1);
    if (j != row_) load_rows(j);
    const double fc = (std::clamp(cos_phi, -1.0, 1.0) + 1.0) * (0.5 * kColumns);
    const std::size_t i = std::min(static_cast<std::size_t>(fc), kColumns - 1);
    const double wu = fu - static_cast<double>(j), wc = fc - static_cast<double>(i);
    const double* c = pairs_ + 2 * i;  // (j, i), (j + 1, i), (j, i + 1), (j + 1, i + 1)
    const double below = c[0] + wc * (c[2] - c[0]);
    const double above = c[1] + wc * (c[3] - c[1]);
    return below + wu * (above - below);
  }

 private:
  void load_rows(std::size_t j);  ///< rows j and j + 1, built if they are not yet
  std::size_t row_ = static_cast<std::size_t>(-1);
  const double* pairs_ = nullptr;  ///< rows j and j + 1 interleaved
};

/// Rows j and j + 1 of ViewFactorLookup's table interleaved (j < kRows): element 2i is the
/// node (u = j / kRows, cos phi = -1 + 2i / kColumns), 2i + 1 the node of row j + 1. Built
/// the first time any thread asks, once for the process (the device kernels read it).
const double* view_factor_pairs(std::size_t j);

/// A radiator, relay antenna or solar panel as evaluated (SI inside).
struct Device {
  std::string name;
  DeviceType type = DeviceType::radiator;
  Vec3 axis_B{0, 0, -1};      ///< unit mounting vector in body axes: the plate's outward normal,
                              ///< the antenna's steering axis
  double sun_margin_rad = 0;  ///< radiator: Sun-free when angle(d, S_B) > 90 deg + this
  /// Relay antenna: the relays it may link to, as indices into FlightSetup::relays.
  std::vector<std::size_t> relays;
  double cone_half_angle_rad = 0;  ///< relay antenna: the steering cone about axis_B
  /// Solar panel on a part (docs/model.md 20, `devices[].part`): its normal at step k is the
  /// part's turned normal R(a, phi_k) n0, phi_k the history's angle of part `part`; axis_B
  /// is then n0 (the normal at drive angle 0). Absent: fixed to the body.
  std::optional<PartDrive> on_part;
  std::size_t part = 0;  ///< index into FlightSetup::parts and the history's part columns
  /// With `devices[].position_m` (docs/model.md 20): the history's ray column towards the
  /// Sun (-1: none) and, parallel to `relays`, towards each relay; where the ray meets the
  /// structure a radiator or fixed panel is shaded (Sun-free, no power) and a link is cut.
  int sun_ray = -1;
  std::vector<int> relay_rays;
};

/// One device over one replication, counted in steps (sums of per-step values for the
/// means). Carried state for runs that cross tiles is in DeviceCounter
/// (stplace/model/kernels/devices.hpp).
struct DeviceCounts {
  std::uint64_t steps = 0;
  std::uint64_t good = 0;         ///< radiator: Sun-free steps; relay antenna: linked steps
  std::uint64_t contacts = 0;     ///< relay antenna: maximal linked runs (cut by the window or not)
  std::uint64_t longest_gap = 0;  ///< relay antenna: the longest run of unlinked steps
  double sum = 0;                 ///< radiator: sum of F; solar panel: sum of its power factor
  std::uint64_t sunlit = 0;       ///< solar panel: steps out of the umbra
  std::uint64_t mode_steps[4] = {};  ///< solar panel: steps per AttitudeMode
  double mode_sum[4] = {};           ///< solar panel: its power factor summed per AttitudeMode
};

/// One step's verdict for a device (the timeline's columns).
struct DeviceStep {
  bool good = false;  ///< radiator: Sun-free; relay antenna: linked
  double value = 0;   ///< radiator: F; solar panel: its power factor; relay antenna: 0
};

/// The plain form (the reference evaluation): docs/model.md 17 on one flight step in
/// double precision, angles rather than cosines, the relays' positions and lines of sight
/// from the step's state and GMST directly.
DeviceStep device_step_reference(const FlightStep& s, const FlightSetup& setup,
                                 const Device& device);

}  // namespace stplace
