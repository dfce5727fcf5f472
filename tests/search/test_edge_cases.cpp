// The edge cases that must work (issue: reliability), each end to end through the loader.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "stplace/core/error.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/problem/overrides.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/simulation.hpp"

using namespace stplace;
using nlohmann::json;

namespace {

json base() {
  return json::parse(R"({
    "orbit": {"perigee_altitude_km": 500, "inclination_deg": 97.4, "raan_deg": 30},
    "simulation": {"duration_s": 6000, "step_s": 10, "replications": 2},
    "trackers": [{"name": "A", "az_deg": -90, "el_deg": 30}, {"name": "B", "az_deg": 90, "el_deg": 40}]
  })");
}

Evaluation evaluate(const json& doc, int threads = 2) {
  const Problem p = load_problem(doc);
  return evaluate_placement(p.flight, p.tracker_list(), p.objective, threads);
}

void expect_sane(const Evaluation& ev) {
  for (const auto& t : ev.trackers) {
    EXPECT_GE(t.t_rel.mean, 0.0);
    EXPECT_LE(t.t_rel.mean, 1.0);
    EXPECT_TRUE(std::isfinite(t.sun_blinded.mean));
    EXPECT_TRUE(std::isfinite(t.earth_blocked.mean));
  }
  for (const auto& a : ev.at_least) EXPECT_TRUE(std::isfinite(a.mean));
}

}  // namespace

TEST(EdgeCases, EccentricityZeroAndPointNineNine) {
  json doc = base();
  expect_sane(evaluate(doc));  // e = 0
  // Perigee 100 km and e just below 0.99: ra = rp (1 + e) / (1 - e).
  doc["orbit"]["perigee_altitude_km"] = 100;
  doc["orbit"]["apogee_altitude_km"] = 1282000;
  const Problem p = load_problem(doc);
  EXPECT_NEAR(p.flight.elements.eccentricity, 0.99, 1e-4);
  const OrbitSummary s = summarize_orbit(p.flight);  // a 16-day orbit, sampled at 0.5 s
  EXPECT_GT(s.keplerian_period_s, 86400 * 10.0);
  expect_sane(evaluate(doc));
  doc["orbit"]["apogee_altitude_km"] = 1400000;  // e > 0.99
  EXPECT_THROW(load_problem(doc), InputError);
}

TEST(EdgeCases, PerigeeAtOneHundredKilometres) {
  json doc = base();
  doc["orbit"]["perigee_altitude_km"] = 100;
  const Evaluation ev = evaluate(doc);
  expect_sane(ev);
  doc["orbit"]["perigee_altitude_km"] = 99.9;
  EXPECT_THROW(load_problem(doc), InputError);
}

TEST(EdgeCases, TinyStepsAndOneStep) {
  json doc = base();
  doc["simulation"]["step_s"] = 0.1;
  doc["simulation"]["duration_s"] = 60;
  EXPECT_EQ(evaluate(doc).steps, 600u);
  doc["simulation"]["step_s"] = 10;
  doc["simulation"]["duration_s"] = 10;  // a single step
  const Evaluation one = evaluate(doc);
  EXPECT_EQ(one.steps, 1u);
  expect_sane(one);
  for (const auto& o : one.outages) EXPECT_LE(o.longest_s, 10.0);
}

TEST(EdgeCases, AYearAtOneSecondWithOneReplicationIsStreamed) {
  // 31.6 million steps: evaluate flies it without keeping more than one history.
  json doc = base();
  doc["simulation"] = {{"duration_s", 365.25 * 86400}, {"step_s", 1}, {"replications", 1}};
  const Evaluation ev = evaluate(doc, 1);
  EXPECT_EQ(ev.steps, 31557600u);
  expect_sane(ev);
  EXPECT_TRUE(std::isnan(ev.trackers[0].t_rel.se));  // one replication: no standard error
}

TEST(EdgeCases, EquatorialAndRetrogradeEquatorialOrbits) {
  // The node is undefined at i = 0 and 180 deg: the file's raan_deg is then simply the
  // direction from which the argument of latitude is counted, and everything stays defined.
  for (double i : {0.0, 180.0}) {
    json doc = base();
    doc["orbit"]["inclination_deg"] = i;
    const Problem p = load_problem(doc);
    const Orbit o(p.flight.elements, p.flight.constants, p.flight.j2);
    const StateVector s = o.state_I(1234);
    EXPECT_NEAR(s.r_m.z, 0.0, 1e-6);
    EXPECT_NEAR(normalized(cross(s.r_m, s.v_m_s)).z, i == 0 ? 1.0 : -1.0, 1e-12);
    expect_sane(evaluate(doc));
  }
}

// el = 90 - s: during Sun pointing the Sun sits exactly on the exclusion cone, where
// rounding decides. Every SIMD path must round exactly as the scalar kernel does
// (the same operations in the same order, no FMA), at these ties above all.
TEST(EdgeCases, TrackersExactlyOnTheirThresholdsAreDecidedAlikeOnEverySimdPath) {
  json doc = base();
  doc["trackers"][0]["el_deg"] = 55;  // on the Sun cone in Sun pointing
  doc["trackers"][0]["sun_exclusion_deg"] = 35;
  doc["trackers"][1]["el_deg"] = 55;  // the same, with the Earth limit as close as it gets
  doc["trackers"][1]["az_deg"] = 180;
  doc["trackers"][1]["sun_exclusion_deg"] = 35;
  doc["trackers"][1]["earth_exclusion_deg"] = 1e-6;
  const Problem p = load_problem(doc);
  const SimdPath best = simd_path();
  set_simd_path(SimdPath::scalar);
  const Evaluation scalar = evaluate_placement(p.flight, p.tracker_list(), p.objective, 2);
  expect_sane(scalar);
  // The reference (double precision, angles) agrees up to the tied steps: the Sun-pointing ones.
  const Evaluation reference =
      evaluate_placement_reference(p.flight, p.tracker_list(), p.objective, 2);
  for (std::size_t t = 0; t < 2; ++t)
    EXPECT_NEAR(reference.trackers[t].t_rel.mean, scalar.trackers[t].t_rel.mean, 0.5);
  int ran = 0;
  for (SimdPath path : {SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
    if (set_simd_path(path) != path) continue;  // named by Kernels.EverySimdPathTheCpuHas...
    ++ran;
    const Evaluation e = evaluate_placement(p.flight, p.tracker_list(), p.objective, 2);
    for (std::size_t t = 0; t < 2; ++t) {
      EXPECT_EQ(e.trackers[t].t_rel.mean, scalar.trackers[t].t_rel.mean) << simd_path_name(path);
      EXPECT_EQ(e.trackers[t].sun_blinded.mean, scalar.trackers[t].sun_blinded.mean);
      EXPECT_EQ(e.trackers[t].earth_blocked.mean, scalar.trackers[t].earth_blocked.mean);
    }
    EXPECT_EQ(e.at_least[1].mean, scalar.at_least[1].mean);
  }
  set_simd_path(best);
#if defined(STPLACE_SIMD)
  // SSE2 at least, on every x86-64 with the SIMD kernels built, unless STPLACE_KERNELS=scalar
  if (best_simd_path() != SimdPath::scalar) {
    EXPECT_GE(ran, 1);
  }
#endif
}

TEST(EdgeCases, RegionTouchingTheSeamAndThePoles) {
  json doc = base();
  doc["trackers"][0]["region"] = {{"outer", {{-180, -90}, {180, -90}, {180, 90}, {-180, 90}}}};
  doc["trackers"][1]["fixed"] = true;
  doc["optimizer"] = {{"max_evals", 40}, {"starts", 2}};
  const Problem p = load_problem(doc);
  EXPECT_TRUE(p.trackers[0].region->contains(0, 90));
  EXPECT_TRUE(p.trackers[0].region->contains(-180, -90));
  EXPECT_TRUE(p.trackers[0].region->contains(179.999, 0));
  const StudyResult st = optimize_placement(p, 2);
  for (double c : st.constraint_values_deg) EXPECT_LE(c, 0.0);
}

TEST(EdgeCases, RedundancyTermsNeedTrackersAndNumbersMustBeFinite) {
  json doc = base();
  doc["trackers"].erase(1);
  doc["objective"] = {{"at_least_2", 1}};
  EXPECT_THROW(load_problem(doc), InputError);  // one tracker, m = 2
  for (const char* bad : {"orbit.raan_deg=NaN", "orbit.raan_deg=Infinity", "orbit.raan_deg=1e999",
                          "trackers.0.az_deg=-inf"}) {
    json d = base();
    apply_override(d, bad);
    EXPECT_THROW(load_problem(d), InputError) << bad;
  }
}
