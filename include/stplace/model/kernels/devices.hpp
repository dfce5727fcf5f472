#pragma once
// The devices of docs/model.md 17 on the steps of an attitude history: DeviceCounter sums a
// device's measures over a replication on the kernels' instruction set
// (src/model/kernels/device_loops.hpp), device_step decides one step alike.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "stplace/model/dynamics/history.hpp"
#include "stplace/model/sensors/device.hpp"

namespace stplace {

/// A relay antenna's linked steps and runs, carried from step to step: the steps linked,
/// the maximal linked runs begun, the longest unlinked run so far (the open one counted)
/// and the open one.
struct LinkRuns {
  std::uint64_t good = 0, contacts = 0, longest_gap = 0, open_gap = 0;
  bool was_linked = false;
  void step(bool linked) {
    good += linked;
    contacts += linked && !was_linked;
    open_gap = linked ? 0 : open_gap + 1;
    longest_gap = std::max(longest_gap, open_gap);
    was_linked = linked;
  }
  /// `n` steps at once (1..64), step i linked where bit i of `linked` is set (bits from n
  /// up ignored): what n calls of step() do, by word operations.
  void steps(std::uint64_t linked, unsigned n);
};

/// A device on steps [begin, end) of a history, in order: the sums of DeviceCounts, with
/// the relay's runs carried from one call to the next (feed a replication's tiles in order).
/// The tests run in the vector kernels (src/model/kernels/device_loops.hpp), in double
/// precision on every path; the sums are exact sums of each step's value rounded to a
/// multiple of kDeviceQuantum (2^-36), so any path, tiling or order gives the same bits.
class DeviceCounter {
 public:
  /// `sums` false: a radiator's view factor is not summed (DeviceCounts::sum stays 0; the
  /// optimiser's inner loop when no term needs it, the view factor being most of its cost),
  /// nor a fixed panel's power by attitude mode (mode_sum and mode_steps stay 0: no
  /// objective term reads them).
  DeviceCounter(const Device& device, double earth_radius_m, bool sums = true);
  void add(const AttitudeHistory& h, std::size_t begin, std::size_t end);
  /// One step decided elsewhere (the reference evaluation's device_step_reference).
  void add_step(const DeviceStep& step, AttitudeMode mode);
  /// The counts so far (the open gap counted in longest_gap).
  DeviceCounts result() const;

 private:
  Device device_;
  double earth_radius_m_;
  double sun_free_below_;  ///< radiator: Sun-free when d . S_B < -sin(margin)
  double cos_cone_;        ///< relay antenna
  bool sums_;
  DeviceCounts counts_;
  std::int64_t sum_q_ = 0;           ///< the sum in multiples of kDeviceQuantum
  std::int64_t mode_sum_q_[4] = {};  ///< solar panel: the same by AttitudeMode
  struct TableRows {                 ///< the radiator's view-factor rows last read
    std::int32_t j = -1;
    const double* pairs = nullptr;
  } rows_;
  std::vector<const float*> relay_x_, relay_y_, relay_z_;  ///< relay antenna: per call
  std::vector<const std::uint8_t*> relay_cut_;
  bool was_linked_ = false;
  std::uint64_t open_gap_ = 0;
  LinkRuns load_runs() const;
  void store_runs(const LinkRuns& runs);
  void add_turning_panel(const AttitudeHistory& h, std::size_t begin, std::size_t end);
};

/// Step k of h alone (DeviceCounter's decision, bit for bit). A radiator's F comes from
/// the table of ViewFactorLookup, as in DeviceCounter.
DeviceStep device_step(const AttitudeHistory& h, std::size_t k, const Device& device,
                       double earth_radius_m);

}  // namespace stplace
