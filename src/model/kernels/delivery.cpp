// docs/model.md 14's delivery rule on bit rows, tile after tile, and the trackers'
// verdicts one step at a time (the timeline's).
#include "stplace/model/kernels/delivery.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace stplace {

namespace {

// The delivery rule's recurrence (apply_delivery_rule) on one word of `bits` steps,
// in closed form: r is the run of good steps before the word, held at c + 1. A step
// in the word's leading run of good steps (steps 0 .. p - 1) delivers once r plus its
// own run exceeds c; any later step delivers when the c + 1 steps ending at it, all
// inside the word, are good: the word eroded by c (shifted ANDs, doubling the window,
// none left when c >= 64).
std::uint64_t deliver_word(std::uint64_t good, unsigned bits, std::uint64_t c, std::uint64_t& r) {
  constexpr std::uint64_t kOnes = ~std::uint64_t{0};
  const std::uint64_t all = bits == 64 ? kOnes : (std::uint64_t{1} << bits) - 1;
  good &= all;
  std::uint64_t eroded = 0;
  if (c < 64) {
    const unsigned window = static_cast<unsigned>(c) + 1;
    unsigned len = 1;
    eroded = good;
    for (; 2 * len <= window; len *= 2) eroded &= eroded << len;
    eroded &= eroded << (window - len);
  }
  const auto p = static_cast<unsigned>(std::countr_one(good));
  const std::uint64_t leading = p >= 64 ? kOnes : (std::uint64_t{1} << p) - 1;
  const std::uint64_t wait = r >= c ? 0 : c - r;
  const std::uint64_t waited = wait >= 64 ? 0 : kOnes << wait;
  const auto last = static_cast<std::uint64_t>(std::countl_one(good << (64 - bits)));
  r = p >= bits ? std::min<std::uint64_t>(r + bits, c + 1) : std::min<std::uint64_t>(last, c + 1);
  return (eroded | (leading & waited)) & all;
}

// More spans than this and a step's verdict is its table look-up instead (span_word).
constexpr std::size_t kMaxSpans = 8;

// The bits of 64 steps' angle indices (index[0 .. 63]) that the part obstructs: two
// compares a span for 8 steps at a time (the indices are below 1440, so signed compares
// serve). The same bits as looking each index up in PartBlocking::at_angle.
std::uint64_t span_word(const std::uint16_t* index, const PartBlocking& part) {
#if defined(__SSE2__)
  __m128i below[kMaxSpans], above[kMaxSpans];  // first - 1 and first + count
  const std::size_t spans = part.spans.size();
  for (std::size_t s = 0; s < spans; ++s) {
    below[s] = _mm_set1_epi16(static_cast<short>(part.spans[s][0] - 1));
    above[s] = _mm_set1_epi16(static_cast<short>(part.spans[s][0] + part.spans[s][1]));
  }
  std::uint64_t word = 0;
  for (int q = 0; q < 4; ++q) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(index + 16 * q));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(index + 16 * q + 8));
    __m128i in_a = _mm_setzero_si128(), in_b = _mm_setzero_si128();
    for (std::size_t s = 0; s < spans; ++s) {
      in_a = _mm_or_si128(
          in_a, _mm_and_si128(_mm_cmpgt_epi16(a, below[s]), _mm_cmplt_epi16(a, above[s])));
      in_b = _mm_or_si128(
          in_b, _mm_and_si128(_mm_cmpgt_epi16(b, below[s]), _mm_cmplt_epi16(b, above[s])));
    }
    const auto mask = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_packs_epi16(in_a, in_b)));
    word |= std::uint64_t{mask & 0xffffu} << (16 * q);
  }
  return part.clear_spans ? ~word : word;
#else
  std::uint64_t word = 0;
  for (std::size_t j = 0; j < 64; ++j) word |= std::uint64_t{part.at_angle[index[j]]} << j;
  return word;
#endif
}

// The steps [begin, begin + n) of h that no moving part obstructs (docs/model.md 20), as
// a bit row built word by word from the tracker's table; returns the obstructed steps.
std::uint64_t clear_of_parts(const Tracker& tr, const AttitudeHistory& h, std::size_t begin,
                             std::size_t n, std::uint64_t* clear) {
  const std::size_t words = (n + 63) / 64;
  for (std::size_t w = 0; w < words; ++w) clear[w] = ~std::uint64_t{0};
  for (std::size_t p = 0; p < tr.part_blocked->size(); ++p) {
    const PartBlocking& part = (*tr.part_blocked)[p];
    if (!part.ever()) continue;
    const std::uint8_t* blocked = part.at_angle.data();
    const std::uint16_t* index = h.part_index.data() + p * h.part_stride + begin;
    const bool by_spans = part.spans.size() <= kMaxSpans;
    for (std::size_t w = 0; w < words; ++w) {
      const std::size_t m = std::min<std::size_t>(64, n - 64 * w);
      std::uint64_t word = 0;
      if (m == 64 && by_spans) {
        word = span_word(index + 64 * w, part);
      } else {
        for (std::size_t j = 0; j < m; ++j) word |= std::uint64_t{blocked[index[64 * w + j]]} << j;
      }
      clear[w] &= ~word;
    }
  }
  if (n % 64) clear[words - 1] &= (std::uint64_t{1} << (n % 64)) - 1;
  return n - count_bits(clear, words);
}

}  // namespace

std::uint64_t apply_delivery_rule_bits(const Tracker& tracker, double step_s,
                                       const std::uint64_t* within, std::uint64_t* sky,
                                       std::size_t n, std::uint64_t& run, std::uint64_t& over_limit,
                                       const std::uint64_t* clear) {
  if (n > kTileSteps)
    throw std::invalid_argument("apply_delivery_rule_bits: " + std::to_string(n) +
                                " steps, at most a tile (" + std::to_string(kTileSteps) + ")");
  const bool limited = tracker.max_rate_rad_s.has_value();
  if (limited && within == nullptr && n > 0)
    throw std::invalid_argument("apply_delivery_rule_bits: tracker " + tracker.name +
                                " has a rate limit but no steps within it were given (the "
                                "history has no body rate? FlightSetup::body_rate)");
  const std::uint64_t c = reacquisition_steps(tracker, step_s);
  const std::size_t words = (n + 63) / 64;
  std::uint64_t r = run;
  for (std::size_t w = 0; w < words; ++w) {
    const auto bits = static_cast<unsigned>(std::min<std::size_t>(64, n - w * 64));
    std::uint64_t good = tracker.obstructed ? 0 : limited ? sky[w] & within[w] : sky[w];
    if (clear) good &= clear[w];
    sky[w] = deliver_word(good, bits, c, r);
  }
  run = r;
  if (limited) over_limit += n - count_bits(within, words);
  return count_bits(sky, words);
}

PlacementDelivery::PlacementDelivery(std::span<const Tracker> trackers, double step_s,
                                     bool exact_stars)
    : trackers_(trackers.begin(), trackers.end()),
      step_s_(step_s),
      within_(trackers.size() * kTileWords),
      clear_(kTileWords),
      exact_stars_(exact_stars),
      stars_(trackers.size()),
      rich_(kTileSteps) {
  for (const Tracker& t : trackers_) {
    any_ = any_ || t.has_delivery_rule();
    runs_.push_back(first_delivery_run(t, step_s));
  }
}

void PlacementDelivery::apply(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                              std::uint64_t* rows, std::uint64_t* delivering,
                              std::uint64_t* over_limit, std::uint64_t* structure) {
  const std::size_t n = end - begin, words = (n + 63) / 64;
  for (std::size_t t = 0; t < trackers_.size(); ++t) {
    const Tracker& tr = trackers_[t];
    std::uint64_t* row = rows + t * kTileWords;
    if (!tr.has_delivery_rule()) {
      delivering[t] += count_bits(row, words);
      continue;
    }
    // The rate-limit row, shared with the first earlier tracker of the same limit.
    const std::uint64_t* within = nullptr;
    if (tr.max_rate_rad_s && !h.rate_rad_s.empty()) {
      std::size_t u = 0;
      while (trackers_[u].max_rate_rad_s != tr.max_rate_rad_s) ++u;
      if (u == t)
        set_at_most_bits(h.rate_rad_s.data() + begin, n, *tr.max_rate_rad_s,
                         &within_[t * kTileWords]);
      within = &within_[u * kTileWords];
    }
    // The moving parts (docs/model.md 20): a table look-up a step, as a bit row.
    const std::uint64_t* clear = nullptr;
    if (tr.part_blocked) {
      structure[t] += clear_of_parts(tr, h, begin, n, clear_.data());
      clear = clear_.data();
    }
    if (tr.obstructed) structure[t] += n;
    if (tr.stars) {  // docs/model.md 21: star-poor steps deliver nothing
      star_verdicts(tr, h, begin, end, rich_.data(), stars_[t], exact_stars_);
      for (std::size_t w = 0; w < words; ++w) {
        std::uint64_t word = 0;
        const std::size_t m = std::min<std::size_t>(64, n - 64 * w);
        for (std::size_t j = 0; j < m; ++j) word |= std::uint64_t{rich_[64 * w + j]} << j;
        clear_[w] = clear ? clear_[w] & word : word;
      }
      clear = clear_.data();
    }
    delivering[t] +=
        apply_delivery_rule_bits(tr, step_s_, within, row, n, runs_[t], over_limit[t], clear);
  }
}

StepVerdicts::StepVerdicts(std::vector<Tracker> trackers, const FlightSetup& setup)
    : trackers_(std::move(trackers)),
      setup_(setup),
      one_(allocate_history(1, setup)),
      verdicts_(trackers_.size()) {
  for (const Tracker& t : trackers_) runs_.push_back(first_delivery_run(t, setup.step_s));
}

const std::vector<StepVerdicts::Verdict>& StepVerdicts::next(const FlightStep& s) {
  record_step(one_, 0, s, setup_);
  for (std::size_t t = 0; t < trackers_.size(); ++t) {
    const Tracker& tr = trackers_[t];
    Verdict& v = verdicts_[t];
    v.sky = v.cause = 0;
    evaluate_tracker(one_, tr, setup_.constants.earth_radius_m, &v.sky, &v.cause);
    std::uint64_t over = 0;
    std::uint8_t clear = 1, rich = 1;
    parts_clear(tr, one_, 0, 1, &clear);
    v.stars = -1;
    if (tr.stars) {
      TrackerCounts unused;
      star_verdicts(tr, one_, 0, 1, &rich, unused, true, &v.stars);
    }
    if (tr.has_delivery_rule())
      apply_delivery_rule(tr, setup_.step_s,
                          one_.rate_rad_s.empty() ? nullptr : one_.rate_rad_s.data(), &v.sky, 1,
                          runs_[t], over, &v.cause, &clear, tr.stars ? &rich : nullptr);
    v.over_limit = over != 0;
  }
  return verdicts_;
}

}  // namespace stplace
