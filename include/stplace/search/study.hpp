#pragma once
// A placement study: the placement problem (placement.hpp) searched by the
// optimiser (optimizer.hpp), then the best placement re-estimated on fresh
// random streams the search never saw (the in-sample optimum is biased upwards).
#include <atomic>
#include <string>
#include <vector>

#include "stplace/optimizer/optimizer.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/search/journal.hpp"
#include "stplace/search/placement.hpp"
#include "stplace/simulation/metrics.hpp"

namespace stplace {

struct StudyResult {
  Problem best_problem;   ///< the problem with every free tracker at the best placement
  Evaluation best;        ///< on the search's common random numbers
  Evaluation validation;  ///< the same placement on fresh streams
  std::uint64_t validation_seed = 0;
  SearchResult search;
  std::vector<std::string> constraint_names;
  std::vector<double> constraint_values_deg;  ///< at the best placement, all <= 0
  std::vector<std::string> variable_names;
  std::vector<std::string> warnings;
  double wall_s = 0;
};

/// The placement problem as the optimiser sees it (the adapter between the two
/// modules); with a journal, evaluations are journalled and replayed.
class PlacementBlackBox final : public BlackBox {
 public:
  explicit PlacementBlackBox(const PlacementProblem& problem, EvaluationJournal* journal = nullptr);
  std::size_t dimension() const override;
  std::vector<double> lower_bounds() const override;
  std::vector<double> upper_bounds() const override;
  std::size_t constraint_count() const override;
  std::vector<double> constraints(std::span<const double> x) const override;
  std::size_t requirement_count() const override;
  double objective(std::span<const double> x) override;
  std::vector<double> objectives(std::span<const std::vector<double>> xs) override;
  Measurement measure(std::span<const double> x) override;
  std::vector<Measurement> measures(std::span<const std::vector<double>> xs) override;
  std::vector<double> random_point(std::uint64_t seed, std::uint64_t k) const override;

 private:
  const PlacementProblem& p_;
  EvaluationJournal* journal_;
};

/// Runs the whole study on `run` (threads, the cache's budget, the stop request, the
/// team). Throws InputError for settings or constraints that cannot work (an unknown or
/// refused algorithm, no feasible placement). `progress` hears of every evaluation.
/// With `journal`, every evaluation is journalled, and evaluations it already holds are
/// replayed instead of simulated (optimize --checkpoint / --resume).
/// With run.team (optimize --mpi-replications; every process calls this), the replications
/// of the search and of the validation are spread over the processes (PlacementProblem):
/// process 0 searches and returns the one-process result bit for bit, the others return a
/// default StudyResult. Only process 0's stop request, `progress` and `journal` are used.
StudyResult optimize_placement(const Problem& problem, const ExecutionContext& run,
                               const ProgressFunction& progress = {},
                               EvaluationJournal* journal = nullptr);

/// What an evaluation shows the problem cannot ask for: an at_least_<m> term or a
/// min_at_least requirement with m above the number of trackers that deliver at all
/// (the others have T_rel 0 on every step of every replication), so A_m is 0 whatever
/// the placement of the rest. Each starts with its key path.
std::vector<std::string> evaluation_warnings(const Problem& problem, const Evaluation& evaluation);

}  // namespace stplace
