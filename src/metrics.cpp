#include "stplace/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace stplace {

JointCounter::JointCounter(std::size_t trackers)
    : n_(trackers), at_least_(trackers, 0), outages_(trackers), run_(trackers, 0) {}

namespace {

// Bit j of words[j / 64] (least significant first) = 1 when c[j] < m: the
// outage steps of one m, 64 steps a word, so that runs are walked a word at a
// time and counted with popcount instead of step by step.
void outage_bits(const std::uint8_t* c, std::size_t steps, std::uint8_t m, std::uint64_t* words) {
  const std::size_t n_words = (steps + 63) / 64;
  std::fill(words, words + n_words, 0);
  std::size_t k = 0;
#if defined(__SSE2__)
  const __m128i below = _mm_set1_epi8(static_cast<char>(m - 1));
  for (; k + 16 <= steps; k += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(c + k));
    const auto bits = static_cast<std::uint64_t>(static_cast<std::uint32_t>(
        _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_min_epu8(v, below), v))));  // c <= m - 1, unsigned
    words[k / 64] |= bits << (k % 64);
  }
#endif
  for (; k < steps; ++k) words[k / 64] |= static_cast<std::uint64_t>(c[k] < m) << (k % 64);
}

int lowest_set_bit(std::uint64_t x) {  // x != 0
  return __builtin_ctzll(x);
}

}  // namespace

void JointCounter::add(std::span<const std::uint8_t* const> sky, std::size_t steps) {
  // c_k, tracker by tracker (a vectorisable sum of bytes).
  c_.assign(steps, 0);
  for (std::size_t t = 0; t < n_; ++t) {
    const std::uint8_t* row = sky[t];
    for (std::size_t k = 0; k < steps; ++k) c_[k] = static_cast<std::uint8_t>(c_[k] + row[k]);
  }
  add_coverage(c_.data(), steps);
}

void JointCounter::add_coverage(const std::uint8_t* coverage, std::size_t steps) {
  const std::size_t n_words = (steps + 63) / 64;
  words_.resize(n_words);
  for (std::size_t i = 0; i < n_; ++i) {  // m = i + 1: an outage step has c_k <= i
    outage_bits(coverage, steps, static_cast<std::uint8_t>(i + 1), words_.data());
    // The step before this piece was out exactly when a run is open.
    std::uint64_t run = run_[i], longest = outages_[i].longest_steps, previous = run > 0;
    std::uint64_t total = 0, starts = 0;
    for (std::size_t w = 0; w < n_words; ++w) {
      const int valid = static_cast<int>(std::min<std::size_t>(64, steps - 64 * w));
      const std::uint64_t x = words_[w];
      total += static_cast<std::uint64_t>(__builtin_popcountll(x));
      // A run starts where a step is out and the one before is not (one cut by the window's start
      // counts).
      starts += static_cast<std::uint64_t>(__builtin_popcountll(x & ~((x << 1) | previous)));
      previous = (x >> (valid - 1)) & 1u;
      int pos = 0;
      while (pos < valid) {
        const std::uint64_t rest = x >> pos;
        if (rest & 1u) {  // in an outage: its length within this word
          const std::uint64_t sky_after = ~rest;
          const int length =
              std::min(valid - pos, sky_after ? lowest_set_bit(sky_after) : 64 - pos);
          run += static_cast<std::uint64_t>(length);
          pos += length;
        } else {  // a step with sky closes the open run
          longest = std::max(longest, run);
          run = 0;
          if (rest == 0) break;  // sky to the end of the word
          pos += lowest_set_bit(rest);
        }
      }
      longest = std::max(longest, run);
    }
    at_least_[i] += steps - total;
    outages_[i].count += starts;
    outages_[i].total_steps += total;
    outages_[i].longest_steps = longest;
    run_[i] = run;
  }
}

JointCounts JointCounter::result() const {
  return {at_least_, outages_};
}

JointCounts joint_counts(std::span<const std::uint8_t* const> sky, std::size_t steps) {
  JointCounter counter(sky.size());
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
    out.sky[m] += c == 0;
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

std::string ObjectiveTerm::key() const {
  switch (kind) {
    case Kind::mean_t_rel:
      return "mean_t_rel";
    case Kind::min_t_rel:
      return "min_t_rel";
    case Kind::at_least:
      return "at_least_" + std::to_string(m);
    case Kind::longest_outage:
      return "longest_outage_" + std::to_string(m);
  }
  return "";
}

Evaluation aggregate(const std::vector<std::vector<TrackerCounts>>& tracker_counts,
                     const std::vector<JointCounts>& joint, std::size_t steps, double step_s) {
  Evaluation ev;
  const std::size_t R = tracker_counts.size();
  const std::size_t n = R ? tracker_counts[0].size() : 0;
  ev.steps = steps;
  ev.replications = R;
  ev.step_s = step_s;
  const auto K = static_cast<double>(steps);
  std::vector<double> sky(R), sun(R), earth(R);
  for (std::size_t t = 0; t < n; ++t) {
    for (std::size_t r = 0; r < R; ++r) {
      sky[r] = static_cast<double>(tracker_counts[r][t].sky) / K;
      sun[r] = static_cast<double>(tracker_counts[r][t].sun) / K;
      earth[r] = static_cast<double>(tracker_counts[r][t].earth) / K;
    }
    ev.trackers.push_back({estimate(sky), estimate(sun), estimate(earth), ModeCounts{}});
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
  return ev;
}

std::vector<double> objective_per_replication(
    const std::vector<std::vector<TrackerCounts>>& tracker_counts,
    const std::vector<JointCounts>& joint, std::size_t steps, double step_s,
    const std::vector<ObjectiveTerm>& terms) {
  std::vector<double> values;
  for (std::size_t r = 0; r < tracker_counts.size(); ++r)
    values.push_back(
        objective_value(aggregate({tracker_counts[r]}, {joint[r]}, steps, step_s), terms));
  return values;
}

double objective_value(const Evaluation& ev, const std::vector<ObjectiveTerm>& terms) {
  double sum = 0;
  const double window_s = static_cast<double>(ev.steps) * ev.step_s;
  for (const ObjectiveTerm& term : terms) {
    double value = 0;
    switch (term.kind) {
      case ObjectiveTerm::Kind::mean_t_rel:
        for (const auto& t : ev.trackers) value += t.t_rel.mean;
        value /= static_cast<double>(ev.trackers.size());
        break;
      case ObjectiveTerm::Kind::min_t_rel:
        value = std::numeric_limits<double>::infinity();
        for (const auto& t : ev.trackers) value = std::min(value, t.t_rel.mean);
        break;
      case ObjectiveTerm::Kind::at_least:
        value = ev.at_least.at(static_cast<std::size_t>(term.m - 1)).mean;
        break;
      case ObjectiveTerm::Kind::longest_outage:
        value = ev.outages.at(static_cast<std::size_t>(term.m - 1)).longest_s / window_s;
        break;
    }
    sum += term.weight * value;
  }
  return sum;
}

}  // namespace stplace
