#include "stplace/simulation/simulation.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "simulation/counts.hpp"
#include "stplace/model/kernels/delivery.hpp"
#include "stplace/model/kernels/devices.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/simulation/parallel.hpp"

namespace stplace {
namespace detail {

// The delivering sets are counted for the accuracy measures: in every full evaluation
// of a problem with an accuracy requirement, and for the objective alone when it has
// the accuracy_met term.
bool needs_sets(const SimulationSetup& setup, Detail detail,
                const std::vector<ObjectiveTerm>& objective) {
  return setup.accuracy &&
         (detail != Detail::objective ||
          std::any_of(objective.begin(), objective.end(), [](const ObjectiveTerm& t) {
            return t.kind == ObjectiveTerm::Kind::accuracy_met;
          }));
}

Evaluation finish(std::vector<ReplicationCounts>& per_replication, const SimulationSetup& setup,
                  const std::vector<Tracker>& placement,
                  const std::vector<ObjectiveTerm>& objective, bool sets) {
  const bool with_devices = !per_replication.empty() && !per_replication[0].devices.empty();
  const double period_s =
      with_devices ? Orbit(setup.elements, setup.constants, setup.j2).keplerian_period_s() : 0.0;
  std::vector<std::vector<DeviceCounts>> devices;
  if (with_devices)
    for (const auto& rc : per_replication) devices.push_back(rc.devices);
  const std::size_t steps = setup.steps();
  const double step_s = setup.step_s;
  std::optional<KnowledgeModel> knowledge;
  if (sets) knowledge.emplace(placement, *setup.accuracy);
  const KnowledgeModel* k = knowledge ? &*knowledge : nullptr;
  std::vector<std::vector<TrackerCounts>> trackers;
  std::vector<JointCounts> joint;
  for (auto& rc : per_replication) {
    trackers.push_back(std::move(rc.trackers));
    joint.push_back(std::move(rc.joint));
  }
  Evaluation ev = aggregate(trackers, joint, steps, step_s, k);
  if (with_devices) ev.devices = aggregate_devices(devices, steps, step_s, period_s);
  ev.objective_se = estimate(objective_per_replication(trackers, joint, steps, step_s, objective, k,
                                                       with_devices ? &devices : nullptr, period_s))
                        .se;
  for (const auto& rc : per_replication)
    for (std::size_t t = 0; t < rc.by_mode.size(); ++t)
      for (std::size_t m = 0; m < 4; ++m) {
        ModeCounts& total = ev.trackers[t].by_mode;
        total.steps[m] += rc.by_mode[t].steps[m];
        total.sky[m] += rc.by_mode[t].sky[m];
        total.sun[m] += rc.by_mode[t].sun[m];
        total.earth[m] += rc.by_mode[t].earth[m];
        total.moon[m] += rc.by_mode[t].moon[m];
        total.slewing[m] += rc.by_mode[t].slewing[m];
        total.structure[m] += rc.by_mode[t].structure[m];
        total.star_poor[m] += rc.by_mode[t].star_poor[m];
      }
  ev.objective = objective_value(ev, objective);
  return ev;
}

}  // namespace detail

using detail::finish;
using detail::needs_sets;
using detail::ReplicationCounts;

namespace {

// Whether the objective's terms need device d's optional sums (a radiator's view factor; a
// panel's sums by mode, which no term reads): what DeviceCounter may skip.
bool device_sum_needed(const std::vector<ObjectiveTerm>& objective, std::size_t d) {
  return std::any_of(objective.begin(), objective.end(), [&](const ObjectiveTerm& t) {
    return t.kind == ObjectiveTerm::Kind::device && t.device == d &&
           t.field == DeviceField::earth_view_factor;
  });
}

// One replication's counts, fed its history tile by tile (kTileSteps at most
// at a time): every tracker reads the tile while it is in L1, and the joint
// measures carry their open runs across tiles, so a replication of any length
// needs only tile-sized buffers.
class ReplicationCounter {
 public:
  ReplicationCounter(const std::vector<Tracker>& trackers, const std::vector<Device>& devices,
                     double earth_radius_m, double step_s, Detail detail, bool outage_runs,
                     bool count_sets, const std::vector<ObjectiveTerm>* objective = nullptr)
      : trackers_(trackers),
        earth_radius_m_(earth_radius_m),
        breakdown_(detail == Detail::breakdown),
        sky_only_(detail == Detail::objective),
        sets_(count_sets),
        step_s_(step_s),
        tests_(trackers, earth_radius_m),
        sky_(trackers.size() * kTileSteps),
        causes_(breakdown_ ? kTileSteps : 0),
        rows_(trackers.size()),
        at_least_(trackers.size() * kTileWords),
        sky_bits_(trackers.size() * kTileWords),
        counts_tile_(trackers.size()),
        delivering_(trackers.size()),
        over_limit_(trackers.size()),
        structure_(trackers.size()),
        clear_(breakdown_ ? kTileSteps : 0),
        rich_(breakdown_ ? kTileSteps : 0),
        delivery_(trackers, step_s, detail != Detail::objective),
        joint_(trackers.size(), outage_runs, count_sets) {
    if (breakdown_)
      for (const Tracker& t : trackers) runs_.push_back(first_delivery_run(t, step_s));
    counts_.trackers.resize(trackers.size());
    if (breakdown_) counts_.by_mode.resize(trackers.size());
    for (std::size_t t = 0; t < trackers.size(); ++t) rows_[t] = &sky_[t * kTileSteps];
    // The optimiser's inner loop counts a radiator's view factor only when a term asks for
    // it (it is most of a radiator's cost); every other evaluation counts everything.
    for (std::size_t d = 0; d < devices.size(); ++d)
      devices_.emplace_back(
          devices[d], earth_radius_m,
          detail != Detail::objective || !objective || device_sum_needed(*objective, d));
  }

  void add(const AttitudeHistory& h, std::size_t begin, std::size_t end) {
    add_trackers(h, begin, end);
    // The devices after the trackers: the tile is in L1 then (the tracker kernels prefetch
    // it; a device kernel first would wait for memory, 30 % of a radiator's cost).
    for (DeviceCounter& d : devices_) d.add(h, begin, end);
  }

  void add_trackers(const AttitudeHistory& h, std::size_t begin, std::size_t end) {
    if (!breakdown_ && !delivery_.any() &&
        !sets_) {  // the fast path: every tracker in one pass, to c_k
      evaluate_trackers(h, begin, end, tests_, sky_.data(), counts_.trackers.data(), sky_only_,
                        at_least_.data());
      joint_.add_at_least(at_least_.data(), end - begin);
      return;
    }
    if (!breakdown_) {  // each tracker's bit row from one fused pass: the delivery rule, the sets
      std::fill(counts_tile_.begin(), counts_tile_.end(), TrackerCounts{});
      evaluate_trackers(h, begin, end, tests_, sky_.data(), counts_tile_.data(), sky_only_, nullptr,
                        sky_bits_.data());
      // docs/model.md 14: what counts is the delivering steps.
      std::fill(delivering_.begin(), delivering_.end(), 0);
      std::fill(over_limit_.begin(), over_limit_.end(), 0);
      std::fill(structure_.begin(), structure_.end(), 0);
      delivery_.apply(h, begin, end, sky_bits_.data(), delivering_.data(), over_limit_.data(),
                      structure_.data());
      for (std::size_t t = 0; t < trackers_.size(); ++t) {
        const TrackerCounts& c = counts_tile_[t];
        TrackerCounts& total = counts_.trackers[t];
        total.sky += delivering_[t];
        total.rate += over_limit_[t];
        total.structure += structure_[t];
        total.sun += c.sun;
        total.earth += c.earth;
        total.moon += c.moon;
      }
      joint_.add_sky_bits(sky_bits_.data(), end - begin);
      return;
    }
    // The report's path (by mode): a tracker at a time, the rule on bytes with causes.
    for (std::size_t t = 0; t < trackers_.size(); ++t) {
      const TrackerCounts c = evaluate_tracker(h, begin, end, trackers_[t], earth_radius_m_,
                                               &sky_[t * kTileSteps], causes_.data());
      TrackerCounts& total = counts_.trackers[t];
      const Tracker& tr = trackers_[t];
      // docs/model.md 20: the moving parts in its field; 16: the fixed mesh.
      total.structure +=
          tr.obstructed ? end - begin : parts_clear(tr, h, begin, end, clear_.data());
      if (tr.stars) star_verdicts(tr, h, begin, end, rich_.data(), total, true);  // model.md 21
      // docs/model.md 14: with a rate limit or re-acquisition, what counts is the delivering
      // steps (sky becomes them); the run of good steps carries across tiles.
      total.sky +=
          tr.has_delivery_rule()
              ? apply_delivery_rule(
                    tr, step_s_, h.rate_rad_s.empty() ? nullptr : h.rate_rad_s.data() + begin,
                    &sky_[t * kTileSteps], end - begin, runs_[t], total.rate, causes_.data(),
                    tr.part_blocked ? clear_.data() : nullptr, tr.stars ? rich_.data() : nullptr)
              : c.sky;
      total.sun += c.sun;
      total.earth += c.earth;
      total.moon += c.moon;
      add_mode_counts(h, begin, end, causes_.data(), counts_.by_mode[t]);
    }
    joint_.add(rows_, end - begin);
  }

  ReplicationCounts result() {
    counts_.joint = joint_.result();
    for (std::size_t t = 0; t < trackers_.size(); ++t) {  // the bit-row path's star test
      const TrackerCounts& s = delivery_.star_counts(t);
      TrackerCounts& total = counts_.trackers[t];
      total.star_poor += s.star_poor;
      total.star_sum += s.star_sum;
      total.star_min = std::min(total.star_min, s.star_min);
    }
    for (const DeviceCounter& d : devices_) counts_.devices.push_back(d.result());
    return std::move(counts_);
  }

 private:
  const std::vector<Tracker>& trackers_;
  double earth_radius_m_;
  bool breakdown_;
  bool sky_only_;
  bool sets_;  ///< the delivering sets are counted (the accuracy measures)
  double step_s_;
  std::vector<std::uint64_t> runs_;  ///< the report's path: apply_delivery_rule's carried runs
  PlacementTests tests_;             ///< the fused kernel's constants, worked out once
  std::vector<std::uint8_t> sky_, causes_;
  std::vector<const std::uint8_t*> rows_;
  std::vector<std::uint64_t> at_least_;     ///< c_k of a tile as bit rows (evaluate_trackers)
  std::vector<std::uint64_t> sky_bits_;     ///< each tracker's sky of a tile as a bit row
  std::vector<TrackerCounts> counts_tile_;  ///< the fused pass's counts of one tile
  std::vector<std::uint64_t> delivering_, over_limit_, structure_;  ///< PlacementDelivery's
  std::vector<std::uint8_t> clear_;  ///< the report's path: a tracker's clear-of-parts steps
  std::vector<std::uint8_t> rich_;   ///< the report's path: a tracker's star verdicts
  PlacementDelivery delivery_;       ///< the bit-row path's delivery rule (docs/model.md 14)
  JointCounter joint_;
  std::vector<DeviceCounter> devices_;
  ReplicationCounts counts_;
};

// Feeds replication r's history to every counter, one tile at a time: from
// `cached` when it holds replication r (cached[i] is replication first + i), else flown
// again tile by tile (memory does not grow with the duration). Each tile is read from
// memory once and stays in the caches while every counter (every placement) evaluates it.
void feed_replication(const FlightSetup& setup, const std::vector<AttitudeHistory>& cached,
                      std::size_t first, std::size_t r, std::span<ReplicationCounter> counters) {
  if (r >= first && r - first < cached.size()) {
    const AttitudeHistory& h = cached[r - first];
    for (std::size_t begin = 0; begin < h.steps; begin += kTileSteps)
      for (ReplicationCounter& c : counters) c.add(h, begin, std::min(h.steps, begin + kTileSteps));
    return;
  }
  fly_in_tiles(setup, r, kTileSteps, [&](const AttitudeHistory& tile) {
    for (ReplicationCounter& c : counters) c.add(tile, 0, tile.steps);
  });
}

// The objective alone needs the outage runs only if one of its terms is an outage.
bool needs_outage_runs(Detail detail, const std::vector<ObjectiveTerm>& objective) {
  return detail != Detail::objective ||
         std::any_of(objective.begin(), objective.end(), [](const ObjectiveTerm& t) {
           return t.kind == ObjectiveTerm::Kind::longest_outage;
         });
}

// Every placement's counts of replications [first, last), replication by replication
// (threads over replications; cached[i] holds replication first + i): each tile of each
// replication is read once for all placements.
std::vector<std::vector<ReplicationCounts>> count_placements(
    const SimulationSetup& setup, const std::vector<AttitudeHistory>& cached, std::size_t first,
    std::size_t last, int max_threads, std::span<const std::vector<Tracker>> placements,
    std::span<const std::vector<Device>> devices, const std::vector<ObjectiveTerm>& objective,
    Detail detail) {
  static const std::vector<Device> none;
  const std::size_t n = last - first;
  // Starting threads costs about 0.1 ms here (parallel_for starts them at every
  // call): below about a million tracker-steps of cached history (0.4 ms on one
  // core) one thread is faster. The result is the same for any thread count.
  constexpr std::size_t kMinTrackerStepsPerThread = 1'000'000;
  std::size_t trackers = 0;
  for (const auto& p : placements) trackers += p.size();
  const std::size_t work = setup.steps() * n * trackers;
  const bool all_cached = cached.size() == n;
  const int threads = all_cached && work < 2 * kMinTrackerStepsPerThread ? 1 : max_threads;
  const bool outage_runs = needs_outage_runs(detail, objective);
  const bool sets = needs_sets(setup, detail, objective);
  std::vector<std::vector<ReplicationCounts>> out(placements.size(),
                                                  std::vector<ReplicationCounts>(n));
  parallel_for(n, threads, [&](std::size_t i, std::size_t) {
    std::vector<ReplicationCounter> counters;
    counters.reserve(placements.size());
    for (std::size_t p = 0; p < placements.size(); ++p)
      counters.emplace_back(placements[p], devices.empty() ? none : devices[p],
                            setup.constants.earth_radius_m, setup.step_s, detail, outage_runs, sets,
                            &objective);
    feed_replication(setup, cached, first, first + i, counters);
    for (std::size_t p = 0; p < placements.size(); ++p) out[p][i] = counters[p].result();
  });
  return out;
}

}  // namespace

namespace {

// Replications [first, last) of evaluate_placement, counted (threads over replications).
std::vector<ReplicationCounts> count_range(const SimulationSetup& setup,
                                           const std::vector<Tracker>& trackers,
                                           const std::vector<Device>& devices,
                                           const std::vector<ObjectiveTerm>& objective,
                                           std::size_t first, std::size_t last, int threads) {
  const bool sets = needs_sets(setup, Detail::breakdown, objective);
  std::vector<ReplicationCounts> out(last > first ? last - first : 0);
  parallel_for(out.size(), threads, [&](std::size_t i, std::size_t) {
    ReplicationCounter counter(trackers, devices, setup.constants.earth_radius_m, setup.step_s,
                               Detail::breakdown, true, sets);
    feed_replication(setup, {}, 0, first + i, {&counter, 1});
    out[i] = counter.result();
  });
  return out;
}

// Every count of a replication as integers, and back: sizes first, then the values.
void pack(const ReplicationCounts& c, std::vector<std::uint64_t>& out) {
  out.push_back(c.trackers.size());
  for (const TrackerCounts& t : c.trackers)
    for (std::uint64_t v : {t.sky, t.sun, t.earth, t.moon, t.rate}) out.push_back(v);
  out.push_back(c.joint.at_least.size());
  out.insert(out.end(), c.joint.at_least.begin(), c.joint.at_least.end());
  out.push_back(c.joint.outages.size());
  for (const OutageCounts& o : c.joint.outages)
    for (std::uint64_t v : {o.count, o.longest_steps, o.total_steps}) out.push_back(v);
  out.push_back(c.joint.sets.size());
  out.insert(out.end(), c.joint.sets.begin(), c.joint.sets.end());
  out.push_back(c.by_mode.size());
  for (const ModeCounts& m : c.by_mode)
    for (const std::uint64_t* row : {m.steps, m.sky, m.sun, m.earth, m.moon, m.slewing})
      out.insert(out.end(), row, row + 4);
  out.push_back(c.devices.size());  // the sums travel as their bits: exact
  for (const DeviceCounts& d : c.devices) {
    for (std::uint64_t v : {d.steps, d.good, d.contacts, d.longest_gap, d.sunlit,
                            std::bit_cast<std::uint64_t>(d.sum)})
      out.push_back(v);
    for (int m = 0; m < 4; ++m) {
      out.push_back(d.mode_steps[m]);
      out.push_back(std::bit_cast<std::uint64_t>(d.mode_sum[m]));
    }
  }
}

ReplicationCounts unpack(const std::vector<std::uint64_t>& in, std::size_t& at) {
  const auto next = [&]() -> std::uint64_t {
    if (at >= in.size()) throw std::invalid_argument("packed replication counts end too soon");
    return in[at++];
  };
  const auto size = [&]() -> std::size_t {
    const std::uint64_t n = next();
    if (n > in.size()) throw std::invalid_argument("packed replication counts are malformed");
    return static_cast<std::size_t>(n);
  };
  ReplicationCounts c;
  c.trackers.resize(size());
  for (TrackerCounts& t : c.trackers)
    for (std::uint64_t* v : {&t.sky, &t.sun, &t.earth, &t.moon, &t.rate}) *v = next();
  c.joint.at_least.resize(size());
  for (std::uint64_t& v : c.joint.at_least) v = next();
  c.joint.outages.resize(size());
  for (OutageCounts& o : c.joint.outages)
    for (std::uint64_t* v : {&o.count, &o.longest_steps, &o.total_steps}) *v = next();
  c.joint.sets.resize(size());
  for (std::uint64_t& v : c.joint.sets) v = next();
  c.by_mode.resize(size());
  for (ModeCounts& m : c.by_mode)
    for (std::uint64_t* row : {m.steps, m.sky, m.sun, m.earth, m.moon, m.slewing})
      for (int k = 0; k < 4; ++k) row[k] = next();
  c.devices.resize(size());
  for (DeviceCounts& d : c.devices) {
    for (std::uint64_t* v : {&d.steps, &d.good, &d.contacts, &d.longest_gap, &d.sunlit})
      *v = next();
    d.sum = std::bit_cast<double>(next());
    for (int m = 0; m < 4; ++m) {
      d.mode_steps[m] = next();
      d.mode_sum[m] = std::bit_cast<double>(next());
    }
  }
  return c;
}

// Every placement's counts of this process's replications, packed for the team: per
// placement, its word count and then its replications.
std::vector<std::uint64_t> pack_placements(
    const std::vector<std::vector<ReplicationCounts>>& counts) {
  std::vector<std::uint64_t> out;
  for (const std::vector<ReplicationCounts>& placement : counts) {
    const std::size_t at = out.size();
    out.push_back(0);
    for (const ReplicationCounts& c : placement) pack(c, out);
    out[at] = out.size() - at - 1;
  }
  return out;
}

// What the team's gather gives process 0 (every process's pack_placements, in rank order)
// as each placement's counts of every replication, in replication order.
std::vector<std::vector<ReplicationCounts>> unpack_placements(const std::vector<std::uint64_t>& all,
                                                              std::size_t placements,
                                                              int processes) {
  std::vector<std::vector<ReplicationCounts>> out(placements);
  std::size_t at = 0;
  for (int r = 0; r < processes; ++r)
    for (std::size_t p = 0; p < placements; ++p) {
      if (at >= all.size() || all[at] > all.size() - at - 1)
        throw std::invalid_argument("gathered replication counts end too soon");
      const std::size_t end = at + 1 + static_cast<std::size_t>(all[at]);
      ++at;
      while (at < end) out[p].push_back(unpack(all, at));
      if (at != end) throw std::invalid_argument("gathered replication counts are malformed");
    }
  if (at != all.size()) throw std::invalid_argument("gathered replication counts run on");
  return out;
}

}  // namespace

Evaluation evaluate_placement(const SimulationSetup& setup, const std::vector<Tracker>& trackers,
                              const std::vector<ObjectiveTerm>& objective,
                              const ExecutionContext& run, const std::vector<Device>& devices) {
  const int threads = run.threads;
  if (ReplicationTeam* team = run.team) {
    const std::size_t R = setup.replications;
    const std::vector<std::uint64_t> all = team->gather(count_replications(
        setup, trackers, objective, team->first(R), team->last(R), threads, devices));
    if (!team->root()) return {};
    return evaluation_from_counts(all, setup, trackers, objective);
  }
  std::vector<ReplicationCounts> per_replication =
      count_range(setup, trackers, devices, objective, 0, setup.replications, threads);
  return finish(per_replication, setup, trackers, objective,
                needs_sets(setup, Detail::breakdown, objective));
}

std::vector<std::uint64_t> count_replications(const SimulationSetup& setup,
                                              const std::vector<Tracker>& trackers,
                                              const std::vector<ObjectiveTerm>& objective,
                                              std::size_t first, std::size_t last, int threads,
                                              const std::vector<Device>& devices) {
  std::vector<std::uint64_t> packed;
  for (const ReplicationCounts& c : count_range(setup, trackers, devices, objective, first,
                                                std::min(last, setup.replications), threads))
    pack(c, packed);
  return packed;
}

Evaluation evaluation_from_counts(const std::vector<std::uint64_t>& packed,
                                  const SimulationSetup& setup,
                                  const std::vector<Tracker>& trackers,
                                  const std::vector<ObjectiveTerm>& objective) {
  std::vector<ReplicationCounts> per_replication;
  std::size_t at = 0;
  while (at < packed.size()) {
    per_replication.push_back(unpack(packed, at));
    if (per_replication.back().trackers.size() != trackers.size())
      throw std::invalid_argument("packed counts of another number of trackers");
  }
  if (per_replication.size() != setup.replications)
    throw std::invalid_argument("packed counts of " + std::to_string(per_replication.size()) +
                                " replications, expected " + std::to_string(setup.replications));
  return finish(per_replication, setup, trackers, objective,
                needs_sets(setup, Detail::breakdown, objective));
}

HistoryCache::HistoryCache(const SimulationSetup& setup, const ExecutionContext& run)
    : setup_(setup),
      threads_(resolve_threads(run.threads)),
      team_(run.team),
      first_(team_ ? team_->first(setup.replications) : 0),
      last_(team_ ? team_->last(setup.replications) : setup.replications) {
  const std::size_t max_bytes = run.cache_bytes;
  const std::size_t per_replication = setup.steps() * history_bytes_per_step(setup);
  const std::size_t mine = last_ - first_;
  const std::size_t fit = per_replication == 0 ? mine : max_bytes / per_replication;
  histories_.resize(std::min(mine, fit));
  parallel_for(histories_.size(), threads_, [&](std::size_t i, std::size_t) {
    histories_[i] = build_history(setup_, first_ + i);
  });
}

std::size_t HistoryCache::cached_bytes() const {
  return histories_.size() * setup_.steps() * history_bytes_per_step(setup_);
}

std::vector<Evaluation> HistoryCache::count_and_finish(
    std::span<const std::vector<Tracker>> placements, std::span<const std::vector<Device>> devices,
    const std::vector<ObjectiveTerm>& objective, Detail detail) const {
  std::vector<std::vector<ReplicationCounts>> counts = count_placements(
      setup_, histories_, first_, last_, threads_, placements, devices, objective, detail);
  if (team_) {
    const std::vector<std::uint64_t> all = team_->gather(pack_placements(counts));
    if (!team_->root()) return std::vector<Evaluation>(placements.size());
    counts = unpack_placements(all, placements.size(), team_->size());
  }
  const bool sets = needs_sets(setup_, detail, objective);
  std::vector<Evaluation> out;
  for (std::size_t p = 0; p < counts.size(); ++p)
    out.push_back(finish(counts[p], setup_, placements[p], objective, sets));
  return out;
}

Evaluation HistoryCache::evaluate(const std::vector<Tracker>& trackers,
                                  const std::vector<ObjectiveTerm>& objective, bool breakdown,
                                  const std::vector<Device>& devices) const {
  return count_and_finish({&trackers, 1}, {&devices, 1}, objective,
                          breakdown ? Detail::breakdown : Detail::counts)
      .front();
}

double HistoryCache::objective(const std::vector<Tracker>& trackers,
                               const std::vector<ObjectiveTerm>& objective,
                               const std::vector<Device>& devices) const {
  return count_and_finish({&trackers, 1}, {&devices, 1}, objective, Detail::objective)
      .front()
      .objective;
}

std::vector<Evaluation> HistoryCache::objective_evaluations(
    std::span<const std::vector<Tracker>> placements, const std::vector<ObjectiveTerm>& objective,
    std::span<const std::vector<Device>> devices) const {
  if (placements.empty()) return {};
  if (!devices.empty() && devices.size() != placements.size())
    throw std::logic_error("objective_evaluations: one device list per placement, or none");
  return count_and_finish(placements, devices, objective, Detail::objective);
}

std::vector<double> HistoryCache::objectives(std::span<const std::vector<Tracker>> placements,
                                             const std::vector<ObjectiveTerm>& objective,
                                             std::span<const std::vector<Device>> devices) const {
  std::vector<double> out;
  for (const Evaluation& ev : objective_evaluations(placements, objective, devices))
    out.push_back(ev.objective);
  return out;
}

}  // namespace stplace
