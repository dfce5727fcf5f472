#include "stplace/simulation.hpp"

#include "stplace/parallel.hpp"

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

Evaluation evaluate_placement(const FlightSetup& setup, const std::vector<Tracker>& trackers,
                              const std::vector<ObjectiveTerm>& objective, int threads) {
  const std::size_t R = setup.replications;
  std::vector<ReplicationCounts> per_replication(R);
  parallel_for(R, threads, [&](std::size_t r, std::size_t) {
    const AttitudeHistory history = build_history(setup, r);
    per_replication[r] = count_replication(history, trackers, setup.constants.earth_radius_m, true);
  });
  return finish(per_replication, setup.steps(), setup.step_s, objective);
}

HistoryCache::HistoryCache(const FlightSetup& setup, int threads)
    : setup_(setup), threads_(resolve_threads(threads)), histories_(setup.replications) {
  parallel_for(setup.replications, threads_,
               [&](std::size_t r, std::size_t) { histories_[r] = build_history(setup_, r); });
}

Evaluation HistoryCache::evaluate(const std::vector<Tracker>& trackers,
                                  const std::vector<ObjectiveTerm>& objective,
                                  bool breakdown) const {
  std::vector<ReplicationCounts> per_replication(histories_.size());
  parallel_for(histories_.size(), threads_, [&](std::size_t r, std::size_t) {
    per_replication[r] =
        count_replication(histories_[r], trackers, setup_.constants.earth_radius_m, breakdown);
  });
  return finish(per_replication, setup_.steps(), setup_.step_s, objective);
}

}  // namespace stplace
