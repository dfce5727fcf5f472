#include "stplace/model/sensors/device.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>

#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/attitude.hpp"

namespace stplace {

std::string_view device_type_name(DeviceType type) {
  switch (type) {
    case DeviceType::radiator:
      return "radiator";
    case DeviceType::relay_antenna:
      return "relay_antenna";
    case DeviceType::solar_panel:
      return "solar_panel";
  }
  return "";
}

std::optional<DeviceType> parse_device_type(std::string_view name) {
  for (DeviceType t : {DeviceType::radiator, DeviceType::relay_antenna, DeviceType::solar_panel})
    if (device_type_name(t) == name) return t;
  return std::nullopt;
}

std::string_view device_field_name(DeviceField field) {
  switch (field) {
    case DeviceField::sun_free:
      return "sun_free";
    case DeviceField::earth_view_factor:
      return "earth_view_factor";
    case DeviceField::linked:
      return "linked";
    case DeviceField::contacts_per_orbit:
      return "contacts_per_orbit";
    case DeviceField::longest_gap_s:
      return "longest_gap_s";
    case DeviceField::power_factor:
      return "power_factor";
  }
  return "";
}

std::vector<DeviceField> device_fields(DeviceType type) {
  switch (type) {
    case DeviceType::radiator:
      return {DeviceField::sun_free, DeviceField::earth_view_factor};
    case DeviceType::relay_antenna:
      return {DeviceField::linked, DeviceField::contacts_per_orbit, DeviceField::longest_gap_s};
    case DeviceType::solar_panel:
      return {DeviceField::power_factor};
  }
  return {};
}

std::optional<DeviceField> parse_device_field(DeviceType type, std::string_view name) {
  for (DeviceField f : device_fields(type))
    if (device_field_name(f) == name) return f;
  return std::nullopt;
}

double plate_to_sphere_view_factor(double cos_phi, double H) {
  if (!(H > 1.0)) return std::numeric_limits<double>::quiet_NaN();
  cos_phi = std::clamp(cos_phi, -1.0, 1.0);
  // The sphere's angular radius alpha has sin alpha = 1 / H: the whole disc is in view
  // for phi <= 90 deg - alpha (cos phi >= 1 / H), none of it for phi >= 90 deg + alpha.
  const double inv_H = 1.0 / H;
  if (cos_phi >= inv_H) return cos_phi * inv_H * inv_H;
  if (cos_phi <= -inv_H) return 0.0;
  const double sin_phi = std::sqrt(1.0 - cos_phi * cos_phi);  // > 0: |cos phi| < 1 / H < 1
  const double s = std::sqrt(H * H - 1.0);
  const double a = std::min(1.0, s / (H * sin_phi));
  const double b = std::clamp(-s * cos_phi / sin_phi, -1.0, 1.0);
  const double c = std::sqrt(std::max(0.0, 1.0 - H * H * cos_phi * cos_phi));
  return 0.5 - std::asin(a) / kPi + (cos_phi * std::acos(b) - s * c) / (kPi * H * H);
}

namespace {

// plate_to_sphere_view_factor on a grid (ViewFactorLookup): the exact form costs an asin,
// an acos and three roots a step (about 70 ns here: 10 ms an evaluation of the default
// flight), the table a bilinear interpolation. 4096 x 2048 intervals: 1024 x 1024 was
// within 2.6e-5 at worst and moved evaluate's objective in its sixth decimal. Nodes: u = 1/H = j/kU
// (u = 0 is H infinite, F = 0; u = 1 the plate on the surface, (1 + c)/2) and c = cos phi = -1 +
// 2i/kC. Stored as pairs of rows: pairs(j)[2i] is node (j, i) and [2i + 1] node (j + 1, i), so
// the four corners of a cell are four consecutive doubles (one 32-byte load a step in the
// kernels, where four gathers cost 3 times as much). A pair is built the first time a flight
// needs it (a circular orbit needs a few), once for the process: every thread reads the same
// numbers, whichever built them.
class ViewFactorTable {
 public:
  static constexpr std::size_t kU = ViewFactorLookup::kRows, kC = ViewFactorLookup::kColumns;

  static ViewFactorTable& instance() {
    static ViewFactorTable table;
    return table;
  }
  // Rows j and j + 1 interleaved (j < kU), built if they are not yet.
  const double* pairs(std::size_t j) {
    std::call_once(once_[j], [&] {
      pairs_[j] = std::make_unique<double[]>(2 * (kC + 1));
      for (std::size_t i = 0; i <= kC; ++i) {
        pairs_[j][2 * i] = node(j, i);
        pairs_[j][2 * i + 1] = node(j + 1, i);
      }
    });
    return pairs_[j].get();
  }

 private:
  ViewFactorTable() : pairs_(kU), once_(kU) {}
  static double node(std::size_t j, std::size_t i) {
    const double u = static_cast<double>(j) / kU;
    const double c = -1.0 + 2.0 * static_cast<double>(i) / kC;
    return j == 0 ? 0.0 : j == kU ? 0.5 * (1.0 + c) : plate_to_sphere_view_factor(c, 1.0 / u);
  }
  std::vector<std::unique_ptr<double[]>> pairs_;
  std::vector<std::once_flag> once_;
};

}  // namespace

void ViewFactorLookup::load_rows(std::size_t j) {
  pairs_ = ViewFactorTable::instance().pairs(j), row_ = j;
}

const double* view_factor_pairs(std::size_t j) {
  return ViewFactorTable::instance().pairs(j);
}

DeviceStep device_step_reference(const FlightStep& s, const FlightSetup& setup,
                                 const Device& device) {
  const Vec3 d = device.axis_B;
  const double R_E = setup.constants.earth_radius_m;
  DeviceStep st;
  switch (device.type) {
    case DeviceType::radiator:
      st.good = s.eclipse || angle_between(d, s.sun_B) > 0.5 * kPi + device.sun_margin_rad ||
                (device.sun_ray >= 0 && s.ray_blocked[static_cast<std::size_t>(device.sun_ray)]);
      st.value = plate_to_sphere_view_factor(std::cos(angle_between(d, s.nadir_B)),
                                             norm(s.state_I.r_m) / R_E);
      break;
    case DeviceType::relay_antenna: {
      const double gmst = gmst_rad(setup.epoch.days_since_j2000 + s.t_s / kSecondsPerDay);
      const Mat3 dcm_il = dcm_IL(s.state_I);
      for (std::size_t i = 0; i < device.relays.size(); ++i) {
        const std::size_t j = device.relays[i];
        if (!device.relay_rays.empty() && device.relay_rays[i] >= 0 &&
            s.ray_blocked[static_cast<std::size_t>(device.relay_rays[i])])
          continue;  // the structure in the way (docs/model.md 20)
        const RelaySite& site = setup.relays.at(j);
        const Vec3 q = relay_position_I(site.longitude_rad, gmst);
        if (!segment_clears_sphere(s.state_I.r_m, q, R_E + site.graze_m)) continue;
        const Vec3 u_B = apply_transpose(s.dcm_LB, apply_transpose(dcm_il, q - s.state_I.r_m));
        if (angle_between(d, u_B) <= device.cone_half_angle_rad) st.good = true;
      }
      break;
    }
    case DeviceType::solar_panel: {
      // On a part: its normal turned by the step's drive angle, as the history keeps it.
      const Vec3 n = device.on_part
                         ? rotate_about(device.on_part->normal0_B, device.on_part->axis_B,
                                        static_cast<float>(s.part_angle_rad[device.part]))
                         : d;
      st.good = !s.eclipse;
      const bool shaded =
          device.sun_ray >= 0 && s.ray_blocked[static_cast<std::size_t>(device.sun_ray)];
      st.value = st.good && !shaded ? std::max(0.0, dot(n, s.sun_B)) : 0.0;
      break;
    }
  }
  return st;
}

}  // namespace stplace