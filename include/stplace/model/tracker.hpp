#pragma once
// A star tracker and its blinding tests (docs/model.md section 7).
//
// Boresight e in body axes B; azimuth from +X_B towards +Y_B, elevation
// positive towards the zenith side -Z_B: e = (cos el cos az, cos el sin az, -sin el).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "stplace/model/flight.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

/// e(az, el) in B, unit; angles rad.
Vec3 boresight_from_az_el(double az_rad, double el_rad);
/// Azimuth in (-pi, pi] and elevation in [-pi/2, pi/2] of a unit body vector, rad.
void az_el_from_boresight(Vec3 boresight_B, double& az_rad, double& el_rad);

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

struct Tracker {
  std::string name;
  Vec3 boresight_B{1, 0, 0};  ///< unit
  /// Each exclusion is named after its problem-file key (trackers[i].sun_exclusion_deg, ...).
  double sun_exclusion_rad = 35 * kDeg;    ///< s: blinded when angle(e, S_B) <= s
  double earth_exclusion_rad = 20 * kDeg;  ///< blocked when angle(e, N_B) < rho_E + this (lit limb)
  double atmosphere_m = 0;                 ///< h_a added to R_E in the Earth test only
  /// The dark limb's exclusion (docs/model.md section 12); absent: earth_exclusion_rad.
  std::optional<double> earth_dark_exclusion_rad;
  /// Moon-blinded when angle(e, m_B) <= this, the Moon above the limb and at least
  /// moon_min_illumination lit (docs/model.md section 11); absent: no Moon test.
  std::optional<double> moon_exclusion_rad;
  double moon_min_illumination = 0;
  /// The rate limit (docs/model.md 14): no measurement at a step whose inertial body rate
  /// exceeds it, rad/s; absent: none.
  std::optional<double> max_rate_rad_s;
  /// After any step without a measurement, the next ceil(T_a / step) clear steps still
  /// deliver none (re-acquisition), s; 0: none.
  double reacquisition_s = 0;
  /// The noise of its attitude measurement (docs/model.md 15, accuracy.hpp); absent: none.
  std::optional<TrackerNoise> noise;

  /// Its field of view is not clear of the spacecraft's structure (docs/model.md 16): it
  /// delivers at no step, whatever the sky.
  bool obstructed = false;

  /// Whether the delivering steps differ from the clear ones (docs/model.md 14, 16).
  bool has_delivery_rule() const {
    return max_rate_rad_s.has_value() || reacquisition_s > 0 || obstructed;
  }
  double dark_exclusion_rad() const {
    return earth_dark_exclusion_rad.value_or(earth_exclusion_rad);
  }
};

/// Counts of one tracker over one replication.
struct TrackerCounts {
  std::uint64_t sky = 0;    ///< steps it sees sky (neither blinded, blocked nor Moon-blinded)
  std::uint64_t sun = 0;    ///< steps Sun-blinded
  std::uint64_t earth = 0;  ///< steps Earth-blocked (a step can count in several)
  std::uint64_t moon = 0;   ///< steps Moon-blinded
  std::uint64_t rate = 0;   ///< steps over the rate limit, whatever the sky (docs/model.md 14)
};

/// docs/model.md 14's delivery rule on tile steps [0, n) of one tracker: sky[k] (1 clear,
/// in) becomes 1 only where the tracker delivers: clear and its body rate
/// rate_rad_s[k] within max_rate_rad_s (null: no rate limit) at step k and at the
/// c = ceil(T_a / step_s) steps before it (T_a = reacquisition_s). `run` carries the
/// count of such good steps across tiles: start a replication with
/// first_delivery_run(tracker, step_s) (the steps before the first count as clear).
/// Adds the steps over the limit to `over_limit`; with `causes`, sets its bit 8 where a
/// clear step does not deliver. Returns the delivering steps. Branch-free per step.
std::uint64_t apply_delivery_rule(const Tracker& tracker, double step_s, const float* rate_rad_s,
                                  std::uint8_t* sky, std::size_t n, std::uint64_t& run,
                                  std::uint64_t& over_limit, std::uint8_t* causes = nullptr);
/// apply_delivery_rule on a bit row (bit k % 64 of sky[k / 64]: tile step k, n <=
/// kTileSteps), with the same result, the same carried `run` and the same
/// `over_limit`. The rate limit comes as a second bit row, `within`: the steps whose
/// body rate is within the tracker's limit (set_at_most_bits(rate, n,
/// *max_rate_rad_s, within): trackers with the same limit share it); null without a
/// limit. Re-acquisition works word by word in closed form (no per-step loop).
std::uint64_t apply_delivery_rule_bits(const Tracker& tracker, double step_s,
                                       const std::uint64_t* within, std::uint64_t* sky,
                                       std::size_t n, std::uint64_t& run,
                                       std::uint64_t& over_limit);
/// c = ceil(T_a / step_s) (1e-9 tolerance): the clear steps lost after each outage.
std::uint64_t reacquisition_steps(const Tracker& tracker, double step_s);
inline std::uint64_t first_delivery_run(const Tracker& tracker, double step_s) {
  return reacquisition_steps(tracker, step_s);
}

/// The trackers' verdicts one step at a time, as evaluate decides them (the timeline and
/// its strip): each step through the same kernel on a one-step history, the delivery
/// rule's runs carried from step to step.
class StepVerdicts {
 public:
  struct Verdict {
    std::uint8_t sky = 0;     ///< 1: delivers (sees sky; within its rate limit; re-acquired)
    std::uint8_t cause = 0;   ///< 1 Sun-blinded | 2 Earth-blocked | 4 Moon-blinded | 8 clear,
                              ///< but no measurement (rate limit, re-acquisition)
    bool over_limit = false;  ///< over its rate limit
  };
  StepVerdicts(std::vector<Tracker> trackers, const FlightSetup& setup);
  /// Every tracker's verdict at s, the flight's next step (call in step order).
  const std::vector<Verdict>& next(const FlightStep& s);

 private:
  std::vector<Tracker> trackers_;
  const FlightSetup& setup_;
  AttitudeHistory one_;
  std::vector<std::uint64_t> runs_;
  std::vector<Verdict> verdicts_;
};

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

/// The most trackers a placement may have (the problem file's limit and the
/// kernels' own: their per-tracker counts have this many slots).
inline constexpr std::size_t kMaxTrackers = 64;

/// Steps per tile: what the streaming evaluations process at a time, so that a
/// tile of the history (29 bytes a step) and its flags stay in the L1 cache
/// while every tracker of a placement reads it.
inline constexpr std::size_t kTileSteps = 1024;
/// 64-bit words of one bit row of a tile (one bit a step).
inline constexpr std::size_t kTileWords = kTileSteps / 64;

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

/// docs/model.md 14's delivery rule for a whole placement, tile after tile, on the bit rows
/// evaluate_trackers writes to `sky_bits`: each tracker's runs carried across tiles, the
/// rate-limit rows computed once a tile for each distinct limit. The one form the
/// evaluation and the report's outage figure share.
class PlacementDelivery {
 public:
  PlacementDelivery(std::span<const Tracker> trackers, double step_s);
  /// Whether some tracker has a rate limit or re-acquisition (else apply changes nothing).
  bool any() const { return any_; }
  /// Tile steps [begin, end) of h: rows (kTileWords words a tracker) become the
  /// delivering steps; adds each tracker's delivering steps to delivering[t] and its
  /// steps over the rate limit to over_limit[t].
  void apply(const AttitudeHistory& h, std::size_t begin, std::size_t end, std::uint64_t* rows,
             std::uint64_t* delivering, std::uint64_t* over_limit);

 private:
  std::vector<Tracker> trackers_;
  double step_s_;
  bool any_ = false;
  std::vector<std::uint64_t> runs_;    ///< apply_delivery_rule_bits' carried runs
  std::vector<std::uint64_t> within_;  ///< each tracker's rate-limit row of the tile
};

/// The at-least bit rows of evaluate_trackers from c_k bytes: sets the bits of
/// steps [from, to) of a tile (to <= kTileSteps) in rows m = 1 .. T, which must be
/// 0 there beforehand. coverage[j] is c_k of step j of the tile.
void set_at_least_bits(const std::uint8_t* coverage, std::size_t from, std::size_t to,
                       std::size_t T, std::uint64_t* at_least);

/// The same tests for many boresights at once (the sky-map kernel): directions
/// (dir_x, dir_y, dir_z, unit, body axes, single precision) share the
/// tracker's exclusion angles. Adds each direction's counts over `history` to
/// sky, sun and earth (and moon, when not null); with `mask` not null, also adds to masked the
/// steps where the direction sees sky and mask[k] is 1. Every decision is the one evaluate_tracker
/// makes for the same boresight, bit for bit.
void evaluate_directions(const AttitudeHistory& history, const Tracker& exclusion,
                         double earth_radius_m, std::span<const float> dir_x,
                         std::span<const float> dir_y, std::span<const float> dir_z,
                         const std::uint8_t* mask, std::uint32_t* sky, std::uint32_t* sun,
                         std::uint32_t* earth, std::uint32_t* masked,
                         std::uint32_t* moon = nullptr);

}  // namespace stplace
