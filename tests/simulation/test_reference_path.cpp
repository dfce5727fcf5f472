// The fast paths (stepped trigonometry, single-precision history, SIMD
// cosine tests, fused trackers, tile streaming, cached histories) against the
// plain model (direct trigonometry every step, double precision, angles,
// one tracker at a time) on every shipped problem: every number `evaluate`
// reports must be the same, digit for digit.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "stplace/output/report.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/simulation/simulation.hpp"

using namespace stplace;

TEST(ReferencePath, EveryShippedProblemReportsTheSameDigits) {
  std::size_t problems = 0;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(STPLACE_SOURCE_DIR) / "problems")) {
    if (entry.path().extension() != ".json") continue;
    ++problems;
    const Problem p =
        load_problem(parse_json_text(read_text_file(entry.path(), 1 << 24), "problem"), {},
                     entry.path().parent_path().string());
    const std::vector<Tracker> trackers = p.tracker_list();
    const Evaluation fast = evaluate_placement(p.flight, trackers, p.objective, 2, p.device_list());
    const Evaluation plain =
        evaluate_placement_reference(p.flight, trackers, p.objective, 2, p.device_list());
    EXPECT_EQ(evaluation_text(p, fast), evaluation_text(p, plain)) << entry.path();
    // The raw difference, for the record: steps whose decision differs.
    double worst = 0;
    const double steps = static_cast<double>(fast.steps * fast.replications);
    for (std::size_t t = 0; t < trackers.size(); ++t)
      worst = std::max(
          worst, std::abs(fast.trackers[t].t_rel.mean - plain.trackers[t].t_rel.mean) * steps);
    std::cout << entry.path().filename().string() << ": " << steps
              << " steps a tracker, T_rel differs by " << worst << " steps\n";
  }
  EXPECT_GE(problems, 7u);
}
