#pragma once
// One replication's counts and how evaluations are finished from them: shared by the fast
// evaluation (simulation.cpp) and the reference path (reference.cpp). Private to
// src/simulation.
#include <vector>

#include "stplace/simulation/simulation.hpp"

namespace stplace::detail {

/// What one replication of one placement counted.
struct ReplicationCounts {
  std::vector<TrackerCounts> trackers;
  JointCounts joint;
  std::vector<DeviceCounts> devices;  ///< [d]: the placement's devices (docs/model.md 17)
  std::vector<ModeCounts> by_mode;    ///< only with the diagnostic breakdown
};

/// Whether the delivering sets must be counted (the accuracy measures, docs/model.md 15).
bool needs_sets(const SimulationSetup& setup, Detail detail,
                const std::vector<ObjectiveTerm>& objective);

/// The Evaluation of these replications' counts, which it moves out of per_replication:
/// estimates, standard errors, the devices' measures, the objective. `sets`: the
/// delivering sets were counted.
Evaluation finish(std::vector<ReplicationCounts>& per_replication, const SimulationSetup& setup,
                  const std::vector<Tracker>& placement,
                  const std::vector<ObjectiveTerm>& objective, bool sets);

}  // namespace stplace::detail
