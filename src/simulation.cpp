#include "stplace/simulation.hpp"

#include <exception>
#include <thread>

#include <omp.h>

namespace stplace {
namespace {

struct ReplicationCounts {
  std::vector<TrackerCounts> trackers;
  JointCounts joint;
  std::vector<ModeCounts> by_mode;  ///< only with the diagnostic breakdown
};

ReplicationCounts count_replication(const AttitudeHistory& history,
                                    const std::vector<Tracker>& trackers, double earth_radius_m,
                                    bool breakdown) {
  const std::size_t K = history.steps;
  std::vector<std::uint8_t> sky(K * trackers.size());
  std::vector<std::uint8_t> causes(breakdown ? K : 0);
  std::vector<const std::uint8_t*> rows(trackers.size());
  ReplicationCounts out;
  for (std::size_t t = 0; t < trackers.size(); ++t) {
    out.trackers.push_back(evaluate_tracker(history, trackers[t], earth_radius_m, &sky[t * K],
                                            breakdown ? causes.data() : nullptr));
    if (breakdown) out.by_mode.push_back(mode_counts(history, causes.data()));
    rows[t] = &sky[t * K];
  }
  out.joint = joint_counts(rows, K);
  return out;
}

// Runs body(r) for r = 0 .. R-1 on `threads` threads; each r writes only its
// own slot, so the result does not depend on the schedule. The first
// exception thrown is rethrown here, after the parallel loop.
template <class Body>
void for_each_replication(std::size_t R, int threads, Body body) {
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t r = 0; r < R; ++r) {
    try {
      body(r);
    } catch (...) {
#pragma omp critical(stplace_replication_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

Evaluation finish(std::vector<ReplicationCounts>& per_replication, std::size_t steps, double step_s,
                  const std::vector<ObjectiveTerm>& objective) {
  std::vector<std::vector<TrackerCounts>> trackers;
  std::vector<JointCounts> joint;
  for (auto& rc : per_replication) {
    trackers.push_back(std::move(rc.trackers));
    joint.push_back(std::move(rc.joint));
  }
  Evaluation ev = aggregate(trackers, joint, steps, step_s);
  ev.objective_se =
      estimate(objective_per_replication(trackers, joint, steps, step_s, objective)).se;
  for (const auto& rc : per_replication)
    for (std::size_t t = 0; t < rc.by_mode.size(); ++t)
      for (std::size_t m = 0; m < 4; ++m) {
        ModeCounts& total = ev.trackers[t].by_mode;
        total.steps[m] += rc.by_mode[t].steps[m];
        total.sky[m] += rc.by_mode[t].sky[m];
        total.sun[m] += rc.by_mode[t].sun[m];
        total.earth[m] += rc.by_mode[t].earth[m];
      }
  ev.objective = objective_value(ev, objective);
  return ev;
}

}  // namespace

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores ? static_cast<int>(cores) : 1;
}

Evaluation evaluate_placement(const FlightSetup& setup, const std::vector<Tracker>& trackers,
                              const std::vector<ObjectiveTerm>& objective, int threads) {
  const std::size_t R = setup.replications;
  std::vector<ReplicationCounts> per_replication(R);
  for_each_replication(R, resolve_threads(threads), [&](std::size_t r) {
    const AttitudeHistory history = build_history(setup, r);
    per_replication[r] = count_replication(history, trackers, setup.constants.earth_radius_m, true);
  });
  return finish(per_replication, setup.steps(), setup.step_s, objective);
}

HistoryCache::HistoryCache(const FlightSetup& setup, int threads)
    : setup_(setup), threads_(resolve_threads(threads)), histories_(setup.replications) {
  for_each_replication(setup.replications, threads_,
                       [&](std::size_t r) { histories_[r] = build_history(setup_, r); });
}

Evaluation HistoryCache::evaluate(const std::vector<Tracker>& trackers,
                                  const std::vector<ObjectiveTerm>& objective,
                                  bool breakdown) const {
  std::vector<ReplicationCounts> per_replication(histories_.size());
  for_each_replication(histories_.size(), threads_, [&](std::size_t r) {
    per_replication[r] =
        count_replication(histories_[r], trackers, setup_.constants.earth_radius_m, breakdown);
  });
  return finish(per_replication, setup_.steps(), setup_.step_s, objective);
}

}  // namespace stplace
