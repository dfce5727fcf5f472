#include "stplace/simulation/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "stplace/model/kernels/kernels.hpp"

namespace stplace {

JointCounter::JointCounter(std::size_t trackers, bool outage_runs, bool count_sets)
    : n_(trackers),
      outage_runs_(outage_runs),
      at_least_(trackers, 0),
      outages_(trackers),
      run_(trackers, 0) {
  if (count_sets) {
    if (trackers > kMaxAccuracyTrackers)
      throw std::invalid_argument("JointCounter: the sets of " + std::to_string(trackers) +
                                  " trackers, at most " + std::to_string(kMaxAccuracyTrackers));
    sets_.assign(std::size_t{1} << trackers, 0);
  }
}

namespace {

// The steps of `mask` split by trackers t, t + 1, ...: each tracker halves the steps
// into those it sees sky at and those it does not; an empty half stops there, so a
// word costs work for the sets it holds only.
void split_sets(const std::uint64_t* rows, std::size_t n, std::size_t w, std::size_t t,
                std::uint64_t mask, std::uint32_t set, std::uint64_t* sets) {
  if (mask == 0) return;
  if (t == n) {
    sets[set] += static_cast<std::uint64_t>(__builtin_popcountll(mask));
    return;
  }
  const std::uint64_t row = rows[t * kTileWords + w];
  split_sets(rows, n, w, t + 1, mask & ~row, set, sets);
  split_sets(rows, n, w, t + 1, mask & row, set | (std::uint32_t{1} << t), sets);
}

}  // namespace

void count_sets(const std::uint64_t* rows, std::size_t n, std::size_t steps, std::uint64_t* sets) {
  for (std::size_t w = 0; w * 64 < steps; ++w) {
    const std::size_t valid = std::min<std::size_t>(64, steps - 64 * w);
    split_sets(rows, n, w, 0, valid == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << valid) - 1, 0,
               sets);
  }
}

namespace {

struct RunState {
  std::uint64_t run, longest, total, starts;
};

// Whether x has a run of at least `length` set bits (1 <= length <= 64): y marks
// the bits that start `have` set bits, doubled until the rest of `length` is
// at most `have` more.
bool has_run_of(std::uint64_t x, int length) {
  std::uint64_t y = x;
  int have = 1;
  while (2 * have <= length) {
    y &= y >> have;
    have *= 2;
  }
  if (have < length) y &= y >> (length - have);
  return y != 0;
}

int longest_run(std::uint64_t x) {  // rare: only when it can beat the longest so far
  int n = 0;
  for (; x; ++n) x &= x >> 1;
  return n;
}

// One m's outage steps, 64 a word (bit set: fewer than m trackers see sky):
// counts them, counts the runs that start here and carries the open run. A
// word costs the same whatever its runs: the run at its start extends the open
// run, the one at its end opens the next, and the runs inside are walked only
// when one could be longer than the longest so far (never once that is 62 or more).
[[gnu::always_inline]] inline void walk_outage_words_body(const std::uint64_t* at_least,
                                                          std::size_t steps, RunState& s) {
  const std::size_t n_words = (steps + 63) / 64;
  std::uint64_t previous =
      s.run > 0;  // the step before this piece was out exactly when a run is open
  for (std::size_t w = 0; w < n_words; ++w) {
    const int valid = static_cast<int>(std::min<std::size_t>(64, steps - 64 * w));
    const std::uint64_t in_window =
        valid == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << valid) - 1;
    const std::uint64_t x = ~at_least[w] & in_window;
    s.total += static_cast<std::uint64_t>(__builtin_popcountll(x));
    // A run starts where a step is out and the one before is not (one cut by the window's start
    // counts).
    s.starts += static_cast<std::uint64_t>(__builtin_popcountll(x & ~((x << 1) | previous)));
    previous = (x >> (valid - 1)) & 1u;
    if (x == 0) {  // sky throughout: the open run ends before this word
      s.longest = std::max(s.longest, s.run);
      s.run = 0;
      continue;
    }
    if (x == in_window) {  // out throughout
      s.run += static_cast<std::uint64_t>(valid);
      continue;
    }
    // Sky somewhere in the word: the run at its start closes the open run.
    const int lead = __builtin_ctzll(~x);
    s.longest = std::max(s.longest, s.run + static_cast<std::uint64_t>(lead));
    const int trail = __builtin_clzll(~(x << (64 - valid)));  // out steps at the word's end
    const std::uint64_t trail_bits =
        trail ? ((std::uint64_t{1} << trail) - 1) << (valid - trail) : 0;
    const std::uint64_t inside = x & ~((std::uint64_t{1} << lead) - 1) & ~trail_bits;
    if (inside != 0 && s.longest < 62 && has_run_of(inside, static_cast<int>(s.longest) + 1))
      s.longest = static_cast<std::uint64_t>(longest_run(inside));
    s.run = static_cast<std::uint64_t>(trail);
  }
  s.longest = std::max(s.longest, s.run);
}

// The steps of one at-least row that are set (the row's bits past `steps` are 0).
[[gnu::always_inline]] inline std::uint64_t count_set_body(const std::uint64_t* row,
                                                           std::size_t steps) {
  std::uint64_t n = 0;
  for (std::size_t w = 0; w < (steps + 63) / 64; ++w)
    n += static_cast<std::uint64_t>(__builtin_popcountll(row[w]));
  return n;
}

// Both bodies are compiled twice, with and without the POPCNT instruction, and
// chosen at run time: without it, __builtin_popcountll (no -march) is a call into
// libgcc that cost a third of a placement evaluation. Not GCC's target_clones:
// its load-time ifunc resolver runs before ThreadSanitizer's runtime is ready and
// crashes every TSan build at start-up.
#if defined(__x86_64__) || defined(__i386__)
bool have_popcnt() {
  static const bool yes = __builtin_cpu_supports("popcnt");
  return yes;
}
__attribute__((target("popcnt"))) void walk_outage_words_popcnt(const std::uint64_t* at_least,
                                                                std::size_t steps, RunState& s) {
  walk_outage_words_body(at_least, steps, s);
}
__attribute__((target("popcnt"))) std::uint64_t count_set_popcnt(const std::uint64_t* row,
                                                                 std::size_t steps) {
  return count_set_body(row, steps);
}
#endif

void walk_outage_words(const std::uint64_t* at_least, std::size_t steps, RunState& s) {
#if defined(__x86_64__) || defined(__i386__)
  if (have_popcnt()) return walk_outage_words_popcnt(at_least, steps, s);
#endif
  walk_outage_words_body(at_least, steps, s);
}

std::uint64_t count_set(const std::uint64_t* row, std::size_t steps) {
#if defined(__x86_64__) || defined(__i386__)
  if (have_popcnt()) return count_set_popcnt(row, steps);
#endif
  return count_set_body(row, steps);
}

}  // namespace

void JointCounter::add(std::span<const std::uint8_t* const> sky, std::size_t steps) {
  if (!sets_.empty()) {  // the rows as bits, a tile at a time
    sky_bits_.resize(n_ * kTileWords);
    for (std::size_t begin = 0; begin < steps; begin += kTileSteps) {
      const std::size_t n = std::min(kTileSteps, steps - begin);
      std::fill(sky_bits_.begin(), sky_bits_.end(), 0);
      for (std::size_t t = 0; t < n_; ++t)
        for (std::size_t k = 0; k < n; ++k)
          sky_bits_[t * kTileWords + k / 64] |= std::uint64_t{sky[t][begin + k] != 0} << (k % 64);
      count_sets(sky_bits_.data(), n_, n, sets_.data());
    }
  }
  // c_k, tracker by tracker (a vectorisable sum of bytes).
  c_.assign(steps, 0);
  for (std::size_t t = 0; t < n_; ++t) {
    const std::uint8_t* row = sky[t];
    for (std::size_t k = 0; k < steps; ++k) c_[k] = static_cast<std::uint8_t>(c_[k] + row[k]);
  }
  add_coverage(c_.data(), steps);
}

void JointCounter::add_coverage(const std::uint8_t* coverage, std::size_t steps) {
  at_least_bits_.resize(n_ * kTileWords);
  for (std::size_t begin = 0; begin < steps; begin += kTileSteps) {
    const std::size_t n = std::min(kTileSteps, steps - begin);
    std::fill(at_least_bits_.begin(), at_least_bits_.end(), 0);
    set_at_least_bits(coverage + begin, 0, n, n_, at_least_bits_.data());
    add_at_least(at_least_bits_.data(), n);
  }
}

void JointCounter::add_sky_bits(const std::uint64_t* sky_bits, std::size_t steps) {
  if (!sets_.empty()) count_sets(sky_bits, n_, steps, sets_.data());
  // Tracker by tracker: at least m + 1 of the first t + 1 see sky where at least m + 1
  // of the first t did, or m of them and tracker t does (m downwards: row m - 1 is
  // still the first t's).
  at_least_bits_.assign(n_ * kTileWords, 0);
  const std::size_t words = (steps + 63) / 64;
  std::uint64_t* a = at_least_bits_.data();
  for (std::size_t t = 0; t < n_; ++t) {
    const std::uint64_t* row = sky_bits + t * kTileWords;
    for (std::size_t m = t; m > 0; --m)
      for (std::size_t w = 0; w < words; ++w)
        a[m * kTileWords + w] |= a[(m - 1) * kTileWords + w] & row[w];
    for (std::size_t w = 0; w < words; ++w) a[w] |= row[w];
  }
  add_at_least(a, steps);
}

void JointCounter::add_at_least(const std::uint64_t* at_least, std::size_t steps) {
  for (std::size_t i = 0; i < n_; ++i) {  // m = i + 1
    if (!outage_runs_) {
      at_least_[i] += count_set(at_least + i * kTileWords, steps);
      continue;
    }
    RunState s{run_[i], outages_[i].longest_steps, 0, 0};
    walk_outage_words(at_least + i * kTileWords, steps, s);
    at_least_[i] += steps - s.total;
    outages_[i].count += s.starts;
    outages_[i].total_steps += s.total;
    outages_[i].longest_steps = s.longest;
    run_[i] = s.run;
  }
}

JointCounts JointCounter::result() const {
  return {at_least_, outages_, sets_};
}

JointCounts joint_counts(std::span<const std::uint8_t* const> sky, std::size_t steps,
                         bool count_sets) {
  JointCounter counter(sky.size(), true, count_sets);
  counter.add(sky, steps);
  return counter.result();
}

void add_mode_counts(const AttitudeHistory& history, std::size_t begin, std::size_t end,
                     const std::uint8_t* causes, ModeCounts& out) {
  for (std::size_t k = begin; k < end; ++k) {
    const auto m = static_cast<std::size_t>(history.mode[k]);
    const std::uint8_t c = causes[k - begin];
    ++out.steps[m];
    out.sun[m] += c & 1u;
    out.earth[m] += (c >> 1) & 1u;
    out.moon[m] += (c >> 2) & 1u;
    out.structure[m] += (c >> 4) & 1u;
    out.star_poor[m] += (c >> 5) & 1u;
    out.sky[m] += c == 0;
    if (!history.slewing.empty()) out.slewing[m] += history.slewing[k];
  }
}

Estimate estimate(std::span<const double> values) {
  const auto R = static_cast<double>(values.size());
  Estimate e;
  if (values.empty()) return e;
  double sum = 0;
  for (double v : values) sum += v;
  e.mean = sum / R;
  if (values.size() < 2) {
    e.se = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  double squares = 0;
  for (double v : values) squares += (v - e.mean) * (v - e.mean);
  e.se = std::sqrt(squares / (R - 1.0) / R);
  return e;
}

Evaluation::Accuracy accuracy_measures(const KnowledgeModel& knowledge,
                                       const std::vector<JointCounts>& joint, std::size_t steps) {
  const std::size_t R = joint.size(), T = knowledge.trackers(), sets = std::size_t{1} << T;
  std::vector<std::uint64_t> pooled(sets, 0);
  for (const JointCounts& j : joint) {
    if (j.sets.size() != sets)
      throw std::logic_error("accuracy_measures: the replications' sets were not counted");
    for (std::size_t v = 0; v < sets; ++v) pooled[v] += j.sets[v];
  }
  // Each set that occurs (and each it becomes when one tracker fails) solved once.
  std::vector<std::optional<SetKnowledge>> known(sets);
  auto of = [&](std::size_t v) -> const SetKnowledge& {
    if (!known[v]) known[v] = knowledge.knowledge(static_cast<std::uint32_t>(v));
    return *known[v];
  };
  Evaluation::Accuracy a;
  const auto K = static_cast<double>(steps);
  std::vector<double> met(R);
  for (std::size_t r = 0; r < R; ++r) {
    std::uint64_t n = 0;
    for (std::size_t v = 0; v < sets; ++v)
      if (joint[r].sets[v] && of(v).met) n += joint[r].sets[v];
    met[r] = static_cast<double>(n) / K;
  }
  a.met = estimate(met);
  for (std::size_t t = 0; t < T; ++t) {
    const std::size_t keep = (sets - 1) & ~(std::size_t{1} << t);
    for (std::size_t r = 0; r < R; ++r) {
      std::uint64_t n = 0;
      for (std::size_t v = 0; v < sets; ++v)
        if (joint[r].sets[v] && of(v & keep).met) n += joint[r].sets[v];
      met[r] = static_cast<double>(n) / K;
    }
    a.met_without.push_back(estimate(met));
  }
  // Pooled over every step of every replication: the means over steps with a tracker,
  // the 95th percentile (nearest rank) over all of them, the empty set's infinity too.
  double worst = 0, x = 0, y = 0, z = 0;
  std::uint64_t with = 0, all = 0;
  a.steps_with.assign(T + 1, 0);
  std::vector<std::pair<double, std::uint64_t>> by_error;
  for (std::size_t v = 0; v < sets; ++v) {
    if (!pooled[v]) continue;
    all += pooled[v];
    a.steps_with[static_cast<std::size_t>(__builtin_popcountll(v))] += pooled[v];
    const SetKnowledge& k = of(v);
    by_error.emplace_back(k.worst_rad, pooled[v]);
    if (v == 0) continue;
    const auto c = static_cast<double>(pooled[v]);
    worst += c * k.worst_rad;
    x += c * k.axis_rad.x, y += c * k.axis_rad.y, z += c * k.axis_rad.z;
    with += pooled[v];
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double w = static_cast<double>(with);
  a.mean_worst_rad = with ? worst / w : nan;
  a.mean_axis_rad = with ? Vec3{x / w, y / w, z / w} : Vec3{nan, nan, nan};
  std::sort(by_error.begin(), by_error.end());
  const auto rank = static_cast<std::uint64_t>(std::ceil(0.95 * static_cast<double>(all)));
  std::uint64_t below = 0;
  a.p95_worst_rad = nan;
  for (const auto& [error, count] : by_error) {
    below += count;
    if (below >= rank) {
      a.p95_worst_rad = error;
      break;
    }
  }
  return a;
}

Evaluation aggregate(const std::vector<std::vector<TrackerCounts>>& tracker_counts,
                     const std::vector<JointCounts>& joint, std::size_t steps, double step_s,
                     const KnowledgeModel* knowledge) {
  Evaluation ev;
  const std::size_t R = tracker_counts.size();
  const std::size_t n = R ? tracker_counts[0].size() : 0;
  ev.steps = steps;
  ev.replications = R;
  ev.step_s = step_s;
  const auto K = static_cast<double>(steps);
  std::vector<double> sky(R), sun(R), earth(R), moon(R), rate(R), structure(R), poor(R), mean(R);
  for (std::size_t t = 0; t < n; ++t) {
    for (std::size_t r = 0; r < R; ++r) {
      sky[r] = static_cast<double>(tracker_counts[r][t].sky) / K;
      sun[r] = static_cast<double>(tracker_counts[r][t].sun) / K;
      earth[r] = static_cast<double>(tracker_counts[r][t].earth) / K;
      moon[r] = static_cast<double>(tracker_counts[r][t].moon) / K;
      rate[r] = static_cast<double>(tracker_counts[r][t].rate) / K;
      structure[r] = static_cast<double>(tracker_counts[r][t].structure) / K;
      poor[r] = static_cast<double>(tracker_counts[r][t].star_poor) / K;
      mean[r] = static_cast<double>(tracker_counts[r][t].star_sum) / K;
    }
    Evaluation::PerTracker pt;
    pt.t_rel = estimate(sky), pt.sun_blinded = estimate(sun), pt.earth_blocked = estimate(earth);
    pt.moon_blinded = estimate(moon);
    pt.rate_limited = estimate(rate);
    pt.structure_blinded = estimate(structure);
    pt.star_poor = estimate(poor);
    pt.mean_stars = estimate(mean);
    for (std::size_t r = 0; r < R; ++r)
      if (tracker_counts[r][t].star_min != UINT32_MAX)
        pt.min_stars_seen = pt.min_stars_seen < 0
                                ? tracker_counts[r][t].star_min
                                : std::min<long>(pt.min_stars_seen, tracker_counts[r][t].star_min);
    ev.trackers.push_back(pt);
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> a(R);
    Evaluation::Outage o;
    o.m = static_cast<int>(i + 1);
    std::uint64_t longest = 0, total = 0;
    for (std::size_t r = 0; r < R; ++r) {
      a[r] = static_cast<double>(joint[r].at_least[i]) / K;
      o.count += joint[r].outages[i].count;
      total += joint[r].outages[i].total_steps;
      longest = std::max(longest, joint[r].outages[i].longest_steps);
    }
    ev.at_least.push_back(estimate(a));
    o.longest_s = static_cast<double>(longest) * step_s;
    o.mean_s = o.count ? static_cast<double>(total) * step_s / static_cast<double>(o.count) : 0.0;
    ev.outages.push_back(o);
  }
  if (knowledge) ev.accuracy = accuracy_measures(*knowledge, joint, steps);
  return ev;
}

std::vector<Evaluation::PerDevice> aggregate_devices(
    const std::vector<std::vector<DeviceCounts>>& device_counts, std::size_t steps, double step_s,
    double period_s) {
  const std::size_t R = device_counts.size(), n = R ? device_counts[0].size() : 0;
  const auto K = static_cast<double>(steps);
  const double orbits = K * step_s / period_s;  // Keplerian periods in a window
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Evaluation::PerDevice> out(n);
  std::vector<double> good(R), mean(R), contacts(R);
  for (std::size_t d = 0; d < n; ++d) {
    Evaluation::PerDevice& pd = out[d];
    double sunlit_sum = 0, mode_sum[4] = {};
    std::uint64_t sunlit = 0, mode_steps[4] = {}, longest = 0;
    for (std::size_t r = 0; r < R; ++r) {
      const DeviceCounts& c = device_counts[r][d];
      good[r] = static_cast<double>(c.good) / K;
      mean[r] = c.sum / K;
      contacts[r] = static_cast<double>(c.contacts) / orbits;
      longest = std::max(longest, c.longest_gap);
      sunlit_sum += c.sum;  // the panel's eclipse steps add 0
      sunlit += c.sunlit;
      for (std::size_t m = 0; m < 4; ++m)
        mode_sum[m] += c.mode_sum[m], mode_steps[m] += c.mode_steps[m];
    }
    pd.sun_free = pd.linked = estimate(good);
    pd.earth_view_factor = pd.power_factor = estimate(mean);
    pd.contacts_per_orbit = estimate(contacts);
    pd.contact_time_per_orbit_s = pd.linked.mean * period_s;
    pd.longest_gap_s = static_cast<double>(longest) * step_s;
    pd.power_factor_sunlit = sunlit ? sunlit_sum / static_cast<double>(sunlit) : nan;
    for (std::size_t m = 0; m < 4; ++m)
      pd.power_factor_by_mode[m] =
          mode_steps[m] ? mode_sum[m] / static_cast<double>(mode_steps[m]) : nan;
  }
  return out;
}

double device_field_value(const Evaluation::PerDevice& d, DeviceField field) {
  switch (field) {
    case DeviceField::sun_free:
      return d.sun_free.mean;
    case DeviceField::earth_view_factor:
      return d.earth_view_factor.mean;
    case DeviceField::linked:
      return d.linked.mean;
    case DeviceField::contacts_per_orbit:
      return d.contacts_per_orbit.mean;
    case DeviceField::longest_gap_s:
      return d.longest_gap_s;
    case DeviceField::power_factor:
      return d.power_factor.mean;
  }
  return 0;
}

std::vector<double> objective_per_replication(
    const std::vector<std::vector<TrackerCounts>>& tracker_counts,
    const std::vector<JointCounts>& joint, std::size_t steps, double step_s,
    const std::vector<ObjectiveTerm>& terms, const KnowledgeModel* knowledge,
    const std::vector<std::vector<DeviceCounts>>* device_counts, double period_s) {
  const bool accuracy =
      knowledge && std::any_of(terms.begin(), terms.end(), [](const ObjectiveTerm& t) {
        return t.kind == ObjectiveTerm::Kind::accuracy_met;
      });
  std::vector<double> values;
  for (std::size_t r = 0; r < tracker_counts.size(); ++r) {
    Evaluation ev =
        aggregate({tracker_counts[r]}, {joint[r]}, steps, step_s, accuracy ? knowledge : nullptr);
    if (device_counts)
      ev.devices = aggregate_devices({(*device_counts)[r]}, steps, step_s, period_s);
    values.push_back(objective_value(ev, terms));
  }
  return values;
}

}  // namespace stplace
