#include "stplace/simulation/metrics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace stplace;

namespace {

JointCounts joint_of(const std::vector<std::vector<std::uint8_t>>& rows) {
  std::vector<const std::uint8_t*> pointers;
  for (const auto& r : rows) pointers.push_back(r.data());
  return joint_counts(pointers, rows.at(0).size());
}

// The joint measures step by step, the plain way: the independent truth for
// JointCounter's word-wise walk.
JointCounts joint_step_by_step(const std::vector<std::vector<std::uint8_t>>& rows) {
  const std::size_t T = rows.size(), K = rows.at(0).size();
  JointCounts j{std::vector<std::uint64_t>(T, 0), std::vector<OutageCounts>(T)};
  for (std::size_t m = 1; m <= T; ++m) {
    std::uint64_t run = 0;
    for (std::size_t k = 0; k < K; ++k) {
      std::size_t c = 0;
      for (const auto& row : rows) c += row[k];
      OutageCounts& o = j.outages[m - 1];
      if (c >= m) {
        ++j.at_least[m - 1];
        run = 0;
        continue;
      }
      if (run == 0) ++o.count;
      ++run;
      ++o.total_steps;
      o.longest_steps = std::max(o.longest_steps, run);
    }
  }
  return j;
}

}  // namespace

TEST(Joint, HandCountedAtLeastAndOutages) {
  // Steps:       0 1 2 3 4 5 6 7 8 9
  // tracker A:   0 1 1 1 0 0 1 1 1 0
  // tracker B:   0 0 1 1 1 0 0 1 1 1
  // c_k:         0 1 2 2 1 0 1 2 2 1
  const auto j = joint_of({{0, 1, 1, 1, 0, 0, 1, 1, 1, 0}, {0, 0, 1, 1, 1, 0, 0, 1, 1, 1}});
  EXPECT_EQ(j.at_least[0], 8u);  // c >= 1
  EXPECT_EQ(j.at_least[1], 4u);  // c >= 2
  // m = 1: runs of c < 1 at step 0 (cut by the start) and step 5.
  EXPECT_EQ(j.outages[0].count, 2u);
  EXPECT_EQ(j.outages[0].longest_steps, 1u);
  EXPECT_EQ(j.outages[0].total_steps, 2u);
  // m = 2: runs {0,1}, {4,5,6}, {9} (cut by the end, counted truncated).
  EXPECT_EQ(j.outages[1].count, 3u);
  EXPECT_EQ(j.outages[1].longest_steps, 3u);
  EXPECT_EQ(j.outages[1].total_steps, 6u);
}

TEST(Joint, AlwaysBlindIsOneOutageOfTheWholeWindow) {
  const auto j = joint_of({{0, 0, 0, 0}});
  EXPECT_EQ(j.at_least[0], 0u);
  EXPECT_EQ(j.outages[0].count, 1u);
  EXPECT_EQ(j.outages[0].longest_steps, 4u);
}

TEST(Estimate, MeanAndStandardError) {
  // 1, 2, 3, 4: mean 2.5, sample sd sqrt(5/3), se = sd / 2.
  const std::vector<double> v{1, 2, 3, 4};
  const Estimate e = estimate(v);
  EXPECT_DOUBLE_EQ(e.mean, 2.5);
  EXPECT_DOUBLE_EQ(e.se, std::sqrt(5.0 / 3.0) / 2.0);
  const std::vector<double> one{0.7};
  EXPECT_TRUE(std::isnan(estimate(one).se));  // cannot be estimated from one replication
}

TEST(Aggregate, OutagesAcrossReplicationsAndObjective) {
  // Two replications of 10 steps, 2 trackers, step 5 s.
  std::vector<std::vector<TrackerCounts>> t = {{{8, 1, 1}, {6, 4, 0}}, {{6, 2, 2}, {10, 0, 0}}};
  JointCounts r0{{9, 5}, {{1, 1, 1}, {2, 3, 5}}};
  JointCounts r1{{10, 6}, {{0, 0, 0}, {1, 4, 4}}};
  const Evaluation ev = aggregate(t, {r0, r1}, 10, 5.0);
  EXPECT_DOUBLE_EQ(ev.trackers[0].t_rel.mean, 0.7);
  EXPECT_DOUBLE_EQ(ev.trackers[1].t_rel.mean, 0.8);
  EXPECT_DOUBLE_EQ(ev.at_least[1].mean, 0.55);
  EXPECT_EQ(ev.outages[1].count, 3u);
  EXPECT_DOUBLE_EQ(ev.outages[1].longest_s, 20.0);      // 4 steps, replication 1
  EXPECT_DOUBLE_EQ(ev.outages[1].mean_s, 9 * 5.0 / 3);  // (5 + 4) steps over 3 outages
  EXPECT_DOUBLE_EQ(ev.outages[0].mean_s, 5.0);
  using K = ObjectiveTerm::Kind;
  const std::vector<ObjectiveTerm> terms = {{K::mean_t_rel, 0, 1.0},
                                            {K::min_t_rel, 0, 2.0},
                                            {K::at_least, 2, 3.0},
                                            {K::longest_outage, 2, -1.0}};
  // 0.75 + 2 * 0.7 + 3 * 0.55 - 20 / 50
  EXPECT_NEAR(objective_value(ev, terms), 0.75 + 1.4 + 1.65 - 0.4, 1e-15);
  EXPECT_EQ(terms[2].key(), "at_least_2");
  EXPECT_EQ(terms[3].key(), "longest_outage_2");
}

// Runs of every length inside, across and at the ends of 64-step words: rows
// of independent steps, each blind with probability p, from sparse to dense.
TEST(Joint, WordWiseWalkAgreesWithTheStepByStepCount) {
  std::uint64_t x = 987654321;
  for (const double p : {0.02, 0.3, 0.5, 0.8, 0.97}) {
    const std::size_t K = 3000 + static_cast<std::size_t>(p * 100);  // not a multiple of 64
    std::vector<std::vector<std::uint8_t>> rows(3, std::vector<std::uint8_t>(K));
    for (auto& row : rows)
      for (std::size_t k = 0; k < K; ++k) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        row[k] = static_cast<double>(x >> 11) * 0x1.0p-53 >= p;
      }
    const JointCounts fast = joint_of(rows), plain = joint_step_by_step(rows);
    for (std::size_t i = 0; i < 3; ++i) {
      SCOPED_TRACE("p " + std::to_string(p) + " m " + std::to_string(i + 1));
      EXPECT_EQ(fast.at_least[i], plain.at_least[i]);
      EXPECT_EQ(fast.outages[i].count, plain.outages[i].count);
      EXPECT_EQ(fast.outages[i].longest_steps, plain.outages[i].longest_steps);
      EXPECT_EQ(fast.outages[i].total_steps, plain.outages[i].total_steps);
    }
  }
}

TEST(Joint, CounterFedInPiecesEqualsTheWholeWindow) {
  // Outage runs that cross piece boundaries must stay one run: pseudo-random
  // rows with long blind stretches, cut at uneven places.
  const std::size_t K = 5000;
  std::vector<std::vector<std::uint8_t>> rows(3, std::vector<std::uint8_t>(K));
  std::uint64_t x = 12345;
  for (auto& row : rows)
    for (std::size_t k = 0; k < K; ++k) {
      x = x * 6364136223846793005ull + 1442695040888963407ull;
      row[k] = ((k / 300) % 3 == 0) ? 0 : static_cast<std::uint8_t>((x >> 60) & 1u);
    }
  const JointCounts whole = joint_of(rows);
  const JointCounts plain = joint_step_by_step(rows);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(whole.at_least[i], plain.at_least[i]);
    EXPECT_EQ(whole.outages[i].count, plain.outages[i].count);
    EXPECT_EQ(whole.outages[i].longest_steps, plain.outages[i].longest_steps);
    EXPECT_EQ(whole.outages[i].total_steps, plain.outages[i].total_steps);
  }
  JointCounter counter(3);
  for (std::size_t begin = 0, piece = 1; begin < K; begin += piece, piece = piece * 3 + 7) {
    const std::size_t n = std::min(piece, K - begin);
    const std::vector<const std::uint8_t*> p = {&rows[0][begin], &rows[1][begin], &rows[2][begin]};
    counter.add(p, n);
  }
  const JointCounts pieces = counter.result();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(pieces.at_least[i], whole.at_least[i]);
    EXPECT_EQ(pieces.outages[i].count, whole.outages[i].count);
    EXPECT_EQ(pieces.outages[i].longest_steps, whole.outages[i].longest_steps);
    EXPECT_EQ(pieces.outages[i].total_steps, whole.outages[i].total_steps);
  }
  EXPECT_GE(whole.outages[2].longest_steps, 300u);  // the test does cross pieces with a run
}

// A requirement's value, shortfall and search margin, by hand on a made-up evaluation.
TEST(Requirement, ValuesShortfallsAndSearchMarginsByHand) {
  Evaluation ev;
  ev.steps = 100;
  ev.step_s = 10;
  ev.replications = 2;
  ev.trackers.resize(2);
  ev.trackers[0].t_rel.mean = 0.9;
  ev.trackers[1].t_rel.mean = 0.7;
  ev.at_least = {{0.99, 0}, {0.6, 0}};
  ev.outages = {{1, 3, 40, 20}, {2, 9, 130, 50}};
  const Requirement outage{{ObjectiveTerm::Kind::longest_outage, 2, 0}, 60};
  EXPECT_EQ(outage.key(), "constraints.max_outage_s.2");
  EXPECT_EQ(outage.value(ev), 130.0);        // seconds, not a fraction of the window
  EXPECT_EQ(outage.shortfall(ev), 70.0);     // 130 s against at most 60 s
  EXPECT_EQ(outage.search_margin(ev), 7.0);  // 7 steps of 10 s
  EXPECT_EQ(outage.describe(ev),
            "constraints.max_outage_s.2: longest outage 130 s, at most 60 s (over by 70 s)");
  const Requirement t_rel{{ObjectiveTerm::Kind::min_t_rel, 0, 0}, 0.75};
  EXPECT_EQ(t_rel.value(ev), 0.7);  // the smaller tracker's
  EXPECT_NEAR(t_rel.shortfall(ev), 0.05, 1e-15);
  EXPECT_NEAR(t_rel.search_margin(ev), 5.0, 1e-12);  // percentage points
  const Requirement a1{{ObjectiveTerm::Kind::at_least, 1, 0}, 0.95};
  EXPECT_NEAR(a1.shortfall(ev), -0.04, 1e-15);  // met, with 4 points to spare
  EXPECT_EQ(a1.describe(ev), "constraints.min_at_least.1: 0.9900, at least 0.9500");
}
