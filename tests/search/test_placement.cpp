#include "stplace/search/placement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"
#include "stplace/search/journal.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/simulation.hpp"

using namespace stplace;
using nlohmann::json;

namespace {

json base_problem() {
  return json::parse(R"({
    "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
    "simulation": {"duration_s": 43200, "step_s": 30, "replications": 4, "seed": 3},
    "attitude": {"imaging": {"max_off_nadir_deg": 45, "retarget_interval_s": 30}},
    "trackers": [
      {"name": "A", "az_deg": -90, "el_deg": 30, "sun_exclusion_deg": 40, "earth_exclusion_deg": 25,
       "region": {"outer": [[-170, 0], [-10, 0], [-10, 75], [-170, 75]]}},
      {"name": "B", "az_deg": -40, "el_deg": 45, "sun_exclusion_deg": 40, "earth_exclusion_deg": 25,
       "region": {"outer": [[-170, 0], [-10, 0], [-10, 75], [-170, 75]]}},
      {"name": "F", "az_deg": 180, "el_deg": 20, "fixed": true}
    ],
    "constraints": {"min_separation_deg": 40, "max_separation_deg": 150},
    "objective": {"mean_t_rel": 1, "at_least_2": 1},
    "optimizer": {"max_evals": 300, "starts": 3}
  })");
}

}  // namespace

TEST(Placement, DecisionVectorBoundsAndConstraintsByHand) {
  const PlacementProblem p(load_problem(base_problem()), 2);
  EXPECT_EQ(p.dimension(), 4u);  // A and B; F is fixed
  EXPECT_EQ(p.lower_bounds(), (std::vector<double>{-170, 0, -170, 0}));
  EXPECT_EQ(p.upper_bounds(), (std::vector<double>{-10, 75, -10, 75}));
  // 2 regions + 3 pairs x (min, max).
  ASSERT_EQ(p.constraint_count(), 8u);
  EXPECT_EQ(p.constraint_names()[0], "A region");
  EXPECT_EQ(p.constraint_names()[2], "A-B min separation");
  // A at (-90, 30): 30 deg from the bottom edge. B at (-40, 30): 30 deg from the bottom.
  // A-B: both at el 30, 50 deg apart in azimuth: cos d = sin^2 30 + cos^2 30 cos 50.
  const std::vector<double> x{-90, 30, -40, 30};
  const std::vector<double> c = p.constraints(x);
  EXPECT_NEAR(c[0], -30, 1e-12);
  EXPECT_NEAR(c[1], -30, 1e-12);
  const double ab = std::acos(0.25 + 0.75 * std::cos(50 * kDeg)) / kDeg;
  EXPECT_NEAR(c[2], 40 - ab, 1e-9);
  EXPECT_NEAR(c[3], ab - 150, 1e-9);
  // Outside the region: positive distance.
  EXPECT_NEAR(p.constraints(std::vector<double>{0, 30, -40, 30})[0], 10, 1e-12);
  EXPECT_NEAR(max_violation(c), std::max({c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]}), 0);
}

TEST(Placement, FitnessIsTheCommonRandomNumberEstimate) {
  const Problem problem = load_problem(base_problem());
  const PlacementProblem p(problem, 2);
  const std::vector<double> x{-100, 40, -30, 35};
  const Evaluation a = p.evaluate(x), b = p.evaluate(x);
  EXPECT_EQ(a.objective, b.objective);  // identical x, identical value
  // The same placement flown afresh by evaluate_placement: the same numbers, bit for bit.
  std::vector<Tracker> trackers = problem.tracker_list();
  trackers[0].boresight_B = boresight_from_az_el(-100 * kDeg, 40 * kDeg);
  trackers[1].boresight_B = boresight_from_az_el(-30 * kDeg, 35 * kDeg);
  const Evaluation c = evaluate_placement(problem.flight, trackers, problem.objective, 1);
  EXPECT_EQ(a.objective, c.objective);
  EXPECT_EQ(a.trackers[2].t_rel.mean, c.trackers[2].t_rel.mean);  // the fixed one counts
  // The fixed tracker stays where the file put it.
  const std::vector<Tracker> at = p.trackers_at(x);
  EXPECT_NEAR(norm(at[2].boresight_B - problem.trackers[2].tracker.boresight_B), 0, 1e-15);
}

TEST(Placement, SeveralXInOnePassEqualOneByOne) {
  const PlacementProblem p(load_problem(base_problem()), 2);
  const std::vector<std::vector<double>> xs = {
      {-100, 40, -30, 35}, {-120, 30, -40, 45}, {-100, 40, -30, 35}, {-80, 20, -60, 30}};
  const std::vector<double> together = p.objectives(xs);
  ASSERT_EQ(together.size(), xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) EXPECT_EQ(together[i], p.objective(xs[i])) << i;
  EXPECT_EQ(together[0], together[2]);
  EXPECT_NE(together[0], together[1]);
  // Through the optimiser's adapter; with a journal, what it replays comes from
  // it and the rest is evaluated and journalled in order.
  PlacementBlackBox box(p);
  EXPECT_EQ(box.objectives(xs), together);
  const std::string path = ::testing::TempDir() + "stplace_batch_journal.txt";
  {
    EvaluationJournal journal = EvaluationJournal::create(path, "batch-test");
    PlacementBlackBox journalled(p, &journal);
    EXPECT_EQ(journalled.objectives({xs.data(), 2}),
              (std::vector<double>{together[0], together[1]}));
    EXPECT_EQ(journal.recorded(), 2u);
  }
  {
    EvaluationJournal journal = EvaluationJournal::resume(path, "batch-test");
    PlacementBlackBox resumed(p, &journal);
    EXPECT_EQ(resumed.objectives(xs), together);  // two replayed, two evaluated and appended
    EXPECT_EQ(journal.recorded(), 4u);
  }
  EvaluationJournal journal = EvaluationJournal::resume(path, "batch-test");
  EXPECT_EQ(journal.recorded(), 4u);  // the file holds all four, in order
  PlacementBlackBox replayed(p, &journal);
  EXPECT_EQ(replayed.objectives(xs), together);
  EXPECT_EQ(journal.recorded(), 4u);  // every one replayed, none appended
  std::remove(path.c_str());
}

TEST(Placement, SamplesAreInsideTheRegions) {
  const PlacementProblem p(load_problem(base_problem()), 1);
  for (std::uint64_t k = 0; k < 200; ++k) {
    const std::vector<double> x = p.sample(1, k);
    const std::vector<double> c = p.constraints(x);
    EXPECT_LE(c[0], 0);
    EXPECT_LE(c[1], 0);
  }
  EXPECT_NE(p.sample(1, 0), p.sample(1, 1));
  EXPECT_EQ(p.sample(1, 5), p.sample(1, 5));
}

TEST(Placement, AllFixedIsAnInputError) {
  json doc = base_problem();
  doc["trackers"][0]["fixed"] = true;
  doc["trackers"][1]["fixed"] = true;
  EXPECT_THROW(PlacementProblem(load_problem(doc), 1), InputError);
}

TEST(Study, OneTrackerMatchesAnExhaustiveOneDegreeGrid) {
  // The acceptance rule: the optimiser's best T_rel within 0.002 of the best of an
  // exhaustive 1 deg grid over the region, with the default settings, inside the region.
  json doc = base_problem();
  doc["trackers"] = json::array({doc["trackers"][0]});
  doc["trackers"][0]["region"] = {{"outer", {{-150, 5}, {-30, 5}, {-30, 70}, {-150, 70}}}};
  doc["constraints"] = json::object();
  doc["objective"] = {{"mean_t_rel", 1}};
  doc.erase("optimizer");  // the defaults
  const Problem problem = load_problem(doc);
  const PlacementProblem p(problem, 2);
  double grid_best = -1;
  for (int az = -150; az <= -30; ++az)
    for (int el = 5; el <= 70; ++el)
      grid_best =
          std::max(grid_best, p.evaluate(std::vector<double>{double(az), double(el)}).objective);
  const StudyResult st = optimize_placement(problem, 2);
  EXPECT_GE(st.best.trackers[0].t_rel.mean, grid_best - 0.002)
      << "grid " << grid_best << ", optimiser " << st.best.trackers[0].t_rel.mean;
  EXPECT_LE(st.constraint_values_deg[0], 0.0);
  EXPECT_LE(st.search.evaluations, 2000);
}

TEST(Study, ResultSatisfiesEveryConstraintAndIsReproducibleOnAnyThreadCount) {
  const Problem problem = load_problem(base_problem());
  const StudyResult one = optimize_placement(problem, 1);
  const StudyResult two = optimize_placement(problem, 2);
  for (double c : one.constraint_values_deg) EXPECT_LE(c, 0.0);
  EXPECT_EQ(one.search.best_x, two.search.best_x);
  EXPECT_EQ(one.best.objective, two.best.objective);
  EXPECT_EQ(one.validation.objective, two.validation.objective);
  EXPECT_EQ(one.search.evaluations, 300);
  // The fixed tracker did not move; validation used other streams.
  EXPECT_NEAR(norm(one.best_problem.trackers[2].tracker.boresight_B -
                   problem.trackers[2].tracker.boresight_B),
              0, 1e-15);
  EXPECT_NE(one.validation_seed, problem.flight.seed);
  // Better than where the file put the trackers (the file's placement is feasible).
  const PlacementProblem p(problem, 1);
  EXPECT_GE(one.best.objective, p.evaluate(p.initial_x()).objective);
}

TEST(Study, IncompatibleConstraintsAreAnInputError) {
  json doc = base_problem();
  doc["constraints"]["min_separation_deg"] = 179;  // impossible inside the -Y face
  doc["constraints"].erase("max_separation_deg");
  try {
    optimize_placement(load_problem(doc), 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key_path(), "constraints");
  }
}

// A journal that does not match the search (its first point is not the one the search
// asks for) is an error of --resume, whatever the problem's constraints: the study once
// re-labelled every runtime error of a constrained search "constraints: ...".
TEST(Placement, AJournalThatDivergesIsAResumeErrorNotAConstraintOne) {
  const Problem problem = load_problem(base_problem());
  const std::string path = ::testing::TempDir() + "stplace_diverging_journal.txt";
  std::remove(path.c_str());
  {
    EvaluationJournal journal = EvaluationJournal::create(path, "diverging");
    journal.append(std::vector<double>{-123.25, 1.5, -17.0, 2.5}, Measurement{0.5, {}});
  }
  EvaluationJournal journal = EvaluationJournal::resume(path, "diverging");
  try {
    optimize_placement(problem, 1, {}, &journal);
    FAIL() << "the diverging journal was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key_path(), "--resume") << e.what();
  }
  std::remove(path.c_str());
}

// A requirement changes the answer: the unconstrained optimum of the base problem has
// a 30 s gap with no tracker seeing sky; with constraints.max_outage_s {"1": 0} the
// search returns one that has none on its random streams (and says whether fresh
// streams agree). The journal of such a search holds the margins and replays them.
TEST(Placement, ARequirementIsKeptByTheSearchAndReplayedFromTheJournal) {
  const Problem free_problem = load_problem(base_problem());
  const StudyResult free_study = optimize_placement(free_problem, 2);
  ASSERT_GT(free_study.best.outages[0].longest_s, 0.0) << "the test needs an outage to remove";

  json doc = base_problem();
  doc["constraints"]["max_outage_s"] = {{"1", 0}};
  const Problem required = load_problem(doc);
  const std::string path = ::testing::TempDir() + "stplace_requirement_journal.txt";
  std::remove(path.c_str());
  StudyResult study;
  {
    EvaluationJournal journal = EvaluationJournal::create(path, "requirement");
    study = optimize_placement(required, 2, {}, &journal);
  }
  EXPECT_TRUE(study.search.requirements_met);
  EXPECT_EQ(study.best.outages[0].longest_s, 0.0);
  EXPECT_LT(study.best.objective, free_study.best.objective);  // the requirement costs
  EXPECT_NE(study.search.best_x, free_study.search.best_x);
  // Replayed entirely from the journal: the same search, evaluation for evaluation.
  EvaluationJournal journal = EvaluationJournal::resume(path, "requirement");
  const StudyResult replayed = optimize_placement(required, 1, {}, &journal);
  EXPECT_EQ(journal.replayed(), static_cast<std::size_t>(study.search.evaluations));
  EXPECT_EQ(replayed.search.best_x, study.search.best_x);
  ASSERT_EQ(replayed.search.history.size(), study.search.history.size());
  for (std::size_t i = 0; i < study.search.history.size(); ++i)
    EXPECT_EQ(replayed.search.history[i].requirement_violation,
              study.search.history[i].requirement_violation);
  std::remove(path.c_str());
}
