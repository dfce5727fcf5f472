// The devices on a history (docs/model.md 17): DeviceCounter over the device kernels of
// device_loops.hpp, and device_step, the same decisions one step at a time.
#include "stplace/model/kernels/devices.hpp"

#include <algorithm>
#include <cmath>

#include "model/kernels/kernel_args.hpp"
#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/kernels/kernels.hpp"

namespace stplace {

static_assert(ViewFactorLookup::kRows == kViewFactorRows &&
                  ViewFactorLookup::kColumns == kViewFactorColumns,
              "the kernels read ViewFactorLookup's table");

namespace {

// The cosine below which the Sun is more than 90 deg + margin from the normal.
double sun_free_threshold(double margin_rad) {
  return -std::sin(margin_rad);
}

// The history's arrays as raw pointers for the scalar forms (device_step, a turning panel's
// loop), taken once a call so that a loop keeps them in registers; the vector kernels read
// kernels::HistoryView.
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

// Each device's test at step k for device_step (the vector kernels of device_loops.hpp make
// the same decisions by the same operations): the history's floats widened, in double.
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

namespace {

// The set bits of a word (SWAR: the baseline x86-64 this file is built for has no POPCNT,
// and GCC's builtin then calls a library routine).
std::uint64_t bit_count(std::uint64_t w) {
  w = w - ((w >> 1) & 0x5555555555555555ULL);
  w = (w & 0x3333333333333333ULL) + ((w >> 2) & 0x3333333333333333ULL);
  w = (w + (w >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
  return (w * 0x0101010101010101ULL) >> 56;
}

}  // namespace

void LinkRuns::steps(std::uint64_t linked, unsigned n) {
  const std::uint64_t valid = n >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << n) - 1;
  const std::uint64_t w = linked & valid;
  good += bit_count(w);
  // A contact begins where a step is linked and the one before it (the carried one for
  // bit 0) is not.
  const std::uint64_t before = (w << 1) | (was_linked ? 1u : 0u);
  contacts += bit_count(w & ~before);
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

// A ray row of the history at step 0 (null without the ray).
const std::uint8_t* ray_row(const AttitudeHistory& h, int ray) {
  return ray < 0 ? nullptr : h.ray_blocked.data() + static_cast<std::size_t>(ray) * h.part_stride;
}

// A tile's exact sum (a multiple of kDeviceQuantum, well under 2^27) in quanta.
std::int64_t in_quanta(double sum) {
  return static_cast<std::int64_t>(sum * (1.0 / kDeviceQuantum));
}

// One value rounded as the kernels round it (device_loops.hpp), in quanta.
std::int64_t value_in_quanta(double v) {
  return in_quanta((v + kDeviceQuantumRound) - kDeviceQuantumRound);
}

}  // namespace

void DeviceCounter::add(const AttitudeHistory& history, std::size_t begin, std::size_t end) {
  const kernels::KernelTable& kernel = kernels::active_kernels();
  const kernels::HistoryView h = kernels::view_of(history);
  const Vec3 a = device_.axis_B;
  counts_.steps += end - begin;
  switch (device_.type) {
    case DeviceType::radiator: {
      const kernels::RadiatorTest test{
          a.x,  a.y, a.z, sun_free_below_, earth_radius_m_, ray_row(history, device_.sun_ray),
          sums_};
      kernels::ViewFactorRows rows{view_factor_pairs, rows_.j, rows_.pairs};
      kernels::DeviceTally tally;
      kernel.radiator(h, begin, end, test, rows, tally);
      rows_ = {rows.j, rows.at};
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
      // The float test's margins (kernel_args.hpp): 20 times the float dot's error bound.
      const auto fa = [](double x) { return static_cast<float>(x); };
      std::uint64_t linked[kTileWords] = {};
      for (std::size_t i = 0; i < relay_x_.size(); i += kernels::kRelaysPerCall) {  // OR-ed
        const kernels::RelayTest test{a.x,
                                      a.y,
                                      a.z,
                                      cos_cone_,
                                      fa(a.x),
                                      fa(a.y),
                                      fa(a.z),
                                      fa(cos_cone_ + 1e-5),
                                      fa(cos_cone_ - 1e-5),
                                      std::min(kernels::kRelaysPerCall, relay_x_.size() - i),
                                      history.steps,
                                      relay_x_.data() + i,
                                      relay_y_.data() + i,
                                      relay_z_.data() + i,
                                      relay_cut_.data() + i};
        kernel.relay(h, begin, end, test, linked);
      }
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
      const kernels::PanelTest test{a.x, a.y, a.z, ray_row(history, device_.sun_ray), sums_};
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

}  // namespace stplace
