#include "stplace/optimizer/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <nlopt.hpp>

namespace stplace {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool starts_with(const std::string& s, const char* prefix) {
  return s.rfind(prefix, 0) == 0;
}

bool is_auglag(const std::string& name) {
  return name == "AUGLAG" || name == "AUGLAG_EQ" || name == "LN_AUGLAG" || name == "LN_AUGLAG_EQ";
}
bool is_mlsl(const std::string& name) {
  return name == "G_MLSL" || name == "G_MLSL_LDS" || name == "GN_MLSL" || name == "GN_MLSL_LDS";
}
bool is_global(const std::string& name) {
  return starts_with(name, "GN_") || starts_with(name, "G_");
}

nlopt::algorithm algorithm_of(const std::string& name) {
  return static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(name.c_str()));
}

// Everything one NLopt run's callbacks need.
struct RunContext {
  BlackBox* box = nullptr;
  SearchResult* result = nullptr;
  const std::atomic<bool>* stop = nullptr;
  const ProgressFunction* progress = nullptr;
  nlopt::opt* outer = nullptr;
  int run = 0;
  int run_budget = 0;
  int run_evaluations = 0;
  int max_evals = 0;
  bool budget_spent = false;  ///< the stop was ours: the evaluation budget ran out
  std::exception_ptr error;
  // The last measurement: NLopt asks for the objective, then the constraints, at the
  // same point, and the requirements among them come from the objective's evaluation.
  std::vector<double> last_x;
  Measurement last;
};

double worst(const std::vector<double>& c) {
  double w = c.empty() ? 0.0 : -std::numeric_limits<double>::infinity();
  for (double v : c) w = std::max(w, v);
  return w;
}

// Records one evaluation and keeps the best point by Deb's feasibility rules (the
// geometric constraints must hold; then meeting every requirement beats missing one;
// then the higher objective among those meeting them, the smaller violation among
// those missing them).
void record(SearchResult& result, int run, std::span<const double> x, const Measurement& m,
            double violation) {
  const double requirement = worst(m.requirements);
  result.history.push_back(
      {run, std::vector<double>(x.begin(), x.end()), m.objective, violation, requirement});
  ++result.evaluations;
  if (violation <= 0.0) {
    const bool met = requirement <= 0.0;
    bool better = !result.found_feasible;
    if (!better && met != result.requirements_met)
      better = met;
    else if (!better && met)
      better = m.objective > result.best_objective;
    else if (!better)
      better =
          requirement < result.best_requirement_violation ||
          (requirement == result.best_requirement_violation && m.objective > result.best_objective);
    if (better) {
      result.found_feasible = true;
      result.requirements_met = met;
      result.best_requirement_violation = requirement;
      result.best_objective = m.objective;
      result.best_x.assign(x.begin(), x.end());
    }
  }
  result.best_so_far.push_back(
      result.found_feasible && result.requirements_met ? result.best_objective : kNaN);
}

// One evaluation inside an NLopt run: counted against the budgets, recorded, kept as
// the context's last measurement. Null when the budget or the stop flag ends the run.
const Measurement* measure_in_run(RunContext& ctx, std::span<const double> x) {
  const bool out_of_budget =
      ctx.run_evaluations >= ctx.run_budget || ctx.result->evaluations >= ctx.max_evals;
  if (out_of_budget || (ctx.stop && ctx.stop->load())) {
    ctx.budget_spent = out_of_budget;
    ctx.outer->force_stop();
    return nullptr;
  }
  Measurement m = ctx.box->measure(x);
  if (!std::isfinite(m.objective)) throw std::runtime_error("the objective is not a finite number");
  if (m.requirements.size() != ctx.box->requirement_count())
    throw std::logic_error("the box measured another number of requirements than it has");
  ++ctx.run_evaluations;
  record(*ctx.result, ctx.run, x, m, worst(ctx.box->constraints(x)));
  ctx.last_x.assign(x.begin(), x.end());
  ctx.last = std::move(m);
  if (ctx.progress && *ctx.progress) (*ctx.progress)(*ctx.result, ctx.max_evals);
  return &ctx.last;
}

// NLopt minimises: it sees -objective. Nothing may escape through NLopt's C
// code: every exception is kept and NLopt is told to stop.
double objective_callback(unsigned n, const double* x, double* /*grad*/, void* data) {
  auto* ctx = static_cast<RunContext*>(data);
  try {
    const Measurement* m = measure_in_run(*ctx, std::span<const double>(x, n));
    return m ? -m->objective : HUGE_VAL;
  } catch (...) {
    ctx->error = std::current_exception();
    ctx->outer->force_stop();
    return HUGE_VAL;
  }
}

// The geometric constraints, then the requirements of the measurement at x (the
// objective's, when NLopt asks at the point it just evaluated; a new one otherwise).
void constraint_callback(unsigned m, double* out, unsigned n, const double* x, double* /*grad*/,
                         void* data) {
  auto* ctx = static_cast<RunContext*>(data);
  try {
    const std::span<const double> xs(x, n);
    std::vector<double> c = ctx->box->constraints(xs);
    if (ctx->box->requirement_count() > 0) {
      const bool same =
          ctx->last_x.size() == n && std::equal(xs.begin(), xs.end(), ctx->last_x.begin());
      const Measurement* measured = same ? &ctx->last : measure_in_run(*ctx, xs);
      if (!measured) {
        std::fill(out, out + m, HUGE_VAL);
        return;
      }
      c.insert(c.end(), measured->requirements.begin(), measured->requirements.end());
    }
    std::copy(c.begin(), c.begin() + m, out);
  } catch (...) {
    ctx->error = std::current_exception();
    ctx->outer->force_stop();
    std::fill(out, out + m, HUGE_VAL);
  }
}

void configure(nlopt::opt& o, const SearchSettings& s, const std::vector<double>& lo,
               const std::vector<double>& hi, int budget) {
  o.set_lower_bounds(lo);
  o.set_upper_bounds(hi);
  o.set_xtol_abs(s.xtol);
  o.set_maxeval(budget);
  if (s.population > 0) o.set_population(static_cast<unsigned>(s.population));
  std::vector<double> step(lo.size());
  for (std::size_t i = 0; i < lo.size(); ++i)
    step[i] = std::min(s.initial_step, 0.5 * (hi[i] - lo[i]));
  o.set_initial_step(step);
}

// The optimiser for `name`: itself when it takes the constraints (or there are
// none), else AUGLAG around it. `describe` receives what runs.
nlopt::opt build(const std::string& name, const SearchSettings& s, const std::vector<double>& lo,
                 const std::vector<double>& hi, std::size_t constraints, int budget,
                 std::string& describe) {
  const auto n = static_cast<unsigned>(lo.size());
  nlopt::opt inner(algorithm_of(name), n);
  configure(inner, s, lo, hi, budget);
  describe = name;
  if (is_mlsl(name) || is_auglag(name)) {
    nlopt::opt local(algorithm_of(s.local_algorithm), n);
    configure(local, s, lo, hi, budget);
    inner.set_local_optimizer(local);
    describe += "(" + s.local_algorithm + ")";
  }
  if (constraints == 0 || takes_inequality_constraints(name)) return inner;
  nlopt::opt outer(nlopt::AUGLAG, n);
  configure(outer, s, lo, hi, budget);
  outer.set_local_optimizer(inner);
  describe = "AUGLAG(" + describe + ")";
  return outer;
}

}  // namespace

bool takes_inequality_constraints(const std::string& name) {
  return name == "LN_COBYLA" || name == "GN_ISRES" || name == "GN_AGS" ||
         name == "GN_ORIG_DIRECT" || name == "GN_ORIG_DIRECT_L" || is_auglag(name);
}

bool is_supported_algorithm(const std::string& name, std::string* why) {
  const int code = static_cast<int>(nlopt_algorithm_from_string(name.c_str()));
  if (code < 0) {
    if (why) *why = "not an NLopt algorithm name";
    return false;
  }
  if (starts_with(name, "LD_") || starts_with(name, "GD_") || name == "LD_AUGLAG" ||
      name == "LD_AUGLAG_EQ") {
    if (why)
      *why =
          "needs gradients, but T_rel is a Monte Carlo count (piecewise constant in the "
          "angles); use a derivative-free algorithm (LN_* or GN_*)";
    return false;
  }
  return true;
}

std::vector<std::string> supported_algorithms() {
  std::vector<std::string> names;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    const char* s = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a));
    if (s && is_supported_algorithm(s)) names.emplace_back(s);
  }
  return names;
}

namespace {

// Step 1 of a search: random points that satisfy the constraints (cheap checks,
// no objective), as many as the settings ask for.
std::vector<std::vector<double>> draw_feasible_samples(const BlackBox& box, const SearchSettings& s,
                                                       int max_evals) {
  const int wanted = std::clamp(s.samples > 0 ? s.samples : 4 * std::max(1, s.starts), 1,
                                std::max(1, max_evals / 2));
  std::vector<std::vector<double>> candidates;
  const std::uint64_t attempts = 2000ULL * static_cast<std::uint64_t>(wanted) + 100000ULL;
  for (std::uint64_t k = 0; k < attempts && static_cast<int>(candidates.size()) < wanted; ++k) {
    std::vector<double> x = box.random_point(s.seed, k);
    if (worst(box.constraints(x)) <= 0.0) candidates.push_back(std::move(x));
  }
  if (candidates.empty())
    throw std::runtime_error("no feasible placement in " + std::to_string(attempts) +
                             " random draws: the regions and the separation constraints may "
                             "be incompatible");
  return candidates;
}

// Their objectives, a batch at a time, so that a box that evaluates points together
// (one pass over memory for all) gets them together; the stop flag is read between
// batches. Returns the samples' indices, best first.
std::vector<std::size_t> evaluate_samples(BlackBox& box,
                                          const std::vector<std::vector<double>>& candidates,
                                          const std::atomic<bool>* stop,
                                          const ProgressFunction& progress, int max_evals,
                                          SearchResult& result) {
  constexpr std::size_t kSampleBatch = 8;
  std::vector<Measurement> values;
  for (std::size_t b = 0; b < candidates.size(); b += kSampleBatch) {
    if (stop && stop->load()) {
      result.interrupted = true;
      break;
    }
    const std::size_t e = std::min(candidates.size(), b + kSampleBatch);
    std::vector<Measurement> batch = box.measures({candidates.data() + b, e - b});
    if (batch.size() != e - b) throw std::logic_error("the box measured another number of points");
    for (std::size_t i = b; i < e; ++i) {
      values.push_back(std::move(batch[i - b]));
      if (values.back().requirements.size() != box.requirement_count())
        throw std::logic_error("the box measured another number of requirements than it has");
      record(result, -1, candidates[i], values.back(), worst(box.constraints(candidates[i])));
      if (progress) progress(result, max_evals);
    }
  }
  // Best first by the feasibility rules (every sample is inside the geometric constraints).
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double va = std::max(0.0, worst(values[a].requirements));
    const double vb = std::max(0.0, worst(values[b].requirements));
    if (va != vb) return va < vb;
    return values[a].objective > values[b].objective;
  });
  return order;
}

struct PlannedRun {
  std::string algorithm;
  std::vector<double> x0;  ///< empty: from the best point found so far
  double share;            ///< of the budget left when the run starts
};

// Step 2: the NLopt runs. A global algorithm runs from the best sample, then a local
// polish; a local one runs from the best `starts` samples, each with an equal share
// of what is left.
std::vector<PlannedRun> plan_runs(const SearchSettings& s,
                                  const std::vector<std::vector<double>>& candidates,
                                  const std::vector<std::size_t>& order) {
  std::vector<PlannedRun> runs;
  if (order.empty()) return runs;
  if (is_global(s.algorithm)) {
    runs.push_back({s.algorithm, candidates[order[0]], 1.0 - s.polish_fraction});
    if (s.polish_fraction > 0) runs.push_back({s.local_algorithm, {}, 1.0});
    return runs;
  }
  const int starts = std::max(1, s.starts);
  for (int r = 0; r < starts; ++r)
    runs.push_back({s.algorithm, candidates[order[static_cast<std::size_t>(r) % order.size()]],
                    1.0 / (starts - r)});
  return runs;
}

// One NLopt run of `budget` evaluations (number r of the search); records every
// evaluation in `result` and returns how the run was described.
std::string run_one(BlackBox& box, const SearchSettings& s, const PlannedRun& run, std::size_t r,
                    int budget, int max_evals, const std::atomic<bool>* stop,
                    const ProgressFunction& progress, SearchResult& result) {
  const std::vector<double> lo = box.lower_bounds(), hi = box.upper_bounds();
  std::string describe;
  const std::size_t constraints = box.constraint_count() + box.requirement_count();
  nlopt::opt o = build(run.algorithm, s, lo, hi, constraints, budget, describe);
  RunContext ctx;
  ctx.box = &box;
  ctx.result = &result;
  ctx.stop = stop;
  ctx.progress = &progress;
  ctx.outer = &o;
  ctx.run = static_cast<int>(r);
  ctx.run_budget = budget;
  ctx.max_evals = max_evals;
  o.set_min_objective(objective_callback, &ctx);
  if (constraints > 0)
    o.add_inequality_mconstraint(constraint_callback, &ctx, std::vector<double>(constraints, 0.0));
  // Stochastic algorithms draw from NLopt's generator: seed it per run.
  nlopt::srand(static_cast<unsigned long>(s.seed * 1000003ULL + r));
  std::vector<double> x = run.x0.empty() ? result.best_x : run.x0;
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
  double f = 0;
  try {
    const nlopt::result code = o.optimize(x, f);
    result.result_code = nlopt_result_to_string(static_cast<nlopt_result>(code));
  } catch (const nlopt::forced_stop&) {
    result.result_code = ctx.budget_spent ? "MAXEVAL_REACHED" : "FORCED_STOP";
  } catch (const nlopt::roundoff_limited&) {
    result.result_code = "ROUNDOFF_LIMITED";
  } catch (const std::invalid_argument& e) {
    if (ctx.error) std::rethrow_exception(ctx.error);
    throw std::invalid_argument("NLopt refused " + describe + " for this problem (" + e.what() +
                                ")");
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::runtime_error&) {
    if (ctx.error) std::rethrow_exception(ctx.error);
    result.result_code = "FAILURE";
  }
  if (ctx.error) std::rethrow_exception(ctx.error);
  if (stop && stop->load()) result.interrupted = true;
  return describe;
}

}  // namespace

SearchResult maximise(BlackBox& box, const SearchSettings& s, const std::atomic<bool>* stop,
                      const ProgressFunction& progress) {
  std::string why;
  if (!is_supported_algorithm(s.algorithm, &why))
    throw std::invalid_argument("algorithm " + s.algorithm + ": " + why);
  if (!is_supported_algorithm(s.local_algorithm, &why) || is_global(s.local_algorithm))
    throw std::invalid_argument("local algorithm " + s.local_algorithm + ": " +
                                (why.empty() ? "must be a local (LN_*) algorithm" : why));
  SearchResult result;
  const int max_evals = std::max(1, s.max_evals);
  const std::vector<std::vector<double>> candidates = draw_feasible_samples(box, s, max_evals);
  const std::vector<std::size_t> order =
      evaluate_samples(box, candidates, stop, progress, max_evals, result);
  std::vector<PlannedRun> runs = plan_runs(s, candidates, order);
  // Local runs that converge early leave budget: restart from the next-best samples
  // (then from the best point found) until it is spent.
  const bool global = is_global(s.algorithm);
  const int min_run = 2 * static_cast<int>(box.dimension()) + 2;
  std::vector<std::string> described;
  std::size_t ran = 0;  // the local runs made (a small budget ends before the planned starts)
  for (std::size_t r = 0; !result.interrupted; ++r) {
    const int left = max_evals - result.evaluations;
    if (left < (r < runs.size() ? 1 : min_run)) break;
    if (r >= runs.size()) {
      if (global) break;
      const std::size_t next = r < order.size() ? order[r] : order[r % order.size()];
      runs.push_back(
          {s.algorithm, r < order.size() ? candidates[next] : std::vector<double>{}, 1.0});
    }
    const int budget = std::max(1, static_cast<int>(std::floor(left * runs[r].share)));
    const std::string describe =
        run_one(box, s, runs[r], r, budget, max_evals, stop, progress, result);
    ++ran;
    if (described.empty() || described.back() != describe) described.push_back(describe);
  }
  for (std::size_t i = 0; i < described.size(); ++i)
    result.method += (i ? " then " : "") + described[i];
  if (!global && ran > 0)
    result.method += " x " + std::to_string(ran) + (ran == 1 ? " start" : " starts");
  result.method = "best of " + std::to_string(candidates.size()) + " random feasible sample" +
                  (candidates.size() == 1 ? "" : "s") +
                  (ran > 0 ? ", then " + result.method : " (no budget left for a local run)");
  return result;
}

}  // namespace stplace
