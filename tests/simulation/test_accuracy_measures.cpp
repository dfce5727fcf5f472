// The accuracy measures of docs/model.md 15 (accuracy_met, the worst-direction error's mean
// and 95th percentile, the per-axis means, the N-1 drops) against the naive sum: every
// step of every replication flown, each tracker's verdict and delivery rule applied on
// bytes, the delivering set's covariance solved at every step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "flight_fixture.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/simulation/simulation.hpp"

using namespace stplace;

namespace {

std::vector<Tracker> heads() {
  std::vector<Tracker> t = {
      {"A", boresight_from_az_el(90 * kDeg, 30 * kDeg), 35 * kDeg, 20 * kDeg, 0},
      {"B", boresight_from_az_el(-90 * kDeg, 30 * kDeg), 35 * kDeg, 20 * kDeg, 0},
      {"C", boresight_from_az_el(180 * kDeg, 40 * kDeg), 35 * kDeg, 20 * kDeg, 0}};
  t[0].noise = TrackerNoise{2 * kArcsec, 16 * kArcsec};
  t[1].noise = TrackerNoise{2 * kArcsec, 16 * kArcsec};
  t[2].noise = TrackerNoise{3 * kArcsec, 24 * kArcsec};
  t[2].reacquisition_s = 30;  // the delivering sets, not the clear ones
  return t;
}

SimulationSetup imager() {
  SimulationSetup f(stplace::testing::circular_setup(500, 97.4, 337.9));
  f.replications = 5;
  f.duration_s = 43200;
  AccuracyRequirement r;
  r.worst_rad = 30 * kArcsec;  // 3 sigma: met with two heads well apart, not with one
  f.accuracy = r;
  return f;
}

struct Naive {
  std::vector<double> met;                       // per replication
  std::vector<std::vector<double>> met_without;  // [t][r]
  double mean_worst = 0, p95 = 0;
  Vec3 mean_axis;
};

Naive naive(const SimulationSetup& f, const std::vector<Tracker>& trackers) {
  const KnowledgeModel model(trackers, *f.accuracy);
  const std::size_t T = trackers.size(), K = f.steps();
  Naive n;
  n.met_without.assign(T, {});
  std::vector<double> worst_all;
  double sum = 0, x = 0, y = 0, z = 0;
  std::size_t with = 0;
  for (std::size_t r = 0; r < f.replications; ++r) {
    const AttitudeHistory h = build_history(f, r);
    std::vector<std::vector<std::uint8_t>> sky(T, std::vector<std::uint8_t>(K));
    for (std::size_t t = 0; t < T; ++t) {
      evaluate_tracker(h, trackers[t], f.constants.earth_radius_m, sky[t].data());
      std::uint64_t run = first_delivery_run(trackers[t], f.step_s), over = 0;
      apply_delivery_rule(trackers[t], f.step_s, nullptr, sky[t].data(), K, run, over);
    }
    std::size_t met = 0;
    std::vector<std::size_t> met_without(T, 0);
    for (std::size_t k = 0; k < K; ++k) {
      std::uint32_t set = 0;
      for (std::size_t t = 0; t < T; ++t) set |= std::uint32_t{sky[t][k]} << t;
      const SetKnowledge s = model.knowledge(set);
      met += s.met;
      for (std::size_t t = 0; t < T; ++t)
        met_without[t] += model.knowledge(set & ~(std::uint32_t{1} << t)).met;
      worst_all.push_back(s.worst_rad);
      if (set) {
        sum += s.worst_rad, x += s.axis_rad.x, y += s.axis_rad.y, z += s.axis_rad.z;
        ++with;
      }
    }
    n.met.push_back(static_cast<double>(met) / static_cast<double>(K));
    for (std::size_t t = 0; t < T; ++t)
      n.met_without[t].push_back(static_cast<double>(met_without[t]) / static_cast<double>(K));
  }
  const double w = static_cast<double>(with);
  n.mean_worst = sum / w;
  n.mean_axis = {x / w, y / w, z / w};
  std::sort(worst_all.begin(), worst_all.end());
  n.p95 =
      worst_all[static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(worst_all.size()))) -
                1];
  return n;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

TEST(AccuracyMeasures, EqualTheNaiveStepByStepSums) {
  const SimulationSetup f(imager());
  const std::vector<Tracker> t = heads();
  const Naive n = naive(f, t);
  const std::vector<ObjectiveTerm> terms = {{ObjectiveTerm::Kind::accuracy_met, 0, 1.0}};
  const HistoryCache cache(f, 2);
  for (bool breakdown : {false, true}) {
    const Evaluation ev = cache.evaluate(t, terms, breakdown);
    ASSERT_TRUE(ev.accuracy.has_value());
    const Evaluation::Accuracy& a = *ev.accuracy;
    EXPECT_DOUBLE_EQ(a.met.mean, mean(n.met)) << breakdown;
    EXPECT_GT(a.met.mean, 0.05);  // neither always nor never met: the test can fail
    EXPECT_LT(a.met.mean, 0.95);
    EXPECT_NEAR(a.mean_worst_rad, n.mean_worst, 1e-12 * n.mean_worst);
    EXPECT_NEAR(a.mean_axis_rad.x, n.mean_axis.x, 1e-12 * n.mean_axis.x);
    EXPECT_NEAR(a.mean_axis_rad.y, n.mean_axis.y, 1e-12 * n.mean_axis.y);
    EXPECT_NEAR(a.mean_axis_rad.z, n.mean_axis.z, 1e-12 * n.mean_axis.z);
    EXPECT_EQ(a.p95_worst_rad, n.p95);
    ASSERT_EQ(a.met_without.size(), t.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
      EXPECT_DOUBLE_EQ(a.met_without[i].mean, mean(n.met_without[i])) << i;
      EXPECT_LE(a.met_without[i].mean, a.met.mean) << i;  // a failure never helps
    }
    EXPECT_DOUBLE_EQ(ev.objective, a.met.mean);
    std::uint64_t all = 0;
    for (std::uint64_t c : a.steps_with) all += c;
    EXPECT_EQ(all, f.steps() * f.replications);
  }
  // The optimiser's path: the objective alone, bit for bit the full evaluation's.
  EXPECT_EQ(cache.objective(t, terms), cache.evaluate(t, terms).objective);
  // The plain model agrees too.
  const Evaluation ref = evaluate_placement_reference(f, t, terms, 2);
  EXPECT_DOUBLE_EQ(ref.accuracy->met.mean, mean(n.met));
}

// The histogram of delivering sets from bit rows against a step-by-step count, with
// rows whose sets change inside words and tile lengths that end inside a word.
TEST(AccuracyMeasures, SetHistogramFromBitRows) {
  const std::size_t T = 5, steps = 1000;
  std::vector<std::uint64_t> rows(T * kTileWords, 0);
  std::vector<std::uint64_t> expect(32, 0), got(32, 0);
  std::uint64_t x = 12345;
  for (std::size_t k = 0; k < steps; ++k) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const auto set = static_cast<std::uint32_t>((x >> 40) % 32);
    const std::uint32_t held = k % 97 < 60 ? 0x1Bu : set;  // long runs of one set, and noise
    ++expect[held];
    for (std::size_t t = 0; t < T; ++t)
      rows[t * kTileWords + k / 64] |= std::uint64_t{(held >> t) & 1u} << (k % 64);
  }
  count_sets(rows.data(), T, steps, got.data());
  EXPECT_EQ(got, expect);
}
