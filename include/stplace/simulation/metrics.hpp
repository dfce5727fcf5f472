#pragma once
// Joint and redundancy measures (docs/model.md section 8), their Monte Carlo
// aggregation (section 9) and the objective's terms (section 10).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/model/sensors/device.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/simulation/objective.hpp"

namespace stplace {

/// Outage statistics for one m over one or more replication windows, in steps.
struct OutageCounts {
  std::uint64_t count = 0;          ///< maximal runs of c_k < m
  std::uint64_t longest_steps = 0;  ///< the longest run
  std::uint64_t total_steps = 0;    ///< summed run lengths
};

/// Joint counts of n trackers over one replication.
struct JointCounts {
  std::vector<std::uint64_t> at_least;  ///< [m-1]: steps with c_k >= m, m = 1..n
  std::vector<OutageCounts> outages;    ///< [m-1]
  /// [V]: steps at which exactly the trackers of set V see sky (bit t: tracker t), 2^n
  /// entries; empty unless counted (the accuracy measures, docs/model.md 15).
  std::vector<std::uint64_t> sets;
};

/// Adds to sets[V] the steps [0, steps) of a tile (steps <= kTileSteps) at which
/// exactly the trackers of V see sky; rows: one bit row of kTileWords words per
/// tracker (evaluate_trackers' sky_bits form), n of them (n <= kMaxAccuracyTrackers).
/// A word costs a few operations per set that occurs in it, not per step.
void count_sets(const std::uint64_t* rows, std::size_t n, std::size_t steps, std::uint64_t* sets);

/// c_k from per-tracker sky flags (each `steps` long), then A_m counts and
/// outage runs for every m. Runs cut by the window's ends count, truncated.
JointCounts joint_counts(std::span<const std::uint8_t* const> sky, std::size_t steps,
                         bool count_sets = false);

/// The same, fed a window in consecutive pieces (a run that crosses pieces is
/// one run): what streaming evaluations use, tile by tile.
class JointCounter {
 public:
  /// `outage_runs` false: count A_m only and leave the outages at 0 (for an
  /// objective without an outage term: the runs are most of the counting work).
  /// `count_sets`: also the histogram of delivering sets (JointCounts::sets).
  explicit JointCounter(std::size_t trackers, bool outage_runs = true, bool count_sets = false);
  /// The next `steps` steps of the window: one sky-flag row per tracker.
  void add(std::span<const std::uint8_t* const> sky, std::size_t steps);
  /// The next `steps` steps given as c_k, the number of trackers seeing sky.
  void add_coverage(const std::uint8_t* coverage, std::size_t steps);
  /// The next `steps` (<= kTileSteps) steps as evaluate_trackers' at-least bit
  /// rows (one row of kTileWords words for each m = 1 .. trackers).
  void add_at_least(const std::uint64_t* at_least, std::size_t steps);
  /// The next `steps` (<= kTileSteps) steps as each tracker's own sky bit rows (one
  /// row of kTileWords words per tracker, evaluate_trackers' sky_bits form).
  void add_sky_bits(const std::uint64_t* sky_bits, std::size_t steps);
  JointCounts result() const;

 private:
  std::size_t n_;
  bool outage_runs_;
  std::vector<std::uint64_t> at_least_;
  std::vector<OutageCounts> outages_;
  std::vector<std::uint64_t> run_;            ///< per m: the run open at the piece's end (0: none)
  std::vector<std::uint8_t> c_;               ///< c_k of the current piece
  std::vector<std::uint64_t> at_least_bits_;  ///< add_coverage's bit rows of one tile
  std::vector<std::uint64_t> sets_;           ///< the set histogram (empty: not counted)
  std::vector<std::uint64_t> sky_bits_;       ///< add's rows as bits, for the sets
};

/// Why a tracker is blind, per attitude mode, over one or more replications.
struct ModeCounts {
  std::uint64_t steps[4] = {};  ///< steps in each AttitudeMode (index = the enum's value)
  std::uint64_t sky[4] = {};
  std::uint64_t sun[4] = {};
  std::uint64_t earth[4] = {};
  std::uint64_t moon[4] = {};
  std::uint64_t slewing[4] = {};    ///< steps inside a slew (the flight's, whatever the tracker)
  std::uint64_t structure[4] = {};  ///< steps the structure obstructs (docs/model.md 16, 20)
  std::uint64_t star_poor[4] = {};  ///< steps with too few stars in the field (model.md 21)
};

/// Mode breakdown of one tracker from its per-step causes (1 Sun | 2 Earth | 4 Moon |
/// 16 structure | 32 star-poor): adds
/// steps [begin, end) to `out`; causes[0 .. end - begin) are those steps' causes.
void add_mode_counts(const AttitudeHistory& history, std::size_t begin, std::size_t end,
                     const std::uint8_t* causes, ModeCounts& out);

/// Mean and standard error (sd / sqrt(R), sample sd) of per-replication values.
/// The standard error is NaN with one replication (it cannot be estimated).
struct Estimate {
  double mean = 0;
  double se = 0;
};
Estimate estimate(std::span<const double> values);

/// The Monte Carlo result of one placement.
struct Evaluation {
  std::size_t steps = 0;         ///< K, per replication
  std::size_t replications = 0;  ///< R
  double step_s = 0;

  struct PerTracker {
    Estimate t_rel, sun_blinded, earth_blocked;
    Estimate moon_blinded;  ///< 0 without a Moon test
    Estimate rate_limited;  ///< steps over the rate limit (docs/model.md 14), 0 without one
    /// Steps the structure obstructs (the fixed mesh: 1; the moving parts, docs/model.md 20).
    Estimate structure_blinded;
    /// The star test (docs/model.md 21; zeros without it): steps with fewer than min_stars
    /// stars in the field, the mean count over all steps, and the least count of any step
    /// of any replication (-1 where the counts were not taken: the optimiser's loop).
    Estimate star_poor, mean_stars;
    long min_stars_seen = -1;
    ModeCounts by_mode;  ///< pooled over replications (filled by evaluate_placement only)
  };
  std::vector<PerTracker> trackers;
  std::vector<Estimate> at_least;  ///< [m-1]: A_m

  struct Outage {
    int m = 0;
    std::uint64_t count = 0;  ///< summed over replications
    double longest_s = 0;     ///< max over replications
    double mean_s = 0;        ///< total outage time / count; 0 when none
  };
  std::vector<Outage> outages;  ///< [m-1]

  /// Attitude knowledge (docs/model.md 15), with SimulationSetup::accuracy. rad, 1 sigma.
  struct Accuracy {
    Estimate met;  ///< accuracy_met: the fraction of steps the requirement holds
    /// The worst-direction error's mean over every step of every replication at which at
    /// least one tracker delivers (NaN when none does).
    double mean_worst_rad = 0;
    /// Its 95th percentile over all R K steps, nearest rank: infinite when more than 5 %
    /// of the steps have no tracker.
    double p95_worst_rad = 0;
    Vec3 mean_axis_rad;  ///< the errors about body x, y, z, averaged like mean_worst_rad
    /// [t]: accuracy_met with tracker t failed (it never delivers), the others as flown.
    std::vector<Estimate> met_without;
    std::vector<std::uint64_t> steps_with;  ///< [c]: steps of all R K with c trackers delivering
  };
  std::optional<Accuracy> accuracy;

  /// The devices (docs/model.md 17), in the order given; every field is filled for every
  /// device, the ones of its type are meaningful (device_fields).
  struct PerDevice {
    Estimate sun_free;            ///< radiator: eclipse or angle(d, S_B) > 90 deg + margin
    Estimate earth_view_factor;   ///< radiator: the mean configuration factor to the Earth
    Estimate linked;              ///< relay antenna: fraction of steps linked to any relay
    Estimate contacts_per_orbit;  ///< relay antenna: linked runs / (K step_s / P), P Keplerian
    double contact_time_per_orbit_s = 0;  ///< relay antenna: linked.mean P
    double longest_gap_s = 0;  ///< relay antenna: the longest unlinked run, max over replications
    Estimate power_factor;     ///< solar panel: mean over all steps (0 in eclipse)
    double power_factor_sunlit = 0;  ///< pooled over the sunlit steps of every replication
    /// Pooled over the steps of each AttitudeMode (index = the enum's value); NaN where none.
    double power_factor_by_mode[4] = {};
  };
  std::vector<PerDevice> devices;

  double objective = 0;
  /// Standard error of the objective: of the mean of the per-replication objectives
  /// (each term computed within one replication; NaN with one replication).
  double objective_se = 0;
};

/// Aggregates per-replication counts into an Evaluation (fixed order: the
/// result does not depend on which thread produced which replication).
/// With `knowledge` (and the joint counts' set histograms), the accuracy measures too.
Evaluation aggregate(const std::vector<std::vector<TrackerCounts>>& tracker_counts,
                     const std::vector<JointCounts>& joint, std::size_t steps, double step_s,
                     const KnowledgeModel* knowledge = nullptr);

/// The devices' measures from their per-replication counts ([r][d]); P = the Keplerian
/// period, s (for the contacts per orbit).
std::vector<Evaluation::PerDevice> aggregate_devices(
    const std::vector<std::vector<DeviceCounts>>& device_counts, std::size_t steps, double step_s,
    double period_s);
/// The value of one device field (its mean; longest_gap_s in s).
double device_field_value(const Evaluation::PerDevice& device, DeviceField field);

/// The accuracy measures from one set histogram per replication (each summing to K).
Evaluation::Accuracy accuracy_measures(const KnowledgeModel& knowledge,
                                       const std::vector<JointCounts>& joint, std::size_t steps);

/// The objective of each replication alone (the spread that gives objective_se).
std::vector<double> objective_per_replication(
    const std::vector<std::vector<TrackerCounts>>& tracker_counts,
    const std::vector<JointCounts>& joint, std::size_t steps, double step_s,
    const std::vector<ObjectiveTerm>& terms, const KnowledgeModel* knowledge = nullptr,
    const std::vector<std::vector<DeviceCounts>>* device_counts = nullptr, double period_s = 0);

}  // namespace stplace
