#include "stplace/optimizer/optimizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace stplace;

namespace {

// Maximise -(x - 3)^2 - (y + 1)^2 inside the disc x^2 + y^2 <= 4 (box [-5, 5]^2).
// Hand-computed optimum: the disc's point nearest (3, -1): 2 (3, -1) / sqrt(10).
class DiscProblem : public BlackBox {
 public:
  std::size_t dimension() const override { return 2; }
  std::vector<double> lower_bounds() const override { return {-5, -5}; }
  std::vector<double> upper_bounds() const override { return {5, 5}; }
  std::size_t constraint_count() const override { return 1; }
  std::vector<double> constraints(std::span<const double> x) const override {
    return {std::hypot(x[0], x[1]) - 2.0};  // a signed distance, like a region's
  }
  double objective(std::span<const double> x) override {
    ++calls;
    if (throw_at && calls == throw_at) throw std::domain_error("objective failed on purpose");
    return -(x[0] - 3) * (x[0] - 3) - (x[1] + 1) * (x[1] + 1);
  }
  std::vector<double> random_point(std::uint64_t seed, std::uint64_t k) const override {
    // A deterministic scatter over the box (the optimiser keeps only the feasible ones).
    const double a = std::fmod(0.618033988749895 * double(k + 1) + 0.1 * double(seed), 1.0);
    const double b = std::fmod(0.754877666246693 * double(k + 1) + 0.3 * double(seed), 1.0);
    return {-5 + 10 * a, -5 + 10 * b};
  }
  int calls = 0;
  int throw_at = 0;
};

const double kOptX = 6 / std::sqrt(10.0), kOptY = -2 / std::sqrt(10.0);

// The same problem evaluating points together: records each batch it is given.
class BatchingDiscProblem : public DiscProblem {
 public:
  std::vector<double> objectives(std::span<const std::vector<double>> xs) override {
    batches.push_back(xs.size());
    std::vector<double> out;
    for (const auto& x : xs) out.push_back(objective(x));
    return out;
  }
  std::vector<std::size_t> batches;
};

}  // namespace

TEST(Optimizer, RandomSamplesGoToTheBoxInBatchesWithTheSameResult) {
  DiscProblem one_by_one;
  BatchingDiscProblem together;
  SearchSettings s;
  s.max_evals = 300;
  s.samples = 21;  // two full batches of 8 and one of 5
  const SearchResult a = maximise(one_by_one, s);
  const SearchResult b = maximise(together, s);
  EXPECT_EQ(together.batches, (std::vector<std::size_t>{8, 8, 5}));
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].x, b.history[i].x) << i;
    EXPECT_EQ(a.history[i].objective, b.history[i].objective) << i;
  }
  EXPECT_EQ(a.best_x, b.best_x);
}

TEST(Optimizer, CobylaFindsTheConstrainedOptimum) {
  DiscProblem p;
  SearchSettings s;
  s.max_evals = 600;
  s.starts = 3;
  s.xtol = 1e-6;
  const SearchResult r = maximise(p, s);
  ASSERT_TRUE(r.found_feasible);
  EXPECT_NEAR(r.best_x[0], kOptX, 2e-3);
  EXPECT_NEAR(r.best_x[1], kOptY, 2e-3);
  EXPECT_LE(p.constraints(r.best_x)[0], 0.0);  // never an infeasible best
  EXPECT_LE(r.evaluations, 600);
  EXPECT_EQ(r.history.size(), static_cast<std::size_t>(r.evaluations));
  EXPECT_EQ(r.best_so_far.size(), r.history.size());
  for (std::size_t i = 1; i < r.best_so_far.size(); ++i)
    if (!std::isnan(r.best_so_far[i - 1])) {
      EXPECT_GE(r.best_so_far[i], r.best_so_far[i - 1]);
    }
}

TEST(Optimizer, UnconstrainedAlgorithmsRunInsideAuglag) {
  DiscProblem p;
  SearchSettings s;
  s.algorithm = "LN_SBPLX";
  s.max_evals = 3000;
  s.starts = 2;
  s.xtol = 1e-6;
  const SearchResult r = maximise(p, s);
  EXPECT_NE(r.method.find("AUGLAG(LN_SBPLX)"), std::string::npos) << r.method;
  ASSERT_TRUE(r.found_feasible);
  EXPECT_NEAR(r.best_x[0], kOptX, 0.02);
  EXPECT_NEAR(r.best_x[1], kOptY, 0.02);
}

TEST(Optimizer, EveryDerivativeFreeAlgorithmRunsFeasiblyOrIsRefusedClearly) {
  const std::vector<std::string> names = supported_algorithms();
  EXPECT_GE(names.size(), 20u);
  for (const std::string& name : names) {
    DiscProblem p;
    SearchSettings s;
    s.algorithm = name;
    s.max_evals = 300;
    s.starts = 2;
    try {
      const SearchResult r = maximise(p, s);
      EXPECT_TRUE(r.found_feasible) << name;
      EXPECT_LE(p.constraints(r.best_x)[0], 0.0) << name;
      EXPECT_LE(r.evaluations, 300) << name;
      EXPECT_GT(r.best_objective, -9.0) << name;  // at least as good as a feasible sample
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(Optimizer, GradientAndUnknownAlgorithmsAreRefused) {
  std::string why;
  EXPECT_FALSE(is_supported_algorithm("LD_MMA", &why));
  EXPECT_NE(why.find("gradients"), std::string::npos);
  EXPECT_FALSE(is_supported_algorithm("LN_COBYLLA", &why));
  EXPECT_TRUE(is_supported_algorithm("GN_DIRECT_L"));
  EXPECT_TRUE(takes_inequality_constraints("GN_ISRES"));
  EXPECT_FALSE(takes_inequality_constraints("LN_BOBYQA"));
  DiscProblem p;
  SearchSettings s;
  s.algorithm = "LD_SLSQP";
  EXPECT_THROW(maximise(p, s), std::invalid_argument);
}

TEST(Optimizer, AnExceptionInTheObjectiveComesBackAfterNlopt) {
  DiscProblem p;
  p.throw_at = 40;  // inside the first NLopt run (after the 12 samples)
  SearchSettings s;
  s.starts = 3;
  EXPECT_THROW(
      {
        try {
          maximise(p, s);
        } catch (const std::domain_error& e) {
          EXPECT_STREQ(e.what(), "objective failed on purpose");
          throw;
        }
      },
      std::domain_error);
}

TEST(Optimizer, StopFlagEndsTheSearchWithTheBestSoFar) {
  DiscProblem p;
  SearchSettings s;
  s.max_evals = 100000;
  std::atomic<bool> stop{false};
  const SearchResult r = maximise(p, s, &stop, [&](const SearchResult& so_far, int) {
    if (so_far.evaluations >= 50) stop = true;
  });
  EXPECT_TRUE(r.interrupted);
  EXPECT_TRUE(r.found_feasible);
  EXPECT_LT(r.evaluations, 60);
}

TEST(Optimizer, SameSettingsSameSequenceOfPoints) {
  for (const char* name : {"LN_COBYLA", "GN_ISRES", "GN_CRS2_LM"}) {
    DiscProblem a, b;
    SearchSettings s;
    s.algorithm = name;
    s.max_evals = 200;
    const SearchResult ra = maximise(a, s), rb = maximise(b, s);
    ASSERT_EQ(ra.history.size(), rb.history.size()) << name;
    for (std::size_t i = 0; i < ra.history.size(); ++i)
      EXPECT_EQ(ra.history[i].x, rb.history[i].x) << name;
  }
}

TEST(Optimizer, NoFeasibleSampleIsAClearError) {
  class Impossible : public DiscProblem {
    std::vector<double> constraints(std::span<const double>) const override { return {1.0}; }
  } p;
  SearchSettings s;
  s.samples = 2;
  try {
    maximise(p, s);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no feasible placement"), std::string::npos);
  }
}

namespace {

// The disc problem with a requirement measured by the objective's own evaluation:
// x <= limit (margin x - limit). Hand-computed optimum for limit 1: the objective's
// peak (3, -1) pulled back to the line x = 1 at y = -1, inside the disc (1 + 1 <= 4).
class RequiredDiscProblem : public DiscProblem {
 public:
  explicit RequiredDiscProblem(double limit) : limit_(limit) {}
  std::size_t requirement_count() const override { return 1; }
  Measurement measure(std::span<const double> x) override {
    ++measurements;
    return {objective(x), {x[0] - limit_}};
  }
  std::vector<Measurement> measures(std::span<const std::vector<double>> xs) override {
    std::vector<Measurement> out;
    for (const auto& x : xs) out.push_back(measure(x));
    return out;
  }
  int measurements = 0;

 private:
  double limit_;
};

}  // namespace

TEST(Optimizer, RequirementsAreConstraintsOfTheSearch) {
  for (const char* algorithm : {"LN_COBYLA", "LN_SBPLX"}) {  // direct, and inside AUGLAG
    RequiredDiscProblem p(1.0);
    SearchSettings s;
    s.algorithm = algorithm;
    s.max_evals = 1500;
    s.starts = 3;
    s.xtol = 1e-7;
    const SearchResult r = maximise(p, s);
    ASSERT_TRUE(r.found_feasible) << algorithm;
    EXPECT_TRUE(r.requirements_met) << algorithm;
    EXPECT_LE(r.best_x[0], 1.0) << algorithm;
    // COBYLA keeps the constraint exactly; AUGLAG's penalty converges more loosely.
    const double tolerance = std::string(algorithm) == "LN_COBYLA" ? 5e-3 : 2e-2;
    EXPECT_NEAR(r.best_x[0], 1.0, tolerance) << algorithm;
    EXPECT_NEAR(r.best_x[1], -1.0, tolerance) << algorithm;
    // Every evaluation is one measurement (the constraint call reuses the objective's).
    EXPECT_EQ(p.measurements, r.evaluations) << algorithm;
    for (const EvaluationRecord& h : r.history)
      EXPECT_EQ(h.requirement_violation, h.x[0] - 1.0) << algorithm;
    // The trace counts only points that meet the requirement.
    for (std::size_t i = 0; i < r.history.size(); ++i)
      if (std::isfinite(r.best_so_far[i])) {
        EXPECT_LE(r.best_so_far[i], r.best_objective);
      }
  }
}

TEST(Optimizer, WithNoPointMeetingARequirementTheClosestIsReturnedAndSaidSo) {
  // x <= -10 is out of the disc's reach: no point meets it; the search returns the
  // evaluated point nearest to it (the smallest x among those inside the disc).
  RequiredDiscProblem p(-10.0);
  SearchSettings s;
  s.max_evals = 1500;
  s.starts = 3;
  const SearchResult r = maximise(p, s);
  ASSERT_TRUE(r.found_feasible);
  EXPECT_FALSE(r.requirements_met);
  double least = HUGE_VAL;
  for (const EvaluationRecord& h : r.history)
    if (h.max_violation <= 0) least = std::min(least, h.requirement_violation);
  EXPECT_EQ(r.best_requirement_violation, least);
  EXPECT_EQ(r.best_x[0] + 10.0, least);
  EXPECT_LT(r.best_x[0], -1.0);  // the search walked towards the requirement
  for (double b : r.best_so_far) EXPECT_TRUE(std::isnan(b));  // nothing met it
}
