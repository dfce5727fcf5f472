#include "stplace/simulation.hpp"

#include <algorithm>

#include "stplace/parallel.hpp"

namespace stplace {
namespace {

struct ReplicationCounts {
  std::vector<TrackerCounts> trackers;
  JointCounts joint;
  std::vector<ModeCounts> by_mode;  ///< only with the diagnostic breakdown
};

// One replication's counts, fed its history tile by tile (kTileSteps at most
// at a time): every tracker reads the tile while it is in L1, and the joint
// measures carry their open runs across tiles, so a replication of any length
// needs only tile-sized buffers.
class ReplicationCounter {
 public:
  ReplicationCounter(const std::vector<Tracker>& trackers, double earth_radius_m, Detail detail,
                     bool outage_runs)
      : trackers_(trackers),
        earth_radius_m_(earth_radius_m),
        breakdown_(detail == Detail::breakdown),
        sky_only_(detail == Detail::objective),
        tests_(trackers, earth_radius_m),
        sky_(trackers.size() * kTileSteps),
        causes_(breakdown_ ? kTileSteps : 0),
        rows_(trackers.size()),
        at_least_(trackers.size() * kTileWords),
        joint_(trackers.size(), outage_runs) {
    counts_.trackers.resize(trackers.size());
    if (breakdown_) counts_.by_mode.resize(trackers.size());
    for (std::size_t t = 0; t < trackers.size(); ++t) rows_[t] = &sky_[t * kTileSteps];
  }

  void add(const AttitudeHistory& h, std::size_t begin, std::size_t end) {
    if (!breakdown_) {  // the fast path: every tracker in one pass, straight to c_k
      evaluate_trackers(h, begin, end, tests_, sky_.data(), counts_.trackers.data(), sky_only_,
                        at_least_.data());
      joint_.add_at_least(at_least_.data(), end - begin);
      return;
    }
    for (std::size_t t = 0; t < trackers_.size(); ++t) {
      const TrackerCounts c = evaluate_tracker(h, begin, end, trackers_[t], earth_radius_m_,
                                               &sky_[t * kTileSteps], causes_.data());
      TrackerCounts& total = counts_.trackers[t];
      total.sky += c.sky;
      total.sun += c.sun;
      total.earth += c.earth;
      add_mode_counts(h, begin, end, causes_.data(), counts_.by_mode[t]);
    }
    joint_.add(rows_, end - begin);
  }

  ReplicationCounts result() {
    counts_.joint = joint_.result();
    return std::move(counts_);
  }

 private:
  const std::vector<Tracker>& trackers_;
  double earth_radius_m_;
  bool breakdown_;
  bool sky_only_;
  PlacementTests tests_;  ///< the fused kernel's constants, worked out once
  std::vector<std::uint8_t> sky_, causes_;
  std::vector<const std::uint8_t*> rows_;
  std::vector<std::uint64_t> at_least_;  ///< c_k of a tile as bit rows (evaluate_trackers)
  JointCounter joint_;
  ReplicationCounts counts_;
};

// `outage_runs` false: the outage counts are not needed (an objective without an
// outage term) and stay 0.
ReplicationCounts count_replication(const AttitudeHistory& history,
                                    const std::vector<Tracker>& trackers, double earth_radius_m,
                                    Detail detail, bool outage_runs) {
  ReplicationCounter counter(trackers, earth_radius_m, detail, outage_runs);
  for (std::size_t begin = 0; begin < history.steps; begin += kTileSteps)
    counter.add(history, begin, std::min(history.steps, begin + kTileSteps));
  return counter.result();
}

// Streams replication r: one tile of history is flown, evaluated and
// overwritten at a time, so memory does not grow with the duration.
ReplicationCounts count_flown(const FlightSetup& setup, std::size_t r,
                              const std::vector<Tracker>& trackers, Detail detail,
                              bool outage_runs) {
  ReplicationCounter counter(trackers, setup.constants.earth_radius_m, detail, outage_runs);
  fly_in_tiles(setup, r, kTileSteps,
               [&](const AttitudeHistory& tile) { counter.add(tile, 0, tile.steps); });
  return counter.result();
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
    per_replication[r] = count_flown(setup, r, trackers, Detail::breakdown, true);
  });
  return finish(per_replication, setup.steps(), setup.step_s, objective);
}

Evaluation evaluate_placement_reference(const FlightSetup& setup,
                                        const std::vector<Tracker>& trackers,
                                        const std::vector<ObjectiveTerm>& objective, int threads) {
  const std::size_t R = setup.replications, K = setup.steps(), T = trackers.size();
  const double R_E = setup.constants.earth_radius_m;
  std::vector<ReplicationCounts> per_replication(R);
  parallel_for(R, threads, [&](std::size_t r, std::size_t) {
    ReplicationCounts out;
    out.trackers.resize(T);
    out.by_mode.resize(T);
    std::vector<std::vector<std::uint8_t>> sky(T, std::vector<std::uint8_t>(K));
    Flight flight(setup, r, /*direct_trigonometry=*/true);
    FlightStep s;
    for (std::size_t k = 0; k < K; ++k) {
      flight.next(s);
      const auto m = static_cast<std::size_t>(s.mode);
      const bool sun_can_blind = !s.eclipse || setup.sun_blinding_in_eclipse;
      const double distance_m = norm(s.state_I.r_m);
      for (std::size_t t = 0; t < T; ++t) {
        const Tracker& tr = trackers[t];
        const bool blinded =
            sun_can_blind && angle_between(tr.boresight_B, s.sun_B) <= tr.sun_half_angle_rad;
        const double rho_E = angular_radius(R_E + tr.atmosphere_m, distance_m);
        const bool blocked = angle_between(tr.boresight_B, s.nadir_B) < rho_E + tr.earth_extra_rad;
        const bool clear = !blinded && !blocked;
        sky[t][k] = clear;
        out.trackers[t].sky += clear;
        out.trackers[t].sun += blinded;
        out.trackers[t].earth += blocked;
        ModeCounts& mc = out.by_mode[t];
        ++mc.steps[m];
        mc.sky[m] += clear;
        mc.sun[m] += blinded;
        mc.earth[m] += blocked;
      }
    }
    std::vector<const std::uint8_t*> rows;
    for (const auto& row : sky) rows.push_back(row.data());
    out.joint = joint_counts(rows, K);
    per_replication[r] = std::move(out);
  });
  return finish(per_replication, K, setup.step_s, objective);
}

HistoryCache::HistoryCache(const FlightSetup& setup, int threads, std::size_t max_bytes)
    : setup_(setup), threads_(resolve_threads(threads)) {
  const std::size_t per_replication = setup.steps() * kHistoryBytesPerStep;
  const std::size_t fit = per_replication == 0 ? setup.replications : max_bytes / per_replication;
  histories_.resize(std::min(setup.replications, fit));
  parallel_for(histories_.size(), threads_,
               [&](std::size_t r, std::size_t) { histories_[r] = build_history(setup_, r); });
}

std::size_t HistoryCache::cached_bytes() const {
  return histories_.size() * setup_.steps() * kHistoryBytesPerStep;
}

Evaluation HistoryCache::evaluate(const std::vector<Tracker>& trackers,
                                  const std::vector<ObjectiveTerm>& objective,
                                  bool breakdown) const {
  return evaluate(trackers, objective, breakdown ? Detail::breakdown : Detail::counts);
}

double HistoryCache::objective(const std::vector<Tracker>& trackers,
                               const std::vector<ObjectiveTerm>& objective) const {
  return evaluate(trackers, objective, Detail::objective).objective;
}

Evaluation HistoryCache::evaluate(const std::vector<Tracker>& trackers,
                                  const std::vector<ObjectiveTerm>& objective,
                                  Detail detail) const {
  // Starting threads costs about 0.1 ms here (parallel_for starts them at every
  // call): below about a million tracker-steps of cached history (0.4 ms on one
  // core) one thread is faster. The result is the same for any thread count.
  constexpr std::size_t kMinTrackerStepsPerThread = 1'000'000;
  const std::size_t work = setup_.steps() * setup_.replications * trackers.size();
  const bool all_cached = histories_.size() == setup_.replications;
  const int threads = all_cached && work < 2 * kMinTrackerStepsPerThread ? 1 : threads_;
  // The objective alone needs the outage runs only if one of its terms is an outage.
  const bool outage_runs =
      detail != Detail::objective ||
      std::any_of(objective.begin(), objective.end(), [](const ObjectiveTerm& t) {
        return t.kind == ObjectiveTerm::Kind::longest_outage;
      });
  std::vector<ReplicationCounts> per_replication(setup_.replications);
  parallel_for(setup_.replications, threads, [&](std::size_t r, std::size_t) {
    per_replication[r] =
        r < histories_.size()
            ? count_replication(histories_[r], trackers, setup_.constants.earth_radius_m, detail,
                                outage_runs)
            : count_flown(setup_, r, trackers, detail, outage_runs);
  });
  return finish(per_replication, setup_.steps(), setup_.step_s, objective);
}

}  // namespace stplace
