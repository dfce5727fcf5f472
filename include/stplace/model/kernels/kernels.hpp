#pragma once
// The tracker kernels' interface: the blinding tests of docs/model.md sections 7, 11 and
// 12 on the steps of an attitude history, one tracker, a whole placement or a grid of
// boresights at a time, and the star test's verdicts (section 21), on the instruction set
// the CPU has. The tests themselves are written once, in src/model/kernels/kernel_loops.hpp
// (and device_loops.hpp: the devices, the star test's cells); dispatch.cpp picks the path.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "stplace/model/dynamics/history.hpp"
#include "stplace/model/sensors/tracker.hpp"

namespace stplace {

/// The instruction set the tracker kernels run on. Every path makes the same
/// decision at every step (same IEEE operations in the same order, no FMA);
/// the choice changes only the speed. Default: the best the CPU has. The
/// environment variable STPLACE_KERNELS=scalar|sse2|avx2|avx512 caps it (an
/// unknown value: a message and exit status 2 at start-up).
enum class SimdPath { scalar, sse2, avx2, avx512 };
SimdPath simd_path();
/// The fastest path this CPU can run, at most STPLACE_KERNELS's (what simd_path()
/// starts as).
SimdPath best_simd_path();
/// Chooses a path (tests and benchmarks compare them); one the CPU lacks falls
/// back to the best it has. Returns the path now in use. Not for use while
/// kernels run on other threads.
SimdPath set_simd_path(SimdPath wanted);
/// "scalar", "sse2", "avx2" or "avx512" (AVX-512 F, BW and VL).
std::string_view simd_path_name(SimdPath path);
/// The path simd_path_name names `name`; none for any other text.
std::optional<SimdPath> simd_path_named(std::string_view name);

/// The most trackers a placement may have (the problem file's limit and the
/// kernels' own: their per-tracker counts have this many slots).
inline constexpr std::size_t kMaxTrackers = 64;

/// Steps per tile: what the streaming evaluations process at a time, so that a
/// tile of the history (29 bytes a step) and its flags stay in the L1 cache
/// while every tracker of a placement reads it.
inline constexpr std::size_t kTileSteps = 1024;
/// 64-bit words of one bit row of a tile (one bit a step).
inline constexpr std::size_t kTileWords = kTileSteps / 64;

/// The view-factor table's intervals (ViewFactorLookup): in u = 1/H and in cos phi.
inline constexpr std::size_t kViewFactorRows = 4096, kViewFactorColumns = 2048;
/// The devices' sums (a radiator's view factor, a panel's power) add each step's value
/// rounded to a multiple of this, 2^-36 (1.5e-11): exact sums, the same bits in any
/// order, on every path and tiling (docs/model.md 17).
inline constexpr double kDeviceQuantum = 0x1p-36;
/// How a value is rounded to kDeviceQuantum: (v + this) - this, to nearest (|v| < 2^16),
/// this being 2^16, whose ulp is the quantum.
inline constexpr double kDeviceQuantumRound = 0x1p16;

/// 1 where the tracker's star test passes at steps [begin, end) of h (rich[0 .. end -
/// begin)), 0 where it is star-poor (docs/model.md 21); the boresight in J2000 axes from
/// the history's star_dcm. Adds the star-poor steps to counts.star_poor, and with
/// `exact` each step's count to star_sum and star_min (every step counted; else only the
/// verdicts: the cube-map cells and the tables' states in the kernels' lanes, a count only
/// where they leave it open). `stars_out`, if given, gets each count (exact only). Needs
/// Tracker::stars.
void star_verdicts(const Tracker& tracker, const AttitudeHistory& h, std::size_t begin,
                   std::size_t end, std::uint8_t* rich, TrackerCounts& counts, bool exact,
                   int* stars_out = nullptr);

/// The test of one tracker on every step of `history`; writes 1/0 "sees sky"
/// per step into sky_out[0 .. steps) when sky_out is not null, and the causes
/// (1 Sun-blinded | 2 Earth-blocked | 4 Moon-blinded) into cause_out when that is not null.
///
/// Sun-blinded: e . S_B >= cos s, where the Sun can blind (not hidden by eclipse).
/// Earth-blocked: e . N_B > cos(rho_E + extra), rho_E = asin(min(1, (R_E + h_a)/|r|)),
/// computed as cos rho_E cos extra - sin rho_E sin extra (rho_E + extra < pi); extra
/// is the lit or the dark limb's by where the limb point nearest e is (docs/model.md 12).
/// Moon-blinded: e . m_B >= cos q where the history holds the Moon (not hidden, lit
/// enough) and its illumination is at least the tracker's minimum. A tracker with a
/// Moon test needs a history flown with the Moon (FlightSetup::moon).
TrackerCounts evaluate_tracker(const AttitudeHistory& history, const Tracker& tracker,
                               double earth_radius_m, std::uint8_t* sky_out,
                               std::uint8_t* cause_out = nullptr);

/// The same on steps [begin, end) only, end - begin <= kTileSteps; sky_out (not
/// null) and cause_out get end - begin entries, from index 0.
TrackerCounts evaluate_tracker(const AttitudeHistory& history, std::size_t begin, std::size_t end,
                               const Tracker& tracker, double earth_radius_m, std::uint8_t* sky_out,
                               std::uint8_t* cause_out = nullptr);

/// One tracker's tests as the kernels apply them: the boresight and the
/// cosines of its exclusion angles in single precision (the history's).
struct TrackerTest {
  float ex, ey, ez, cos_sun, cos_extra, sin_extra, limb_radius;  ///< limb radius R_E + h_a, m
  float cos_extra_dark, sin_extra_dark;  ///< the dark limb's (the lit one's when not given)
  float cos_moon;                        ///< cos q; 2 without a Moon test (never reached)
  float moon_min_illumination;
  bool moon, dark_limb;  ///< has a Moon test; dark extra differs from the lit

  TrackerTest(const Tracker& tracker, double earth_radius_m);
};

/// A placement's tests, worked out once for every tile of every replication
/// it is evaluated on; limit_as_previous[t] = 1 where tracker t has tracker
/// t - 1's Earth limit (the kernels then reuse it).
struct PlacementTests {
  std::vector<TrackerTest> tests;
  std::vector<std::uint8_t> limit_as_previous;
  bool moon = false;        ///< some tracker has a Moon test
  bool moon_phase = false;  ///< some tracker's moon_min_illumination is above 0
  bool dark_limb = false;   ///< some tracker's dark limb differs from its lit one

  PlacementTests(std::span<const Tracker> trackers, double earth_radius_m);
};

/// Every tracker of a placement on steps [begin, end) in one pass over the
/// history (the optimiser's inner loop): adds each tracker's counts to
/// counts[t] and writes c_k, the number of trackers that see sky at step k,
/// to coverage[0 .. end - begin). Decisions are evaluate_tracker's, bit for bit.
/// `sky_only`: only counts[t].sky is needed (the optimiser's inner loop); the Sun
/// and Earth counts may then be left out, which saves some of the work.
/// With `at_least` not null (T * kTileWords words, end - begin <= kTileSteps), c_k
/// also goes there as bit rows, the form the joint measures count in: bit j % 64 of
/// at_least[(m - 1) * kTileWords + j / 64] is 1 when at least m trackers see sky
/// at step begin + j (m = 1 .. T; bits past end - begin are 0). The SIMD kernels
/// make them from c_k in registers, so no second pass over c_k is needed.
/// With `sky_bits` (same size), each tracker's own sky goes there in the same form
/// (row t: tracker t), for the delivery rule (apply_delivery_rule_bits).
void evaluate_trackers(const AttitudeHistory& history, std::size_t begin, std::size_t end,
                       const PlacementTests& placement, std::uint8_t* coverage,
                       TrackerCounts* counts, bool sky_only = false,
                       std::uint64_t* at_least = nullptr, std::uint64_t* sky_bits = nullptr);

/// Bit j % 64 of bits[j / 64] set where x[j] <= limit (j < n), the others 0: the
/// test in single precision that decides as `double(x[j]) <= limit` does.
void set_at_most_bits(const float* x, std::size_t n, double limit, std::uint64_t* bits);
/// The set bits of words[0 .. n).
std::uint64_t count_bits(const std::uint64_t* words, std::size_t n);

/// The at-least bit rows of evaluate_trackers from c_k bytes: sets the bits of
/// steps [from, to) of a tile (to <= kTileSteps) in rows m = 1 .. T, which must be
/// 0 there beforehand. coverage[j] is c_k of step j of the tile.
void set_at_least_bits(const std::uint8_t* coverage, std::size_t from, std::size_t to,
                       std::size_t T, std::uint64_t* at_least);

/// Many boresights: unit directions in body axes, single precision, as three columns of
/// one length.
struct Directions {
  std::span<const float> x, y, z;
};
/// Where evaluate_directions adds each direction's counts of steps (arrays of the
/// directions' length): seeing sky, Sun-blinded, Earth-blocked; `masked`, seeing sky where
/// the mask is 1 (needed with a mask); `moon`, Moon-blinded (null: not counted).
struct DirectionTallies {
  std::uint32_t *sky = nullptr, *sun = nullptr, *earth = nullptr;
  std::uint32_t* masked = nullptr;
  std::uint32_t* moon = nullptr;
};

/// The same tests for many boresights at once (the sky-map kernel): the directions share
/// the tracker's exclusion angles. Adds each direction's counts over `history` to
/// `tallies`; with `mask` not null (one byte a step), also the steps where the direction
/// sees sky and mask[k] is 1. Every decision is the one evaluate_tracker makes for the same
/// boresight, bit for bit.
void evaluate_directions(const AttitudeHistory& history, const Tracker& exclusion,
                         double earth_radius_m, const Directions& directions,
                         const std::uint8_t* mask, const DirectionTallies& tallies);

}  // namespace stplace
