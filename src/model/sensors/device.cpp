#include "stplace/model/sensors/device.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>

#include "stplace/model/constants.hpp"
#include "model/kernels/kernel_args.hpp"
#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/kernels/kernels.hpp"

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
// 2i/kC. Rows are built the first time a flight needs them (a circular orbit needs two), each once
// for the process: every thread reads the same numbers, whichever built them.
class ViewFactorTable {
 public:
  static constexpr std::size_t kU = ViewFactorLookup::kRows, kC = ViewFactorLookup::kColumns;
  static_assert(kU == kViewFactorRows && kC == kViewFactorColumns, "one table for both forms");

  static ViewFactorTable& instance() {
    static ViewFactorTable table;
    return table;
  }
  // Row j, built if it is not yet (memory only for the rows a flight needs).
  const double* row(std::size_t j) {
    std::call_once(once_[j], [&] {
      rows_[j] = std::make_unique<double[]>(kC + 1);
      const double u = static_cast<double>(j) / kU;
      for (std::size_t i = 0; i <= kC; ++i) {
        const double c = -1.0 + 2.0 * static_cast<double>(i) / kC;
        rows_[j][i] = j == 0    ? 0.0
                      : j == kU ? 0.5 * (1.0 + c)
                                : plate_to_sphere_view_factor(c, 1.0 / u);
      }
    });
    return rows_[j].get();
  }

 private:
  ViewFactorTable() : rows_(kU + 1), once_(kU + 1) {}
  std::vector<std::unique_ptr<double[]>> rows_;
  std::vector<std::once_flag> once_;
};

// The cosine below which the Sun is more than 90 deg + margin from the normal.
double sun_free_threshold(double margin_rad) {
  return -std::sin(margin_rad);
}

// The history's arrays as raw pointers, taken once a call: the loops below then keep them in
// registers (through the AttitudeHistory, every store to the counter's state made the
// compiler load them again at every step: 5-10 % slower, docs/performance.md).
struct Columns {
  const float *sx, *sy, *sz, *nx, *ny, *nz, *inv_r, *rx, *ry, *rz;
  const std::uint8_t* eclipse;
  const AttitudeMode* mode;
  std::size_t stride;
  const std::uint8_t* rays;  ///< the devices' ray verdicts (docs/model.md 20)
  std::size_t ray_stride;

  bool ray_blocked(int ray, std::size_t k) const {
    return ray >= 0 && rays[static_cast<std::size_t>(ray) * ray_stride + k] != 0;
  }

  explicit Columns(const AttitudeHistory& h)
      : sx(h.sun_x.data()),
        sy(h.sun_y.data()),
        sz(h.sun_z.data()),
        nx(h.nadir_x.data()),
        ny(h.nadir_y.data()),
        nz(h.nadir_z.data()),
        inv_r(h.inv_radius_per_m.data()),
        rx(h.relay_x.data()),
        ry(h.relay_y.data()),
        rz(h.relay_z.data()),
        eclipse(h.eclipse.data()),
        mode(h.mode.data()),
        stride(h.relay_stride),
        rays(h.ray_blocked.data()),
        ray_stride(h.part_stride) {}
};

// Each device's test at step k, written once for the counter's loops and for device_step:
// the history's floats widened, every test in double.
inline double dot(Vec3 a, const float* x, const float* y, const float* z, std::size_t k) {
  return a.x * x[k] + a.y * y[k] + a.z * z[k];
}

inline bool radiator_sun_free(const Columns& h, std::size_t k, Vec3 axis, double sun_free_below) {
  return h.eclipse[k] || dot(axis, h.sx, h.sy, h.sz, k) < sun_free_below;
}

inline double radiator_view_factor(const Columns& h, std::size_t k, Vec3 axis, double R_E,
                                   ViewFactorLookup& view_factor) {
  return view_factor(dot(axis, h.nx, h.ny, h.nz, k), R_E * h.inv_r[k]);
}

inline bool relay_linked(const Columns& h, std::size_t k, Vec3 axis, const std::size_t* relays,
                         std::size_t n_relays, double cos_cone, const int* rays = nullptr) {
  bool linked = false;
  for (std::size_t i = 0; i < n_relays; ++i) {
    const std::size_t at = relays[i] * h.stride + k;
    const double ux = h.rx[at], uy = h.ry[at], uz = h.rz[at];
    // A hidden relay is stored as zero: not a unit vector; a ray through the structure
    // cuts the link (docs/model.md 20).
    linked |= (ux * ux + uy * uy + uz * uz > 0.5) &
              (axis.x * ux + axis.y * uy + axis.z * uz >= cos_cone) &
              !(rays && h.ray_blocked(rays[i], k));
  }
  return linked;
}

inline double panel_power(const Columns& h, std::size_t k, Vec3 axis) {
  const double p = std::max(0.0, dot(axis, h.sx, h.sy, h.sz, k));
  return h.eclipse[k] ? 0.0 : p;
}

// A panel's normal at step k of `history` (body, unit): its axis, or on a part (docs/model.md
// 20) the part's normal turned by the step's drive angle.
inline Vec3 panel_normal(const Device& d, const AttitudeHistory& history, std::size_t k) {
  if (!d.on_part) return d.axis_B;
  const double phi = history.part_angle_rad[d.part * history.part_stride + k];
  return rotate_about(d.on_part->normal0_B, d.on_part->axis_B, phi);
}

}  // namespace

void ViewFactorLookup::load_rows(std::size_t j) {
  ViewFactorTable& table = ViewFactorTable::instance();
  lo_ = table.row(j), hi_ = table.row(j + 1), row_ = j;
}

DeviceCounter::DeviceCounter(const Device& device, double earth_radius_m, bool sums)
    : device_(device),
      earth_radius_m_(earth_radius_m),
      sun_free_below_(sun_free_threshold(device.sun_margin_rad)),
      cos_cone_(std::cos(device.cone_half_angle_rad)),
      sums_(sums),
      relay_x_(device.relays.size()),
      relay_y_(device.relays.size()),
      relay_z_(device.relays.size()),
      relay_cut_(device.relays.size()) {}

void LinkRuns::steps(std::uint64_t linked, unsigned n) {
  const std::uint64_t valid = n >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << n) - 1;
  const std::uint64_t w = linked & valid;
  good += static_cast<std::uint64_t>(__builtin_popcountll(w));
  // A contact begins where a step is linked and the one before it (the carried one for
  // bit 0) is not.
  const std::uint64_t before = (w << 1) | (was_linked ? 1u : 0u);
  contacts += static_cast<std::uint64_t>(__builtin_popcountll(w & ~before));
  if (w == 0) {
    open_gap += n;
    longest_gap = std::max(longest_gap, open_gap);
    was_linked = false;
    return;
  }
  // The unlinked steps below the first linked one continue the open gap; then each run of
  // unlinked steps between linked ones is a closed gap; those above the last open a new one.
  const auto first = static_cast<unsigned>(__builtin_ctzll(w));
  longest_gap = std::max(longest_gap, open_gap + first);
  const auto last = 63u - static_cast<unsigned>(__builtin_clzll(w));
  std::uint64_t holes = ~w & (last == 63 ? ~std::uint64_t{0} : (std::uint64_t{1} << last) - 1);
  holes &= ~((std::uint64_t{1} << first) - 1);  // the zeros strictly between first and last
  while (holes) {
    const auto at = static_cast<unsigned>(__builtin_ctzll(holes));
    const std::uint64_t from = holes >> at;  // the run starts at bit 0; at < 63 here
    const auto length = static_cast<unsigned>(__builtin_ctzll(~from));  // ~from != 0: bit 63 clear
    longest_gap = std::max(longest_gap, std::uint64_t{length});
    holes &= ~(((std::uint64_t{1} << length) - 1) << at);
  }
  open_gap = n - 1 - last;
  longest_gap = std::max(longest_gap, open_gap);
  was_linked = open_gap == 0;
}

namespace {

kernels::DeviceColumns device_columns(const AttitudeHistory& h) {
  return {h.sun_x.data(),   h.sun_y.data(),   h.sun_z.data(),
          h.nadir_x.data(), h.nadir_y.data(), h.nadir_z.data(),
          h.inv_radius_per_m.data(), h.eclipse.data(),
          reinterpret_cast<const std::uint8_t*>(h.mode.data())};
}

// A ray row of the history at step 0 (null without the ray).
const std::uint8_t* ray_row(const AttitudeHistory& h, int ray) {
  return ray < 0 ? nullptr : h.ray_blocked.data() + static_cast<std::size_t>(ray) * h.part_stride;
}

const double* view_factor_row(std::size_t j) {
  return ViewFactorTable::instance().row(j);
}

// A tile's exact sum (a multiple of kDeviceQuantum, well under 2^27) in quanta.
std::int64_t in_quanta(double sum) {
  return static_cast<std::int64_t>(sum * (1.0 / kDeviceQuantum));
}

// One value rounded as the kernels round it (device_loops.hpp), in quanta.
std::int64_t value_in_quanta(double v) {
  constexpr double kMagic = 65536.0;  // 2^16: its ulp is kDeviceQuantum
  return in_quanta((v + kMagic) - kMagic);
}

}  // namespace

void DeviceCounter::add(const AttitudeHistory& history, std::size_t begin, std::size_t end) {
  const kernels::KernelTable& kernel = kernels::active_kernels();
  const kernels::DeviceColumns h = device_columns(history);
  const Vec3 a = device_.axis_B;
  counts_.steps += end - begin;
  switch (device_.type) {
    case DeviceType::radiator: {
      const kernels::RadiatorTest test{a.x, a.y, a.z, sun_free_below_, earth_radius_m_,
                                       ray_row(history, device_.sun_ray), sums_};
      kernels::ViewFactorRows rows{view_factor_row, rows_.j, rows_.lo, rows_.hi};
      kernels::DeviceTally tally;
      kernel.radiator(h, begin, end, test, rows, tally);
      rows_ = {rows.j, rows.lo, rows.hi};
      counts_.good += tally.good;
      sum_q_ += in_quanta(tally.sum);
      break;
    }
    case DeviceType::relay_antenna: {
      for (std::size_t i = 0; i < device_.relays.size(); ++i) {
        const std::size_t at = device_.relays[i] * history.relay_stride;
        relay_x_[i] = history.relay_x.data() + at, relay_y_[i] = history.relay_y.data() + at;
        relay_z_[i] = history.relay_z.data() + at;
        relay_cut_[i] =
            device_.relay_rays.empty() ? nullptr : ray_row(history, device_.relay_rays[i]);
      }
      const kernels::RelayTest test{a.x,           a.y,           a.z,
                                    cos_cone_,     relay_x_.size(), relay_x_.data(),
                                    relay_y_.data(), relay_z_.data(), relay_cut_.data()};
      std::uint64_t linked[kTileWords] = {};
      kernel.relay(h, begin, end, test, linked);
      LinkRuns runs = load_runs();
      for (std::size_t j = begin, w = 0; j < end; j += 64, ++w)
        runs.steps(linked[w], static_cast<unsigned>(std::min<std::size_t>(64, end - j)));
      store_runs(runs);
      break;
    }
    case DeviceType::solar_panel:
      if (device_.on_part) {
        add_turning_panel(history, begin, end);
        break;
      }
      const kernels::PanelTest test{a.x, a.y, a.z, ray_row(history, device_.sun_ray)};
      kernels::DeviceTally tally;
      kernel.panel(h, begin, end, test, tally);
      counts_.sunlit += tally.good;
      sum_q_ += in_quanta(tally.sum);
      for (int m = 0; m < 4; ++m) {
        mode_sum_q_[m] += in_quanta(tally.mode_sum[m]);
        counts_.mode_steps[m] += tally.mode_steps[m];
      }
      break;
  }
}

// A panel on a turning part: its normal turned at every step (docs/model.md 20), in scalar
// code (a rotation a step; a drive's panel is one device on one problem, not a search's).
void DeviceCounter::add_turning_panel(const AttitudeHistory& history, std::size_t begin,
                                      std::size_t end) {
  const Columns h(history);
  for (std::size_t k = begin; k < end; ++k) {
    const double p = h.ray_blocked(device_.sun_ray, k)
                         ? 0.0
                         : panel_power(h, k, panel_normal(device_, history, k));
    const auto m = static_cast<std::size_t>(h.mode[k]);
    const std::int64_t q = value_in_quanta(p);
    sum_q_ += q;
    mode_sum_q_[m] += q;
    ++counts_.mode_steps[m];
    counts_.sunlit += !h.eclipse[k];
  }
}

void DeviceCounter::add_step(const DeviceStep& st, AttitudeMode mode) {
  DeviceCounts& c = counts_;
  ++c.steps;
  const std::int64_t q = value_in_quanta(st.value);
  sum_q_ += q;
  switch (device_.type) {
    case DeviceType::radiator:
      c.good += st.good;
      break;
    case DeviceType::relay_antenna: {
      LinkRuns runs = load_runs();
      runs.step(st.good);
      store_runs(runs);
      break;
    }
    case DeviceType::solar_panel: {
      const auto m = static_cast<std::size_t>(mode);
      c.sunlit += st.good;
      ++c.mode_steps[m];
      mode_sum_q_[m] += q;
      break;
    }
  }
}

LinkRuns DeviceCounter::load_runs() const {
  return {counts_.good, counts_.contacts, counts_.longest_gap, open_gap_, was_linked_};
}

void DeviceCounter::store_runs(const LinkRuns& runs) {
  counts_.good = runs.good, counts_.contacts = runs.contacts;
  counts_.longest_gap = runs.longest_gap, open_gap_ = runs.open_gap, was_linked_ = runs.was_linked;
}

DeviceCounts DeviceCounter::result() const {
  DeviceCounts c = counts_;
  c.sum = static_cast<double>(sum_q_) * kDeviceQuantum;
  for (int m = 0; m < 4; ++m) c.mode_sum[m] = static_cast<double>(mode_sum_q_[m]) * kDeviceQuantum;
  return c;
}

DeviceStep device_step(const AttitudeHistory& history, std::size_t k, const Device& d,
                       double earth_radius_m) {
  const Columns h(history);
  DeviceStep st;
  switch (d.type) {
    case DeviceType::radiator: {
      ViewFactorLookup view_factor;
      st.good = radiator_sun_free(h, k, d.axis_B, sun_free_threshold(d.sun_margin_rad)) ||
                h.ray_blocked(d.sun_ray, k);
      st.value = radiator_view_factor(h, k, d.axis_B, earth_radius_m, view_factor);
      break;
    }
    case DeviceType::relay_antenna:
      st.good = relay_linked(h, k, d.axis_B, d.relays.data(), d.relays.size(),
                             std::cos(d.cone_half_angle_rad),
                             d.relay_rays.empty() ? nullptr : d.relay_rays.data());
      break;
    case DeviceType::solar_panel:
      st.good = !h.eclipse[k];
      st.value = h.ray_blocked(d.sun_ray, k) ? 0.0 : panel_power(h, k, panel_normal(d, history, k));
      break;
  }
  return st;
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
