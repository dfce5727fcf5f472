#pragma once
// The placement problem, separate from any optimisation algorithm (the
// pagmo2 split): a decision vector x = (az_deg, el_deg) of each free tracker, then of
// each free device (docs/model.md 17),
// its bounds, the objective to maximise, and inequality constraints
// c(x) <= 0, all in degrees. It knows nothing of NLopt; the optimiser module
// knows nothing of orbits.
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "stplace/problem/problem.hpp"
#include "stplace/simulation/metrics.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {

class PlacementProblem {
 public:
  /// Builds every replication's attitude history once (the expensive part).
  /// Throws InputError when no tracker is free.
  /// run.cache_bytes: memory the cached histories may take; replications beyond
  /// it are flown again at every evaluation (HistoryCache).
  /// With run.team (optimize --mpi-replications), every process builds its block of the
  /// replications only; process 0 runs the search and its evaluations (objective,
  /// objectives, measures, evaluate) are collectives the others take part in through
  /// serve(), until process 0 calls release(). Process 0 gets the one-process values bit
  /// for bit.
  PlacementProblem(const Problem& problem, const ExecutionContext& run);

  /// A process other than 0 of the team: takes part in every evaluation process 0 makes,
  /// until process 0 calls release(). Without a team, returns at once.
  void serve() const;
  /// Process 0 of the team: lets the others' serve() return (after its last evaluation).
  void release() const;

  /// Replications whose history is kept in memory (the rest are flown again).
  std::size_t cached_replications() const;

  /// 2 x (number of free trackers and devices): az_deg, el_deg of each, in file order,
  /// the trackers first.
  std::size_t dimension() const { return 2 * (free_.size() + free_devices_.size()); }
  std::vector<double> lower_bounds() const { return lower_; }
  std::vector<double> upper_bounds() const { return upper_; }

  /// Number of inequality constraints c_i(x) <= 0.
  std::size_t constraint_count() const { return constraint_names_.size(); }
  /// A readable name of each constraint ("ST1 region", "ST1-ST2 min separation").
  const std::vector<std::string>& constraint_names() const { return constraint_names_; }

  /// Constraint values at x, deg: region signed distance (negative inside); with a
  /// mesh, each free tracker's structure clearance - its angular distance to the
  /// structure; min_sep - angle and angle - max_sep for every pair with a free tracker;
  /// a device's min_tracker_separation - angle for every device-tracker pair not both fixed.
  std::vector<double> constraints(std::span<const double> x) const;

  /// Number of requirements (Problem::requirements), measured with the objective.
  std::size_t requirement_count() const { return problem_.requirements.size(); }

  /// The common-random-number estimate at x: identical for identical x.
  /// `breakdown` adds the per-mode causes (for reports).
  Evaluation evaluate(std::span<const double> x, bool breakdown = false) const;
  /// The objective at x alone (the optimiser's inner loop; equal to evaluate(x).objective).
  double objective(std::span<const double> x) const;
  /// The objectives at several x in one pass over the histories (HistoryCache::
  /// objectives): equal to objective(x) at each, in order.
  std::vector<double> objectives(std::span<const std::vector<double>> xs) const;
  /// The objective and each requirement's Requirement::search_margin at several x, in
  /// one pass over the histories (the objectives equal to objective(x) at each).
  std::vector<Measurement> measures(std::span<const std::vector<double>> xs) const;

  /// Every tracker of the problem (fixed ones as in the file), free ones at x.
  /// `with_structure` false: the boresights alone, without the structure's verdicts (the
  /// fixed mesh's obstruction, the moving parts' tables), for the constraints.
  std::vector<Tracker> trackers_at(std::span<const double> x, bool with_structure = true) const;
  /// Every device of the problem (fixed ones as in the file), free ones at x.
  std::vector<Device> devices_at(std::span<const double> x) const;

  /// x of the placement written in the file.
  std::vector<double> initial_x() const;

  /// A random x with every free tracker and device uniformly inside its region (or
  /// anywhere on the sphere, uniformly, without one), from stream `stream`.
  std::vector<double> sample(std::uint64_t seed, std::uint64_t stream) const;

  /// Names "ST1_az_deg", "ST1_el_deg", ... of the decision variables.
  std::vector<std::string> variable_names() const;

  const Problem& problem() const { return problem_; }
  const std::vector<std::size_t>& free_trackers() const { return free_; }
  const std::vector<std::size_t>& free_devices() const { return free_devices_; }

 private:
  Problem problem_;
  std::vector<std::size_t> free_;          ///< indices into problem_.trackers
  std::vector<std::size_t> free_devices_;  ///< indices into problem_.devices
  std::vector<Device> devices_;            ///< problem_.device_list(): devices_at starts from it
  /// Whether device d and tracker t are kept apart (a separation and not both fixed).
  bool device_tracker_pair_constrained(std::size_t d, std::size_t t) const;
  /// problem_.tracker_list() once (each structure margin is a mesh query): trackers_at
  /// starts from it and replaces the free ones.
  std::vector<Tracker> flown_;
  std::vector<double> lower_, upper_;
  std::vector<std::string> constraint_names_;
  /// The objective's terms, then each requirement's measure at weight 0: what an
  /// evaluation must count (a 0-weighted term adds exactly 0 to the objective).
  std::vector<ObjectiveTerm> counted_terms_;
  std::unique_ptr<HistoryCache> cache_;
  ReplicationTeam* team_;
  /// Process 0 of a team: tells the others which evaluation comes next (serve()).
  void announce(double kind, std::span<const std::vector<double>> xs) const;
  std::vector<Evaluation> objective_evaluations(std::span<const std::vector<double>> xs) const;
  /// Each x's trackers and devices (trackers_at, devices_at), in order.
  struct Placements {
    std::vector<std::vector<Tracker>> trackers;
    std::vector<std::vector<Device>> devices;
  };
  Placements placements_at(std::span<const std::vector<double>> xs) const;
};

/// Worst constraint value (max over c_i), deg; <= 0 means feasible.
double max_violation(std::span<const double> constraints);

}  // namespace stplace
