#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "flight_fixture.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/simulation/simulation.hpp"

using namespace stplace;
using stplace::testing::circular_setup;
using stplace::testing::nadir_only;

namespace {

std::vector<Tracker> three_trackers() {
  return {{"A", boresight_from_az_el(90 * kDeg, 30 * kDeg), 35 * kDeg, 20 * kDeg, 0},
          {"B", boresight_from_az_el(-90 * kDeg, 30 * kDeg), 35 * kDeg, 20 * kDeg, 0},
          {"C", boresight_from_az_el(180 * kDeg, 40 * kDeg), 35 * kDeg, 20 * kDeg, 0}};
}

const std::vector<ObjectiveTerm> kObjective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0},
                                               {ObjectiveTerm::Kind::at_least, 2, 1.0}};

SimulationSetup imager() {
  SimulationSetup f(circular_setup(500, 97.4, 337.9));
  f.j2 = {};
  f.replications = 8;
  return f;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_identical(const Evaluation& a, const Evaluation& b) {
  ASSERT_EQ(a.trackers.size(), b.trackers.size());
  for (std::size_t t = 0; t < a.trackers.size(); ++t) {
    EXPECT_TRUE(same_bits(a.trackers[t].t_rel.mean, b.trackers[t].t_rel.mean));
    EXPECT_TRUE(same_bits(a.trackers[t].t_rel.se, b.trackers[t].t_rel.se));
    EXPECT_TRUE(same_bits(a.trackers[t].sun_blinded.mean, b.trackers[t].sun_blinded.mean));
    EXPECT_TRUE(same_bits(a.trackers[t].earth_blocked.mean, b.trackers[t].earth_blocked.mean));
  }
  for (std::size_t m = 0; m < a.at_least.size(); ++m) {
    EXPECT_TRUE(same_bits(a.at_least[m].mean, b.at_least[m].mean));
    EXPECT_EQ(a.outages[m].count, b.outages[m].count);
    EXPECT_TRUE(same_bits(a.outages[m].longest_s, b.outages[m].longest_s));
    EXPECT_TRUE(same_bits(a.outages[m].mean_s, b.outages[m].mean_s));
  }
  EXPECT_TRUE(same_bits(a.objective, b.objective));
}

}  // namespace

TEST(MonteCarlo, BitIdenticalOnOneAndTwoThreads) {
  const SimulationSetup f(imager());
  const Evaluation one = evaluate_placement(f, three_trackers(), kObjective, 1);
  const Evaluation two = evaluate_placement(f, three_trackers(), kObjective, 2);
  const Evaluation five = evaluate_placement(f, three_trackers(), kObjective, 5);
  expect_identical(one, two);
  expect_identical(one, five);
  // The cached histories give the same numbers as flying afresh.
  const HistoryCache cache(f, 2);
  expect_identical(one, cache.evaluate(three_trackers(), kObjective));
}

TEST(MonteCarlo, ReplicationsPastTheCacheBudgetStreamWithTheSameResult) {
  const SimulationSetup f(imager());
  const HistoryCache all(f, 2);
  const std::size_t one_replication = f.steps() * kHistoryBytesPerStep;
  const HistoryCache one(f, ExecutionContext(2).with_cache_bytes(one_replication + 1));
  const HistoryCache none(f, ExecutionContext(2).with_cache_bytes(0));
  EXPECT_EQ(all.cached_replications(), f.replications);
  EXPECT_EQ(one.cached_replications(), 1u);
  EXPECT_EQ(none.cached_replications(), 0u);
  EXPECT_EQ(one.cached_bytes(), one_replication);
  const Evaluation reference = all.evaluate(three_trackers(), kObjective);
  expect_identical(reference, one.evaluate(three_trackers(), kObjective));
  expect_identical(reference, none.evaluate(three_trackers(), kObjective));
}

// Several placements in one pass give each placement's objective() bit for bit,
// in order: placements of different sizes, objectives with and without an outage
// term, with every history cached, one cached and none (flown again per tile).
TEST(MonteCarlo, SeveralPlacementsInOnePassEqualOneByOne) {
  const SimulationSetup f(imager());
  std::vector<std::vector<Tracker>> placements;
  for (double az : {-150.0, -100.0, -20.0, 60.0, 140.0}) {
    std::vector<Tracker> t = three_trackers();
    t[0].boresight_B = boresight_from_az_el(az * kDeg, 25 * kDeg);
    placements.push_back(t);
  }
  placements.push_back({three_trackers()[1], three_trackers()[2]});  // two trackers
  using K = ObjectiveTerm::Kind;
  const std::vector<std::vector<ObjectiveTerm>> objectives = {
      kObjective, {{K::min_t_rel, 0, 1.0}, {K::longest_outage, 2, -0.2}}};
  const std::size_t one_replication = f.steps() * kHistoryBytesPerStep;
  for (const std::size_t budget : {kDefaultHistoryCacheBytes, one_replication, std::size_t{0}}) {
    const HistoryCache cache(f, ExecutionContext(2).with_cache_bytes(budget));
    for (const auto& terms : objectives) {
      const std::vector<double> together = cache.objectives(placements, terms);
      ASSERT_EQ(together.size(), placements.size());
      for (std::size_t p = 0; p < placements.size(); ++p)
        EXPECT_TRUE(same_bits(together[p], cache.objective(placements[p], terms)))
            << "placement " << p << ", " << cache.cached_replications() << " cached, "
            << terms.back().key();
      EXPECT_NE(together[0], together[3]);  // the placements do differ
    }
    EXPECT_TRUE(cache.objectives({}, kObjective).empty());
  }
}

TEST(MonteCarlo, ObjectiveAloneEqualsTheFullEvaluationOnEverySimdPath) {
  const SimulationSetup f(imager());
  const HistoryCache cache(f, 2);
  // With an outage term (the runs are counted) and without one (A_m alone: the
  // default problem's objective), every A_m from m = 1 to 3.
  using K = ObjectiveTerm::Kind;
  const std::vector<std::vector<ObjectiveTerm>> objectives = {
      {{K::mean_t_rel, 0, 1.0}, {K::at_least, 2, 1.0}, {K::longest_outage, 1, -0.5}},
      {{K::mean_t_rel, 0, 1.0},
       {K::at_least, 1, 0.5},
       {K::at_least, 2, 1.0},
       {K::at_least, 3, 2.0}},
      {{K::min_t_rel, 0, 1.0}, {K::longest_outage, 3, -1.0}}};
  const SimdPath best = simd_path();
  for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
    if (set_simd_path(path) != path) continue;
    for (const auto& terms : objectives)
      for (double az : {-120.0, -60.0, 10.0}) {
        std::vector<Tracker> t = three_trackers();
        t[1].boresight_B = boresight_from_az_el(az * kDeg, 35 * kDeg);
        const double full = cache.evaluate(t, terms).objective;
        EXPECT_EQ(cache.objective(t, terms), full)
            << simd_path_name(path) << " az " << az << " " << terms.back().key();
        EXPECT_NE(full, 0.0);
      }
  }
  set_simd_path(best);
}

TEST(MonteCarlo, SameSeedSameResultOtherSeedOtherResult) {
  SimulationSetup f(imager());
  const Evaluation a = evaluate_placement(f, three_trackers(), kObjective, 2);
  expect_identical(a, evaluate_placement(f, three_trackers(), kObjective, 2));
  f.seed = 2;
  const Evaluation b = evaluate_placement(f, three_trackers(), kObjective, 2);
  EXPECT_NE(a.trackers[2].t_rel.mean, b.trackers[2].t_rel.mean);
}

TEST(MonteCarlo, StandardErrorShrinksAsOneOverSqrtR) {
  // The retargeting draws are the only randomness: quadrupling R halves the standard error.
  SimulationSetup f(imager());
  f.duration_s = 6 * 3600;
  f.step_s = 5;
  const std::vector<Tracker> t = {three_trackers()[2]};
  const std::vector<ObjectiveTerm> mean = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0}};
  f.replications = 16;
  const double se16 = evaluate_placement(f, t, mean, 2).trackers[0].t_rel.se;
  f.replications = 256;
  const double se256 = evaluate_placement(f, t, mean, 2).trackers[0].t_rel.se;
  ASSERT_GT(se256, 0);
  // Expected ratio 4; the sample sd of 16 replications scatters by about 18 %.
  EXPECT_GT(se16 / se256, 2.8);
  EXPECT_LT(se16 / se256, 5.5);
}

TEST(MonteCarlo, NadirOnlyIsDeterministic) {
  // Without retargeting every replication flies the same steps: zero standard error.
  SimulationSetup f(imager());
  nadir_only(f);
  const Evaluation ev = evaluate_placement(f, three_trackers(), kObjective, 2);
  for (const auto& t : ev.trackers) EXPECT_EQ(t.t_rel.se, 0.0);
}

TEST(Flight, RetargetDrawsFollowTheRule) {
  // Draws on entry to the zone and then every retarget_interval_s; each draw inside
  // tan^2 pitch + tan^2 roll < tan^2 rho_max; nadir in eclipse.
  SimulationSetup f(imager());
  f.attitude.retarget_interval_s = 60;
  f.step_s = 10;
  Flight flight(f, 0);
  double last_pitch = 1e9, last_roll = 1e9;
  std::size_t entry = 0, draws = 0, passes = 0;
  bool imaging = false;
  const double limit = std::pow(std::tan(f.attitude.max_off_nadir_rad), 2);
  for (std::size_t k = 0; k < f.steps(); ++k) {
    const FlightStep s = flight.next();
    if (s.mode == AttitudeMode::imaging) {
      if (!imaging) {
        entry = k;
        ++passes;
      }
      const bool changed = s.pitch_rad != last_pitch || s.roll_rad != last_roll;
      // A new target exactly at entry and at entry + 6 j steps (60 s / 10 s).
      EXPECT_EQ(changed, (k - entry) % 6 == 0) << "step " << k;
      draws += changed;
      EXPECT_LT(std::pow(std::tan(s.pitch_rad), 2) + std::pow(std::tan(s.roll_rad), 2), limit);
      // The boresight +Z_B in L is (sin t cos g, -sin g, cos t cos g).
      EXPECT_NEAR(s.dcm_LB.col[2].y, -std::sin(s.roll_rad), 1e-15);
      last_pitch = s.pitch_rad;
      last_roll = s.roll_rad;
    }
    if (s.mode == AttitudeMode::eclipse) {
      EXPECT_NEAR(s.nadir_B.z, 1.0, 1e-15);
    }
    if (s.mode == AttitudeMode::sun_pointing) {
      // The zenith face -Z_B exactly on the Sun.
      EXPECT_NEAR(s.sun_B.z, -1.0, 1e-12);
    }
    imaging = s.mode == AttitudeMode::imaging;
  }
  EXPECT_GT(passes, 10u);
  EXPECT_GT(draws, 100u);
}

TEST(Flight, ZeroIntervalDrawsOnlyOnEntry) {
  SimulationSetup f(imager());
  f.step_s = 7;
  f.attitude.retarget_interval_s = 0;
  Flight flight(f, 0);
  std::size_t changes = 0, passes = 0;
  bool imaging = false;
  double last = 1e9;
  for (std::size_t k = 0; k < f.steps(); ++k) {
    const FlightStep s = flight.next();
    if (s.mode == AttitudeMode::imaging) {
      passes += !imaging;
      changes += s.pitch_rad != last;
      last = s.pitch_rad;
    }
    imaging = s.mode == AttitudeMode::imaging;
  }
  EXPECT_EQ(changes, passes);
}

TEST(Flight, ImagingTakesPrecedenceOverEclipseWhenTheSunIsBelowTheHorizon) {
  SimulationSetup f(imager());
  f.attitude.min_sun_elevation_rad = -30 * kDeg;
  Flight flight(f, 0);
  std::size_t imaging_in_shadow = 0;
  for (std::size_t k = 0; k < f.steps(); ++k) {
    const FlightStep s = flight.next();
    imaging_in_shadow += s.mode == AttitudeMode::imaging && s.eclipse;
  }
  EXPECT_GT(imaging_in_shadow, 0u);
}

TEST(Flight, EpochSpreadStartsEachReplicationLaterOnTheSameTrajectory) {
  SimulationSetup f(imager());
  f.replications = 4;
  f.epoch_spread_days = 100;
  Flight r2(f, 2);
  const FlightStep s = r2.next();
  EXPECT_DOUBLE_EQ(s.t_s, 50 * 86400.0);  // 2 * 100 / 4 days
  const Orbit orbit(f.elements, f.constants, f.j2);
  EXPECT_NEAR(norm(s.state_I.r_m - orbit.state_I(50 * 86400.0).r_m), 0.0, 1e-6);
}

TEST(Flight, HistoryEclipseFractionMatchesTheClosedForm) {
  // Beta near 0 (the node along the Sun): shadow 37.79 % at 500 km (docs/model.md (Validation)).
  SimulationSetup f(circular_setup(500, 90, 0));
  f.j2 = {false, false, false};
  f.duration_s = 5676.978 * 10;
  f.step_s = 1;
  const AttitudeHistory h = build_history(f, 0);
  std::size_t shadow = 0;
  for (auto e : h.eclipse) shadow += e;
  // The Sun moves 0.4 deg in declination over 10 orbits: beta stays within +-0.5 deg.
  EXPECT_NEAR(double(shadow) / double(h.steps), 0.3779, 0.002);
}

// With rate limits and re-acquisition, the optimiser's path (one fused pass, the rule
// on bit rows) and the report's (one tracker at a time, the rule on bytes, by mode)
// count the same steps: every measure identical, bit for bit, on every SIMD path, with
// the rule's runs crossing tile boundaries, on cached and on streamed replications.
TEST(MonteCarlo, DeliveryRuleOnBitRowsEqualsTheRuleOnBytes) {
  SimulationSetup f(imager());
  f.replications = 3;
  f.step_s = 2;  // c = 8 and 15 steps of re-acquisition: runs across words and tiles
  f.attitude.slew = SlewLimits{2.0 * kDeg, 0.5 * kDeg};
  f.body_rate = true;
  std::vector<Tracker> t = three_trackers();
  t[0].max_rate_rad_s = 1.0 * kDeg;
  t[0].reacquisition_s = 15;
  t[1].max_rate_rad_s = 0.1 * kDeg;  // a limit that is not a float: decided as in double
  t[2].reacquisition_s = 30;
  using K = ObjectiveTerm::Kind;
  const std::vector<ObjectiveTerm> terms = {
      {K::mean_t_rel, 0, 1.0}, {K::at_least, 2, 1.0}, {K::longest_outage, 1, -0.5}};
  const SimdPath best = simd_path();
  for (const std::size_t budget : {kDefaultHistoryCacheBytes, std::size_t{0}}) {
    const HistoryCache cache(f, ExecutionContext(2).with_cache_bytes(budget));
    for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
      if (set_simd_path(path) != path) continue;
      const Evaluation bits = cache.evaluate(t, terms, false);
      const Evaluation bytes = cache.evaluate(t, terms, true);
      expect_identical(bits, bytes);
      for (std::size_t i = 0; i < t.size(); ++i)
        EXPECT_TRUE(
            same_bits(bits.trackers[i].rate_limited.mean, bytes.trackers[i].rate_limited.mean));
      EXPECT_EQ(cache.objective(t, terms), bits.objective) << simd_path_name(path);
      EXPECT_GT(bits.trackers[0].rate_limited.mean, 0.0);
      EXPECT_GT(bits.trackers[1].rate_limited.mean, bits.trackers[0].rate_limited.mean);
      // the rule costs steps: fewer than the same trackers without it
      std::vector<Tracker> plain = three_trackers();
      const Evaluation free = cache.evaluate(plain, terms, false);
      for (std::size_t i = 0; i < t.size(); ++i)
        EXPECT_LT(bits.trackers[i].t_rel.mean, free.trackers[i].t_rel.mean) << i;
    }
  }
  set_simd_path(best);
}
