// Replications spread over the processes of a team (evaluate and optimize
// --mpi-replications). The team here is threads exchanging through a barrier, the same
// collectives as MPI's (tests/cli/test_mpi.sh runs the MPI one): every build checks that
// the search, its evaluations and its validation are bit for bit the one-process ones.
#include <gtest/gtest.h>

#include <barrier>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"
#include "stplace/search/placement.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/simulation.hpp"
#include "stplace/simulation/team.hpp"

using namespace stplace;
using nlohmann::json;

namespace {

// What the ranks share: a barrier and a slot each.
struct Exchange {
  explicit Exchange(int n) : sync(n), slots(static_cast<std::size_t>(n)) {}
  std::barrier<> sync;
  std::vector<std::vector<std::uint64_t>> slots;
  std::vector<double> message;
};

class ThreadTeam final : public ReplicationTeam {
 public:
  ThreadTeam(Exchange& x, int rank, int size) : x_(x), rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::vector<std::uint64_t> gather(const std::vector<std::uint64_t>& mine) override {
    x_.slots[static_cast<std::size_t>(rank_)] = mine;
    x_.sync.arrive_and_wait();
    std::vector<std::uint64_t> all;
    if (root())
      for (const auto& slot : x_.slots) all.insert(all.end(), slot.begin(), slot.end());
    x_.sync.arrive_and_wait();  // no slot is written again before rank 0 has read them all
    return all;
  }
  std::vector<double> broadcast(const std::vector<double>& message) override {
    if (root()) x_.message = message;
    x_.sync.arrive_and_wait();
    std::vector<double> out = x_.message;
    x_.sync.arrive_and_wait();
    return out;
  }

 private:
  Exchange& x_;
  int rank_, size_;
};

// Runs body(team) on `ranks` threads, one rank each; returns rank 0's result and rethrows
// rank 0's exception (after every rank has returned: a rank left waiting would hang here).
template <class Result>
Result on_team(int ranks, const std::function<Result(ReplicationTeam&)>& body) {
  Exchange x(ranks);
  std::vector<std::thread> others;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranks));
  for (int r = 1; r < ranks; ++r)
    others.emplace_back([&, r] {
      ThreadTeam team(x, r, ranks);
      try {
        body(team);
      } catch (...) {
        errors[static_cast<std::size_t>(r)] = std::current_exception();
      }
    });
  ThreadTeam team(x, 0, ranks);
  Result out{};
  try {
    out = body(team);
  } catch (...) {
    errors[0] = std::current_exception();
  }
  for (std::thread& t : others) t.join();
  for (int r = 1; r < ranks; ++r)
    if (errors[static_cast<std::size_t>(r)]) std::rethrow_exception(errors[r]);
  if (errors[0]) std::rethrow_exception(errors[0]);
  return out;
}

// Trackers with a delivery rule and the accuracy sets, a radiator and a requirement: every
// kind of count the team packs.
json problem_document() {
  return json::parse(R"({
    "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
    "simulation": {"duration_s": 21600, "step_s": 30, "replications": 5, "seed": 11},
    "attitude": {"imaging": {"max_off_nadir_deg": 45, "retarget_interval_s": 30}},
    "trackers": [
      {"name": "A", "az_deg": -90, "el_deg": 30, "sun_exclusion_deg": 40,
       "earth_exclusion_deg": 25, "reacquisition_s": 60,
       "region": {"outer": [[-170, 0], [-10, 0], [-10, 75], [-170, 75]]}},
      {"name": "B", "az_deg": -40, "el_deg": 45, "sun_exclusion_deg": 40,
       "earth_exclusion_deg": 25,
       "region": {"outer": [[-170, 0], [-10, 0], [-10, 75], [-170, 75]]}},
      {"name": "F", "az_deg": 180, "el_deg": 20, "fixed": true}
    ],
    "devices": [{"type": "radiator", "az_deg": 90, "el_deg": -20}],
    "constraints": {"min_separation_deg": 40, "min_at_least": {"1": 0.9}},
    "objective": {"mean_t_rel": 1, "at_least_2": 1, "longest_outage_1": -1e-5,
                  "RAD1.earth_view_factor": -0.5},
    "optimizer": {"max_evals": 120, "starts": 2}
  })");
}

void expect_same_study(const StudyResult& alone, const StudyResult& shared) {
  ASSERT_EQ(alone.search.best_x, shared.search.best_x);
  EXPECT_EQ(alone.search.evaluations, shared.search.evaluations);
  EXPECT_EQ(alone.best.objective, shared.best.objective);
  EXPECT_EQ(alone.best.objective_se, shared.best.objective_se);
  EXPECT_EQ(alone.validation.objective, shared.validation.objective);
  EXPECT_EQ(alone.validation.objective_se, shared.validation.objective_se);
  ASSERT_EQ(alone.best.trackers.size(), shared.best.trackers.size());
  for (std::size_t t = 0; t < alone.best.trackers.size(); ++t) {
    EXPECT_EQ(alone.best.trackers[t].t_rel.mean, shared.best.trackers[t].t_rel.mean);
    EXPECT_EQ(alone.best.trackers[t].by_mode.sky[0], shared.best.trackers[t].by_mode.sky[0]);
    EXPECT_EQ(alone.validation.trackers[t].t_rel.mean, shared.validation.trackers[t].t_rel.mean);
  }
  ASSERT_EQ(alone.best.devices.size(), 1u);
  ASSERT_EQ(shared.best.devices.size(), 1u);
  EXPECT_EQ(alone.best.devices[0].earth_view_factor.mean,
            shared.best.devices[0].earth_view_factor.mean);
  EXPECT_EQ(alone.warnings, shared.warnings);
}

}  // namespace

TEST(ReplicationTeam, BlocksCoverTheReplicationsInOrder) {
  Exchange x(3);
  std::size_t next = 0;
  for (int r = 0; r < 3; ++r) {
    const ThreadTeam team(x, r, 3);
    EXPECT_EQ(team.first(7), next);
    next = team.last(7);
    EXPECT_LE(next - team.first(7), 3u);
    EXPECT_GE(next - team.first(7), 2u);
  }
  EXPECT_EQ(next, 7u);
  const ThreadTeam fourth(x, 3, 5);  // more ranks than replications: some have none
  EXPECT_EQ(fourth.first(2), fourth.last(2));
}

TEST(ReplicationTeam, AStudyOverThreeRanksIsTheOneProcessStudy) {
  const Problem problem = load_problem(problem_document());
  const StudyResult alone = optimize_placement(problem, 1);
  const StudyResult shared = on_team<StudyResult>(3, [&](ReplicationTeam& team) {
    return optimize_placement(problem, ExecutionContext(1).with_team(&team));
  });
  expect_same_study(alone, shared);
}

TEST(ReplicationTeam, MoreRanksThanReplicationsAndStreamedHistoriesChangeNothing) {
  const Problem problem = load_problem(problem_document());
  const StudyResult alone = optimize_placement(problem, 1);
  // Seven ranks for five replications, and no cache: every rank flies its block again
  // at every evaluation.
  const StudyResult shared = on_team<StudyResult>(7, [&](ReplicationTeam& team) {
    return optimize_placement(problem, ExecutionContext(1).with_cache_bytes(0).with_team(&team));
  });
  expect_same_study(alone, shared);
}

TEST(ReplicationTeam, AnEvaluationOverRanksIsTheOneProcessOne) {
  const Problem problem = load_problem(problem_document());
  const Evaluation alone = evaluate_placement(problem.flight, problem.tracker_list(),
                                              problem.objective, 1, problem.device_list());
  const Evaluation shared = on_team<Evaluation>(2, [&](ReplicationTeam& team) {
    return evaluate_placement(problem.flight, problem.tracker_list(), problem.objective,
                              ExecutionContext(1).with_team(&team), problem.device_list());
  });
  EXPECT_EQ(alone.objective, shared.objective);
  EXPECT_EQ(alone.objective_se, shared.objective_se);
  EXPECT_EQ(alone.trackers[0].sun_blinded.mean, shared.trackers[0].sun_blinded.mean);
  EXPECT_EQ(alone.trackers[0].by_mode.sun[1], shared.trackers[0].by_mode.sun[1]);
  EXPECT_EQ(alone.devices[0].earth_view_factor.mean, shared.devices[0].earth_view_factor.mean);
}

TEST(ReplicationTeam, AFailingSearchReleasesTheOtherRanks) {
  json doc = problem_document();
  doc["constraints"]["min_separation_deg"] = 179;  // no feasible placement: rank 0 throws
  const Problem problem = load_problem(doc);
  // The test would hang, not fail, if the other ranks were left waiting in serve().
  EXPECT_THROW(on_team<StudyResult>(3,
                                    [&](ReplicationTeam& team) {
                                      return optimize_placement(
                                          problem, ExecutionContext(1).with_team(&team));
                                    }),
               InputError);
}
