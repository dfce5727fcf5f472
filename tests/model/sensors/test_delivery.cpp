// The delivery rule of docs/model.md 14: the rate limit and re-acquisition, on step rows
// worked by hand, across tile boundaries, and against a flight's own body rates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "flight_fixture.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/kernels/delivery.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/tracker.hpp"

namespace stplace {
namespace {

std::vector<std::uint8_t> row(const std::string& bits) {
  std::vector<std::uint8_t> r;
  for (char c : bits) r.push_back(c == '1');
  return r;
}

std::string text(const std::vector<std::uint8_t>& r) {
  std::string s;
  for (auto b : r) s += b ? '1' : '0';
  return s;
}

std::string deliver(const Tracker& t, double step_s, const std::string& sky,
                    const std::vector<float>& rate = {}) {
  std::vector<std::uint8_t> r = row(sky);
  std::uint64_t run = first_delivery_run(t, step_s), over = 0;
  apply_delivery_rule(t, step_s, rate.empty() ? nullptr : rate.data(), r.data(), r.size(), run,
                      over);
  return text(r);
}

// T_a = 25 s at 10 s steps: c = ceil(2.5) = 3 clear steps lost after each outage; none
// at the start (the steps before the window count as clear).
TEST(Delivery, ReacquisitionLosesCeilTaOverStepAfterEachOutage) {
  Tracker t;
  t.reacquisition_s = 25;
  EXPECT_EQ(reacquisition_steps(t, 10.0), 3u);
  EXPECT_EQ(deliver(t, 10.0, "1111011111100111"), "1111000011100000");
  t.reacquisition_s = 20;  // exactly 2 steps (the 1e-9 tolerance): c = 2, not 3
  EXPECT_EQ(reacquisition_steps(t, 10.0), 2u);
  EXPECT_EQ(deliver(t, 10.0, "0111101"), "0001100");
  t.reacquisition_s = 0;
  EXPECT_EQ(deliver(t, 10.0, "0110"), "0110");
}

// Over the limit is no measurement, whatever the sky, and starts a re-acquisition.
TEST(Delivery, RateLimitDeliversNothingAboveItAndCountsItsSteps) {
  Tracker t;
  t.max_rate_rad_s = 1.0;
  std::vector<std::uint8_t> r = row("111111");
  const std::vector<float> rate = {0.5f, 1.0f, 1.5f, 0.2f, 2.0f, 0.1f};
  std::uint64_t run = first_delivery_run(t, 1.0), over = 0;
  EXPECT_EQ(apply_delivery_rule(t, 1.0, rate.data(), r.data(), r.size(), run, over), 4u);
  EXPECT_EQ(text(r), "110101");  // at exactly the limit it still delivers
  EXPECT_EQ(over, 2u);
  t.reacquisition_s = 1;
  EXPECT_EQ(deliver(t, 1.0, "111111", rate), "110000");
}

// A rate limit with no body rate to compare is refused, not silently ignored.
TEST(Delivery, RateLimitWithoutRatesIsRefused) {
  Tracker t;
  t.max_rate_rad_s = 1.0;
  std::vector<std::uint8_t> r = row("11");
  std::uint64_t run = 0, over = 0;
  EXPECT_THROW(apply_delivery_rule(t, 1.0, nullptr, r.data(), r.size(), run, over),
               std::invalid_argument);
}

// The same row cut into tiles anywhere gives the same delivering steps.
TEST(Delivery, TheRunCarriesAcrossTiles) {
  Tracker t;
  t.reacquisition_s = 35;
  const std::string sky = "11101111111000111111111011111111";
  const std::string whole = deliver(t, 10.0, sky);
  for (std::size_t cut = 1; cut < sky.size(); ++cut) {
    std::vector<std::uint8_t> r = row(sky);
    std::uint64_t run = first_delivery_run(t, 10.0), over = 0;
    apply_delivery_rule(t, 10.0, nullptr, r.data(), cut, run, over);
    apply_delivery_rule(t, 10.0, nullptr, r.data() + cut, r.size() - cut, run, over);
    EXPECT_EQ(text(r), whole) << "cut at " << cut;
  }
}

// The rule on bit rows (the optimiser's) against the rule on bytes, on rows with long
// runs, flicker and outages at word edges, for c from 0 to past a word, tile lengths
// that end inside a word, the run carried into a second tile, and rates at a limit
// that single precision cannot hold (0.1: the float 0.1 is above it).
TEST(Delivery, TheRuleOnBitRowsEqualsTheRuleOnBytes) {
  std::mt19937_64 rng(7);
  for (double reacq : {0.0, 1.0, 3.0, 63.0, 64.0, 65.0, 200.0})
    for (bool limited : {false, true})
      for (std::size_t n : {std::size_t{1}, std::size_t{63}, std::size_t{64}, std::size_t{65},
                            std::size_t{700}, kTileSteps}) {
        if (!limited && reacq == 0) continue;
        Tracker t;
        t.reacquisition_s = reacq;
        if (limited) t.max_rate_rad_s = 0.1;
        std::uint64_t run_bytes = first_delivery_run(t, 1.0), run_bits = run_bytes;
        std::uint64_t over_bytes = 0, over_bits = 0;
        for (int tile = 0; tile < 2; ++tile) {
          std::vector<std::uint8_t> sky(n);
          std::vector<float> rate(n);
          const std::size_t period = 1 + rng() % 300;  // outages of random length and place
          for (std::size_t k = 0; k < n; ++k) {
            sky[k] = (k + rng() % 4) % period > period / 5 || rng() % 50 == 0;
            const std::uint64_t r = rng() % 8;
            rate[k] = r == 0   ? 0.1f
                      : r == 1 ? std::nextafter(0.1f, 0.0f)
                               : 0.05f * static_cast<float>(r);
          }
          std::vector<std::uint64_t> bits(kTileWords, 0);
          for (std::size_t k = 0; k < n; ++k) bits[k / 64] |= std::uint64_t{sky[k]} << (k % 64);
          const std::uint64_t a =
              apply_delivery_rule(t, 1.0, rate.data(), sky.data(), n, run_bytes, over_bytes);
          std::vector<std::uint64_t> within(kTileWords, 0);
          set_at_most_bits(rate.data(), n, 0.1, within.data());
          const std::uint64_t b = apply_delivery_rule_bits(
              t, 1.0, limited ? within.data() : nullptr, bits.data(), n, run_bits, over_bits);
          const std::string where = "T_a " + std::to_string(reacq) + " limited " +
                                    std::to_string(limited) + " n " + std::to_string(n) + " tile " +
                                    std::to_string(tile);
          ASSERT_EQ(a, b) << where;
          ASSERT_EQ(run_bytes, run_bits) << where;
          ASSERT_EQ(over_bytes, over_bits) << where;
          for (std::size_t k = 0; k < n; ++k)
            ASSERT_EQ(sky[k], (bits[k / 64] >> (k % 64)) & 1u) << where << " step " << k;
          for (std::size_t k = n; k < kTileSteps; ++k)
            ASSERT_EQ((bits[k / 64] >> (k % 64)) & 1u, 0u) << where << " past the end " << k;
        }
      }
}

// docs/model.md 20: a moving part's verdict at a step is its table at the step's angle
// index. The kernels decide it from the table's runs (PartBlocking::spans, or the clear
// runs when fewer), 8 steps at a time; this compares them with looking every step up, for
// tables of 0 to 12 runs, runs across angle 0, two parts, and tiles of every length.
TEST(Delivery, APartsRunsDecideEveryStepAsItsTable) {
  std::mt19937_64 rng(11);
  constexpr std::size_t kAngles = 1440;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<PartBlocking> parts;
    for (int p = 0; p < 2; ++p) {
      std::vector<std::uint8_t> at(kAngles, 0);
      const int runs = trial % 13;
      for (int r = 0; r < runs; ++r) {
        const std::size_t first = rng() % kAngles, count = 1 + rng() % 200;
        for (std::size_t i = 0; i < count; ++i) at[(first + i) % kAngles] = 1;  // may wrap
      }
      if (trial % 7 == 3) std::fill(at.begin(), at.end(), std::uint8_t{1});  // always there
      parts.push_back(part_blocking(at));
      for (const auto& span : parts.back().spans)  // the runs hold what the table says
        for (std::size_t i = span[0]; i < std::size_t{span[0]} + span[1]; ++i)
          ASSERT_EQ(at[i], parts.back().clear_spans ? 0 : 1);
    }
    Tracker t;
    t.part_blocked = std::make_shared<const std::vector<PartBlocking>>(parts);
    const std::size_t n = trial % 5 == 0 ? kTileSteps : 1 + rng() % kTileSteps;
    AttitudeHistory h;
    h.steps = n;
    h.part_stride = n;
    h.part_index.resize(2 * n);
    for (std::size_t k = 0; k < 2 * n; ++k)  // drifting angles, sometimes held, sometimes jumps
      h.part_index[k] = static_cast<std::uint16_t>(
          k % 97 == 0 ? rng() % kAngles : (k * 3 + (k / 200) * 500) % kAngles);
    std::vector<std::uint64_t> rows(kTileWords, ~std::uint64_t{0});
    std::uint64_t delivering = 0, over = 0, structure = 0;
    PlacementDelivery(std::span<const Tracker>(&t, 1), 1.0)
        .apply(h, 0, n, rows.data(), &delivering, &over, &structure);
    std::uint64_t obstructed = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const bool blocked =
          parts[0].at_angle[h.part_index[k]] || parts[1].at_angle[h.part_index[n + k]];
      obstructed += blocked;
      ASSERT_EQ((rows[k / 64] >> (k % 64)) & 1u, blocked ? 0u : 1u)
          << "trial " << trial << " step " << k;
    }
    EXPECT_EQ(structure, obstructed) << "trial " << trial;
    EXPECT_EQ(delivering, n - obstructed) << "trial " << trial;
  }
}

// Flown: with a rate limit the history's body rate decides, step by step: a tracker that
// always sees sky delivers exactly at the steps whose |omega_B| is within its limit.
TEST(Delivery, FlownRatesDecideTheDeliveringSteps) {
  FlightSetup f = testing::circular_setup(500, 97.4, 337.9);
  f.duration_s = 6 * 3600;
  f.step_s = 1;
  f.attitude.slew = SlewLimits{2.0 * kDeg, 0.5 * kDeg};
  f.body_rate = true;
  Tracker t;
  t.max_rate_rad_s = 0.5 * kDeg;  // below the slews' peaks, above the orbit rate
  const AttitudeHistory h = build_history(f, 0);
  ASSERT_EQ(h.rate_rad_s.size(), h.steps);
  std::vector<std::uint8_t> sky(h.steps, 1);
  std::uint64_t run = first_delivery_run(t, f.step_s), over = 0;
  const std::uint64_t delivering =
      apply_delivery_rule(t, f.step_s, h.rate_rad_s.data(), sky.data(), h.steps, run, over);
  std::uint64_t fast = 0, slewing_fast = 0;
  Flight flight(f, 0);
  for (std::size_t k = 0; k < h.steps; ++k) {
    const FlightStep s = flight.next();
    const bool over_limit = static_cast<float>(norm(s.rate_B)) > 0.5 * kDeg;
    fast += over_limit;
    slewing_fast += over_limit && s.slewing;
    EXPECT_EQ(sky[k], over_limit ? 0 : 1) << "step " << k;
  }
  EXPECT_EQ(over, fast);
  EXPECT_EQ(delivering, h.steps - fast);
  EXPECT_GT(fast, 100u);
  EXPECT_EQ(slewing_fast, fast);  // only slews go that fast: holds turn at 0.063 deg/s
}

}  // namespace
}  // namespace stplace
