#pragma once
// Monte Carlo with common random numbers (docs/model.md section 9): R
// replications, each with its own stream and start, in parallel over
// threads; the result is identical for every number of threads.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/model/sensors/device.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/simulation/execution.hpp"
#include "stplace/simulation/metrics.hpp"
#include "stplace/simulation/parallel.hpp"
#include "stplace/simulation/team.hpp"

namespace stplace {

/// What every evaluation of a problem needs: its flight, and what the evaluation measures
/// of it beyond each tracker's counts.
struct SimulationSetup : FlightSetup {
  SimulationSetup() = default;
  /// The flight, evaluated without accuracy measures (explicit: a conversion from a
  /// FlightSetup drops no requirement unseen).
  explicit SimulationSetup(FlightSetup flight) : FlightSetup(std::move(flight)) {}

  /// The attitude-knowledge requirement (docs/model.md 15; the problem's `accuracy`):
  /// with it, the evaluations measure the fused knowledge of the delivering trackers.
  /// Absent: no accuracy measures.
  std::optional<AccuracyRequirement> accuracy;
};

/// Flies every replication once (each history built once) and evaluates
/// `trackers` and `devices` (docs/model.md 17) on it, without keeping the histories, on
/// run.threads threads. A relay antenna's relays index setup.relays.
/// With run.team (every process of it calls this): this process flies its block of the
/// replications only and process 0 returns the evaluation, bit for bit the one-process
/// one; the other processes return an empty Evaluation.
Evaluation evaluate_placement(const SimulationSetup& setup, const std::vector<Tracker>& trackers,
                              const std::vector<ObjectiveTerm>& objective,
                              const ExecutionContext& run, const std::vector<Device>& devices = {});

/// evaluate_placement split across processes (evaluate --mpi-replications): the counts of
/// replications [first, last) only, packed as integers (per replication: each tracker's
/// counts, the joint counts, the by-mode counts, each device's counts with its sums as
/// their IEEE bits) to be sent to the process that finishes.
std::vector<std::uint64_t> count_replications(const SimulationSetup& setup,
                                              const std::vector<Tracker>& trackers,
                                              const std::vector<ObjectiveTerm>& objective,
                                              std::size_t first, std::size_t last, int threads,
                                              const std::vector<Device>& devices = {});
/// The evaluation from the packed counts of every replication, concatenated in replication
/// order: bit for bit evaluate_placement's. Throws std::invalid_argument if they do not
/// unpack into setup.replications replications of these trackers.
Evaluation evaluation_from_counts(const std::vector<std::uint64_t>& packed,
                                  const SimulationSetup& setup,
                                  const std::vector<Tracker>& trackers,
                                  const std::vector<ObjectiveTerm>& objective);

/// The plain model, for checking the fast paths: every angle's trigonometry
/// evaluated directly at every step, the tests in double precision on angles
/// (angle(e, S_B) <= s, angle(e, N_B) < asin((R_E + h_a)/|r|) + extra, docs/model.md
/// section 7; the lit or dark extra from the tangent point, section 12; the Moon
/// from the exact series at every step, section 11) instead of single-precision
/// cosines, one tracker at a time, no cached history. Several times slower than evaluate_placement;
/// agrees with it to the last reported digit on every shipped problem
/// (tests/simulation/test_reference_path.cpp). Implemented in src/simulation/reference.cpp.
/// The devices likewise (device_step_reference: angles, relays from GMST directly).
Evaluation evaluate_placement_reference(const SimulationSetup& setup,
                                        const std::vector<Tracker>& trackers,
                                        const std::vector<ObjectiveTerm>& objective, int threads,
                                        const std::vector<Device>& devices = {});

/// How much an evaluation counts: the objective only (the Sun and Earth counts
/// may be left out), every count, or every count and the per-mode breakdown.
enum class Detail { objective, counts, breakdown };

/// Bytes a cached history costs a step: seven floats and three bytes, four more floats
/// with the Moon, one more with the body rate, one more byte with slews, three floats
/// a relay.
inline constexpr std::size_t kHistoryBytesPerStep = 7 * sizeof(float) + 3;
inline std::size_t history_bytes_per_step(const FlightSetup& setup) {
  return kHistoryBytesPerStep + (setup.moon.enabled ? 4 * sizeof(float) : 0) +
         (setup.body_rate ? sizeof(float) : 0) + (setup.attitude.slew ? 1 : 0) +
         3 * sizeof(float) * setup.relays.size();
}

/// The histories of every replication, kept for evaluating many placements
/// (the optimiser, sky maps) without flying again. Replications that do not
/// fit in the memory budget are not kept: each evaluation flies them again,
/// one tile at a time (slower, same numbers), so a problem of any length runs.
class HistoryCache {
 public:
  /// Keeps the replications that fit in run.cache_bytes, on run.threads threads.
  /// With run.team: this process keeps (or streams) its block of the replications only,
  /// and every evaluation below is a collective of the team: each process must make the
  /// same calls in the same order (PlacementProblem::serve arranges it); process 0 gets
  /// the one-process results bit for bit, the others empty Evaluations (and objectives 0).
  HistoryCache(const SimulationSetup& setup, const ExecutionContext& run);

  /// `breakdown`: also count why each tracker is blind per attitude mode (slower;
  /// for reports, not for the optimiser's inner loop).
  /// `devices`: evaluated on the same tiles (docs/model.md 17).
  Evaluation evaluate(const std::vector<Tracker>& trackers,
                      const std::vector<ObjectiveTerm>& objective, bool breakdown = false,
                      const std::vector<Device>& devices = {}) const;

  /// The objective alone, the optimiser's inner loop: the same value as
  /// evaluate(...).objective, bit for bit, without the Sun and Earth counts.
  double objective(const std::vector<Tracker>& trackers,
                   const std::vector<ObjectiveTerm>& objective,
                   const std::vector<Device>& devices = {}) const;

  /// The objectives of several placements (the optimiser's random samples) in one
  /// pass: each tile of history is read from memory once and evaluated for every
  /// placement while it is in the caches. The same values as objective() one by
  /// one, bit for bit, in the order given. `devices`: each placement's devices
  /// (as many lists as placements), or empty for none.
  std::vector<double> objectives(std::span<const std::vector<Tracker>> placements,
                                 const std::vector<ObjectiveTerm>& objective,
                                 std::span<const std::vector<Device>> devices = {}) const;
  /// The same pass, each placement's Evaluation as counted for the objective (the
  /// Sun, Earth and per-mode counts left at 0): what requirements are measured on.
  std::vector<Evaluation> objective_evaluations(
      std::span<const std::vector<Tracker>> placements, const std::vector<ObjectiveTerm>& objective,
      std::span<const std::vector<Device>> devices = {}) const;

  /// Replications first .. first + cached_replications() - 1 of this process's block are
  /// held in memory; the rest stream.
  std::size_t cached_replications() const { return histories_.size(); }
  std::size_t cached_bytes() const;

 private:
  SimulationSetup setup_;  ///< a copy: the cache outlives the caller's setup
  int threads_;
  ReplicationTeam* team_;
  std::size_t first_, last_;                ///< this process's replications [first_, last_)
  std::vector<AttitudeHistory> histories_;  ///< replications first_, first_ + 1, ...

  std::vector<Evaluation> count_and_finish(std::span<const std::vector<Tracker>> placements,
                                           std::span<const std::vector<Device>> devices,
                                           const std::vector<ObjectiveTerm>& objective,
                                           Detail detail) const;
};

}  // namespace stplace
