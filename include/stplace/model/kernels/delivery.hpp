#pragma once
// docs/model.md 14's delivery rule in the kernels' forms: on bit rows of a tile, for a whole
// placement tile after tile, and the trackers' verdicts one step at a time (the timeline).
// The rule on plain step bytes is apply_delivery_rule (stplace/model/sensors/tracker.hpp).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/kernels/kernels.hpp"

namespace stplace {

/// apply_delivery_rule on a bit row (bit k % 64 of sky[k / 64]: tile step k, n <=
/// kTileSteps), with the same result, the same carried `run` and the same
/// `over_limit`. The rate limit comes as a second bit row, `within`: the steps whose
/// body rate is within the tracker's limit (set_at_most_bits(rate, n,
/// *max_rate_rad_s, within): trackers with the same limit share it); null without a
/// limit. Re-acquisition works word by word in closed form (no per-step loop).
/// `clear`: the steps no moving part obstructs, as a bit row (parts_clear's); null: no part.
std::uint64_t apply_delivery_rule_bits(const Tracker& tracker, double step_s,
                                       const std::uint64_t* within, std::uint64_t* sky,
                                       std::size_t n, std::uint64_t& run, std::uint64_t& over_limit,
                                       const std::uint64_t* clear = nullptr);
/// docs/model.md 14's delivery rule for a whole placement, tile after tile, on the bit rows
/// evaluate_trackers writes to `sky_bits`: each tracker's runs carried across tiles, the
/// rate-limit rows computed once a tile for each distinct limit. The one form the
/// evaluation and the report's outage figure share.
class PlacementDelivery {
 public:
  /// `exact_stars`: the star test (docs/model.md 21) counts every step's stars (the
  /// measures' sum and least); else it decides the verdicts alone.
  PlacementDelivery(std::span<const Tracker> trackers, double step_s, bool exact_stars = false);
  /// Tracker t's star counts so far (TrackerCounts::star_poor, star_sum, star_min).
  const TrackerCounts& star_counts(std::size_t t) const { return stars_[t]; }
  /// Whether some tracker has a rate limit or re-acquisition (else apply changes nothing).
  bool any() const { return any_; }
  /// Tile steps [begin, end) of h: rows (kTileWords words a tracker) become the
  /// delivering steps; adds each tracker's delivering steps to delivering[t], its steps
  /// over the rate limit to over_limit[t] and the steps the structure obstructs to
  /// structure[t] (docs/model.md 16, 20).
  void apply(const AttitudeHistory& h, std::size_t begin, std::size_t end, std::uint64_t* rows,
             std::uint64_t* delivering, std::uint64_t* over_limit, std::uint64_t* structure);

 private:
  std::vector<Tracker> trackers_;
  double step_s_;
  bool any_ = false;
  std::vector<std::uint64_t> runs_;    ///< apply_delivery_rule_bits' carried runs
  std::vector<std::uint64_t> within_;  ///< each tracker's rate-limit row of the tile
  std::vector<std::uint64_t> clear_;   ///< a tracker's clear-of-parts row of the tile
  bool exact_stars_ = false;
  std::vector<TrackerCounts> stars_;  ///< each tracker's star test, summed over the tiles
  std::vector<std::uint8_t> rich_;    ///< a tracker's star verdicts of the tile
};

/// The trackers' verdicts one step at a time, as evaluate decides them (the timeline and
/// its strip): each step through the same kernel on a one-step history, the delivery
/// rule's runs carried from step to step.
class StepVerdicts {
 public:
  struct Verdict {
    std::uint8_t sky = 0;     ///< 1: delivers (sees sky; within its rate limit; re-acquired)
    std::uint8_t cause = 0;   ///< 1 Sun-blinded | 2 Earth-blocked | 4 Moon-blinded | 8 clear,
                              ///< but no measurement (rate limit, re-acquisition) | 16 the
                              ///< structure in the field (the fixed mesh, a moving part) |
                              ///< 32 too few stars in the field (docs/model.md 21)
    bool over_limit = false;  ///< over its rate limit
    int stars = -1;           ///< the stars in its field (-1: no star test)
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

}  // namespace stplace
