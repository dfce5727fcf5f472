#pragma once
// What the tracker kernels read and write, as plain arrays: the kernels are
// compiled once per instruction set (kernel_loops.hpp), and these types carry no
// inline code that one of those files could compile for its own CPU.
#include <cstddef>
#include <cstdint>

#include "stplace/model/environment/stars.hpp"
#include "stplace/model/kernels/kernels.hpp"

namespace stplace::kernels {

/// A history's step arrays (AttitudeHistory's, body axes, single precision).
struct HistoryView {
  const float *sun_x, *sun_y, *sun_z;        ///< unit Sun direction
  const float *nadir_x, *nadir_y, *nadir_z;  ///< unit nadir direction
  const float* inv_radius_per_m;             ///< 1 / |r|, 1/m
  const std::uint8_t* sun_can_blind;         ///< 1 unless eclipse hides the Sun
  std::size_t steps;
  /// The Moon from the satellite, zero where it cannot blind; its illuminated fraction
  /// (null when the history was flown without the Moon).
  const float *moon_x, *moon_y, *moon_z, *moon_illumination;
  const std::uint8_t* eclipse;  ///< 1 in the umbra (the devices' test)
  const std::uint8_t* mode;     ///< AttitudeMode (a panel's sums by mode)
};

HistoryView view_of(const AttitudeHistory& history);
/// Throws std::invalid_argument when `moon` but the history has no Moon.
void require_moon(const AttitudeHistory& history, bool moon);

/// A placement's tests as arrays (PlacementTests').
struct TestsView {
  const TrackerTest* tests;
  const std::uint8_t* limit_as_previous;  ///< 1: tracker t has tracker t - 1's Earth limits
  std::size_t count;
  bool moon = false, moon_phase = false, dark_limb = false;  ///< PlacementTests'
};

TestsView view_of(const PlacementTests& placement);

/// One tile of steps laid out for the map kernel: the step data copied
/// contiguously and padded to whole vectors of sixteen, with the Earth limit
/// cos(rho_E + extra) of the map's exclusion angles worked out once for every
/// direction. Padding steps neither blind nor block, and are out of the mask.
struct MapTile {
  static constexpr std::size_t kCapacity = kTileSteps;
  alignas(64) float sx[kCapacity], sy[kCapacity], sz[kCapacity];
  alignas(64) float nx[kCapacity], ny[kCapacity], nz[kCapacity];
  alignas(64) float cos_limit[kCapacity];                    ///< the lit limb's
  alignas(64) float cos_limit_dark[kCapacity];               ///< the dark limb's (dark_limb only)
  alignas(64) float sin_rho[kCapacity], cos_rho[kCapacity];  ///< the limb's angular radius
  alignas(64) float mx[kCapacity], my[kCapacity], mz[kCapacity];  ///< the Moon (moon only)
  alignas(64) float moon_illumination[kCapacity];
  alignas(64) std::int32_t can_blind[kCapacity];  ///< -1 unless eclipse hides the Sun
  alignas(64) std::int32_t mask[kCapacity];       ///< -1 where the gain mask is set
  TrackerTest test;                               ///< the map's exclusion angles
  bool moon = false, moon_phase = false, dark_limb = false;
  std::size_t steps = 0, padded = 0;

  explicit MapTile(const TrackerTest& exclusion) : test(exclusion) {}

  /// Steps [begin, end) of h (end - begin <= kCapacity).
  void fill(const AttitudeHistory& h, std::size_t begin, std::size_t end,
            const std::uint8_t* gain_mask);
};

/// The limb geometry of n steps by the kernels' expressions (the scalar ones, which
/// every instruction set matches): MapTile::fill's Earth limits (lit and dark),
/// sin rho_E and cos rho_E.
void scalar_earth_limits(const float* inv_radius_per_m, std::size_t n, const TrackerTest& c,
                         float* cos_limit, float* cos_limit_dark, float* sin_rho, float* cos_rho);

/// Per-direction counts of the map kernel.
struct DirectionCounts {
  std::uint32_t *sky, *sun, *earth, *masked, *moon;  ///< moon: null unless the map has the Moon
};

/// The view-factor table's two rows a radiator last read (ViewFactorLookup's), carried
/// from tile to tile: rows j and j + 1 interleaved, element 2i node (j, i) and 2i + 1 node
/// (j + 1, i); `pairs` builds them the first time any thread asks for them.
struct ViewFactorRows {
  const double* (*pairs)(std::size_t j);
  std::int32_t j = -1;
  const double* at = nullptr;
};

/// A radiator (docs/model.md 17): Sun-free where in eclipse, shaded (the ray row, null
/// without one) or d . S_B < sun_free_below; with view_factor, F summed as well.
struct RadiatorTest {
  double ax, ay, az, sun_free_below, earth_radius_m;
  const std::uint8_t* shaded;
  bool view_factor;
};

/// A relay antenna (up to kRelaysPerCall of its relays): linked where some relay i has a unit
/// direction (x[i], y[i], z[i] at step k: the history's columns of that relay) with d . u >=
/// cos_cone and no cut (cut[i] its ray row, or null).
inline constexpr std::size_t kRelaysPerCall = 8;  ///< RelayTest::relays at most
struct RelayTest {
  double ax, ay, az, cos_cone;
  /// The same test in single precision first: d's components as floats; d . u at or above
  /// `sure_linked` decides linked, below `sure_not` decides not, and only between them is
  /// the double test needed (the float dot is within 5e-7 of the double one; the margins
  /// are 1e-5).
  float fx, fy, fz, sure_linked, sure_not;
  std::size_t relays;
  std::size_t steps;  ///< the columns' length (the history's steps): how far to prefetch
  const float* const* x;
  const float* const* y;
  const float* const* z;
  const std::uint8_t* const* cut;
};

/// A solar panel fixed to the body: power max(0, d . S_B), 0 in eclipse or shaded; with
/// by_mode, the sums by attitude mode too.
struct PanelTest {
  double ax, ay, az;
  const std::uint8_t* shaded;
  bool by_mode;
};

/// What the device kernels add up on a tile. The sums are of the per-step values rounded
/// to multiples of kDeviceQuantum: exact, so any order (any lanes, any tiling) gives the
/// same bits.
struct DeviceTally {
  std::uint64_t good = 0;            ///< radiator: Sun-free; panel: sunlit steps
  double sum = 0;                    ///< radiator: F; panel: power
  double mode_sum[4] = {};           ///< panel: power by AttitudeMode
  std::uint64_t mode_steps[4] = {};  ///< panel: steps by AttitudeMode
};

/// The kernels of one instruction set. Every set makes the same decision at
/// every step: the same IEEE single-precision operations in the same order.
struct KernelTable {
  SimdPath path;
  /// Every tracker of `tests` on steps [begin, end): adds counts[t], writes c_k to
  /// coverage[0 .. end - begin), with at_least (zeroed) its bit rows, with sky_bits
  /// (zeroed) each tracker's sky as a bit row, and with causes (one tracker only)
  /// 1 Sun-blinded | 2 Earth-blocked a step.
  void (*placement)(const HistoryView& h, std::size_t begin, std::size_t end,
                    const TestsView& tests, std::uint8_t* coverage, TrackerCounts* counts,
                    bool sky_only, std::uint64_t* at_least, std::uint64_t* sky_bits,
                    std::uint8_t* causes);
  /// c_k bytes of tile steps [from, to) into at-least bit rows m = 1 .. T.
  void (*at_least_bits)(const std::uint8_t* coverage, std::size_t from, std::size_t to,
                        std::size_t T, std::uint64_t* at_least);
  /// Sets bit j % 64 of bits[j / 64] where x[j] <= limit, j < n (bits zeroed).
  void (*at_most_bits)(const float* x, std::size_t n, float limit, std::uint64_t* bits);
  /// The set bits of words[0 .. n) (POPCNT where the set has it).
  std::uint64_t (*count_bits)(const std::uint64_t* words, std::size_t n);
  /// Every direction over one map tile; masked counts only `with_mask`.
  void (*directions)(const MapTile& tile, bool with_mask, const float* dir_x, const float* dir_y,
                     const float* dir_z, std::size_t directions, const DirectionCounts& out);
  /// A radiator, a relay antenna or a fixed solar panel on steps [begin, end) of a tile
  /// (end - begin <= kTileSteps): adds to `tally`; the relay sets bit (k - begin) of
  /// `linked` (zeroed, kTileWords words) where it is linked. `rows`: the radiator's
  /// view-factor rows, updated.
  void (*radiator)(const HistoryView& h, std::size_t begin, std::size_t end,
                   const RadiatorTest& test, ViewFactorRows& rows, DeviceTally& tally);
  void (*relay)(const HistoryView& h, std::size_t begin, std::size_t end, const RelayTest& test,
                std::uint64_t* linked);
  void (*panel)(const HistoryView& h, std::size_t begin, std::size_t end, const PanelTest& test,
                DeviceTally& tally);
  /// The cube-map cell and sub-cell (stars.hpp) of C_JB e at `steps` steps: C_JB's element
  /// r of step k at dcm[r * stride + k], e = (e[0], e[1], e[2]) in body axes.
  void (*star_cells)(const double* dcm, std::size_t stride, std::size_t steps, const double* e,
                     std::uint32_t* cell, std::uint32_t* sub);
  /// The same cells, then StarField::Tables' state of each step's sub-cell into state[k]
  /// (0, 1, or 2: count), the cell into cell[k].
  void (*star_states)(const double* dcm, std::size_t stride, std::size_t steps, const double* e,
                      const std::uint32_t* slot, const std::uint64_t* fine, std::uint32_t* cell,
                      std::uint8_t* state);
};

/// The table the kernels now run on (dispatch.cpp's choice).
const KernelTable& active_kernels();

/// Each instruction set's table (kernels_<set>.cpp); only the scalar one exists
/// in a build without STPLACE_SIMD.
const KernelTable& scalar_kernels();
const KernelTable& sse2_kernels();
const KernelTable& avx2_kernels();
const KernelTable& avx512_kernels();

}  // namespace stplace::kernels
