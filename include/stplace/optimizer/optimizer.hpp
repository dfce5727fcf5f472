#pragma once
// Derivative-free maximisation with NLopt, knowing nothing of orbits: it sees
// a BlackBox (decision vector, bounds, objective, constraints c(x) <= 0).
//
// Algorithms are named as NLopt names them. Those that take nonlinear
// inequality constraints (LN_COBYLA, GN_ISRES, GN_AGS, GN_ORIG_DIRECT,
// GN_ORIG_DIRECT_L) get them directly; every other derivative-free algorithm
// runs inside NLopt's AUGLAG (augmented Lagrangian: the constraints become a
// penalty updated between subsidiary runs). Gradient-based algorithms (LD_*,
// GD_*) are refused: the objective is a Monte Carlo count, piecewise constant.
//
// Two kinds of constraint. Geometric ones (constraints()) are cheap and must
// hold: no point outside them is ever evaluated as a sample or returned.
// Requirements (requirement_count() > 0) are measured by the same evaluation as
// the objective (say, the longest outage at most 60 s): NLopt sees them as
// further inequality constraints, and the search ranks points by Deb's
// feasibility rules: a point meeting every requirement beats one that does
// not; between two that do, the higher objective; between two that do not, the
// smaller worst violation.
//
// The search: `samples` random feasible points are evaluated first; local
// algorithms then start from the best `starts` of them (the budget split
// evenly); a global algorithm runs once over the bounds from the best sample,
// followed by a COBYLA polish. The best point over every evaluation is
// returned; a point outside the geometric constraints never is, and one that
// misses a requirement only when no evaluated point meets them all
// (SearchResult::requirements_met is then false).
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace stplace {

/// One evaluation: the objective and, when the box has requirements, each one's
/// margin (<= 0 when met), in the units the box chose for the search.
struct Measurement {
  double objective = 0;
  std::vector<double> requirements;
};

class BlackBox {
 public:
  virtual ~BlackBox() = default;
  virtual std::size_t dimension() const = 0;
  virtual std::vector<double> lower_bounds() const = 0;
  virtual std::vector<double> upper_bounds() const = 0;
  virtual std::size_t constraint_count() const = 0;
  /// c(x), each feasible when <= 0.
  virtual std::vector<double> constraints(std::span<const double> x) const = 0;
  /// The value to maximise (may be expensive).
  virtual double objective(std::span<const double> x) = 0;
  /// The values at several points, in order: objective() at each. A box that
  /// evaluates points together more cheaply overrides it (the placement problem:
  /// one pass over memory for all of them); the search gives it its random samples.
  virtual std::vector<double> objectives(std::span<const std::vector<double>> xs) {
    std::vector<double> out;
    for (const auto& x : xs) out.push_back(objective(x));
    return out;
  }
  /// Requirements measured with the objective: measure() returns this many margins.
  virtual std::size_t requirement_count() const { return 0; }
  /// The objective and the requirement margins at x, from one evaluation.
  virtual Measurement measure(std::span<const double> x) { return {objective(x), {}}; }
  /// measure() at several points, in order (the batched twin of objectives()).
  virtual std::vector<Measurement> measures(std::span<const std::vector<double>> xs) {
    std::vector<Measurement> out;
    for (double f : objectives(xs)) out.push_back({f, {}});
    return out;
  }
  /// A random point, a pure function of (seed, k); the optimiser checks its feasibility.
  virtual std::vector<double> random_point(std::uint64_t seed, std::uint64_t k) const = 0;
};

struct SearchSettings {
  std::string algorithm = "LN_COBYLA";
  std::string local_algorithm = "LN_COBYLA";  ///< inside MLSL, and the polish after a global run
  int max_evals = 2000;          ///< every objective evaluation counts, samples included
  int starts = 16;               ///< local runs (local algorithms); see docs/optimizers.md
  int samples = 0;               ///< random feasible points evaluated first; 0 = 4 x starts
  double xtol = 0.01;            ///< absolute x tolerance of each run, in x's units
  double initial_step = 10;      ///< initial step of local algorithms, in x's units
  int population = 0;            ///< for CRS2, ISRES, ESCH, MLSL; 0 = NLopt's default
  double polish_fraction = 0.2;  ///< share of a global run's budget kept for the polish
  std::uint64_t seed = 1;
};

/// One objective evaluation, as the search saw it.
struct EvaluationRecord {
  int run = 0;  ///< -1 for the random samples, then 0, 1, ... per NLopt run
  std::vector<double> x;
  double objective = 0;
  double max_violation = 0;          ///< max c_i(x) of the geometric constraints; <= 0 is feasible
  double requirement_violation = 0;  ///< the worst requirement margin; <= 0 when all are met
};

struct SearchResult {
  std::vector<double> best_x;
  double best_objective = 0;
  bool found_feasible = false;  ///< a point inside the geometric constraints was evaluated
  /// Whether best_x meets every requirement (true without requirements). When false,
  /// best_x is the evaluated point closest to meeting them.
  bool requirements_met = true;
  double best_requirement_violation = 0;  ///< the worst requirement margin at best_x
  int evaluations = 0;
  std::string method;       ///< what ran, e.g. "AUGLAG(LN_SBPLX) x 8 starts"
  std::string result_code;  ///< NLopt's result of the last run, e.g. "XTOL_REACHED"
  bool interrupted = false;
  std::vector<EvaluationRecord> history;  ///< every evaluation, in order
  /// The best objective meeting every constraint and requirement after each evaluation
  /// (NaN before one).
  std::vector<double> best_so_far;
};

/// Called after every evaluation (for progress displays).
using ProgressFunction = std::function<void(const SearchResult&, int max_evals)>;

/// Whether NLopt's algorithm `name` exists and is derivative-free, with the reason when not.
bool is_supported_algorithm(const std::string& name, std::string* why = nullptr);
/// Whether it takes nonlinear inequality constraints itself (otherwise AUGLAG wraps it).
bool takes_inequality_constraints(const std::string& name);
/// Every algorithm name stplace accepts.
std::vector<std::string> supported_algorithms();

/// Maximises box.objective subject to box.constraints <= 0. Stops early (and
/// marks the result interrupted) when *stop becomes true. Throws
/// std::invalid_argument for an algorithm NLopt refuses, std::runtime_error
/// when no feasible random point can be found, and rethrows any exception
/// the objective throws, after NLopt has returned.
SearchResult maximise(BlackBox& box, const SearchSettings& settings,
                      const std::atomic<bool>* stop = nullptr,
                      const ProgressFunction& progress = {});

}  // namespace stplace
