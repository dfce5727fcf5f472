#include "stplace/study.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "stplace/error.hpp"
#include "stplace/report.hpp"

namespace stplace {
namespace {

// SplitMix64: a seed for the validation streams, far from the search's.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

SearchSettings search_settings(const OptimizerSettings& o) {
  SearchSettings s;
  s.algorithm = o.algorithm;
  s.local_algorithm = o.local_algorithm;
  s.max_evals = o.max_evals;
  s.starts = o.starts;
  s.samples = o.samples;
  s.xtol = o.xtol_deg;
  s.initial_step = o.initial_step_deg;
  s.population = o.population;
  s.polish_fraction = o.polish_fraction;
  s.seed = o.seed;
  return s;
}

std::string search_fingerprint(const Problem& problem) {
  return sha256_hex(resolved_json(problem).dump());
}

PlacementBlackBox::PlacementBlackBox(const PlacementProblem& p, EvaluationJournal* journal)
    : p_(p), journal_(journal) {}
std::size_t PlacementBlackBox::dimension() const {
  return p_.dimension();
}
std::vector<double> PlacementBlackBox::lower_bounds() const {
  return p_.lower_bounds();
}
std::vector<double> PlacementBlackBox::upper_bounds() const {
  return p_.upper_bounds();
}
std::size_t PlacementBlackBox::constraint_count() const {
  return p_.constraint_count();
}
std::vector<double> PlacementBlackBox::constraints(std::span<const double> x) const {
  return p_.constraints(x);
}
double PlacementBlackBox::objective(std::span<const double> x) {
  const std::vector<double> one(x.begin(), x.end());
  return objectives({&one, 1}).front();  // one way through the journal
}
std::vector<double> PlacementBlackBox::objectives(std::span<const std::vector<double>> xs) {
  // What the journal still replays comes from it (in order, as objective() would
  // take it); the rest is evaluated in one pass and journalled in order.
  std::vector<double> out(xs.size());
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const std::optional<double> replayed = journal_ ? journal_->replay(xs[i]) : std::nullopt;
    if (replayed)
      out[i] = *replayed;
    else
      missing.push_back(i);
  }
  std::vector<std::vector<double>> to_evaluate;
  for (std::size_t i : missing) to_evaluate.push_back(xs[i]);
  const std::vector<double> values =
      to_evaluate.empty() ? std::vector<double>{} : p_.objectives(to_evaluate);
  for (std::size_t j = 0; j < missing.size(); ++j) {
    out[missing[j]] = values[j];
    if (journal_) journal_->append(xs[missing[j]], values[j]);
  }
  return out;
}

std::vector<double> PlacementBlackBox::random_point(std::uint64_t seed, std::uint64_t k) const {
  return p_.sample(seed, k);
}

StudyResult optimise_placement(const Problem& problem, int threads, const std::atomic<bool>* stop,
                               const ProgressFunction& progress, EvaluationJournal* journal,
                               std::size_t cache_bytes) {
  const auto start = std::chrono::steady_clock::now();
  const PlacementProblem placement(problem, threads, cache_bytes);
  PlacementBlackBox box(placement, journal);
  StudyResult out;
  try {
    out.search = maximise(box, search_settings(problem.optimizer), stop, progress);
  } catch (const std::invalid_argument& e) {
    throw InputError("optimizer.algorithm", e.what());
  } catch (const std::runtime_error& e) {
    if (!box.constraint_count()) throw;
    throw InputError("constraints", e.what());
  }
  if (!out.search.found_feasible)
    throw std::runtime_error("the search ended before it evaluated any feasible placement");

  const std::vector<double>& x = out.search.best_x;
  out.best_problem = problem;
  const std::vector<Tracker> trackers = placement.trackers_at(x);
  for (std::size_t t = 0; t < trackers.size(); ++t)
    out.best_problem.trackers[t].tracker = trackers[t];
  out.best = placement.evaluate(x, true);
  out.constraint_names = placement.constraint_names();
  out.constraint_values_deg = placement.constraints(x);
  out.variable_names = placement.variable_names();
  if (max_violation(out.constraint_values_deg) > 0)
    throw std::logic_error("internal error: the best placement violates a constraint");

  FlightSetup fresh = problem.flight;
  out.validation_seed = mix(problem.flight.seed ^ mix(problem.optimizer.seed));
  fresh.seed = out.validation_seed;
  out.validation = evaluate_placement(fresh, trackers, problem.objective, threads);
  const double se =
      std::hypot(std::isfinite(out.best.objective_se) ? out.best.objective_se : 0.0,
                 std::isfinite(out.validation.objective_se) ? out.validation.objective_se : 0.0);
  const double gap = out.best.objective - out.validation.objective;
  if (se > 0 && std::abs(gap) > 3 * se) {
    out.warnings.push_back(
        "the validation objective differs from the in-sample one by " + std::to_string(gap) + " (" +
        std::to_string(gap / se) +
        " standard errors): the search has fitted the noise of its random streams; raise "
        "simulation.replications");
  } else if (se == 0 && gap != 0) {
    out.warnings.push_back("the validation objective differs from the in-sample one by " +
                           std::to_string(gap) + " with a zero standard error");
  }
  if (out.search.interrupted)
    out.warnings.push_back("interrupted: the best placement found so far");
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

nlohmann::json study_json(const StudyResult& st) {
  using nlohmann::json;
  json j = evaluation_json(st.best_problem, st.best);
  j["evaluations"] = st.search.evaluations;
  j["algorithm"] = st.best_problem.optimizer.algorithm;
  j["method"] = st.search.method;
  j["result_code"] = st.search.result_code;
  j["interrupted"] = st.search.interrupted;
  j["wall_s"] = st.wall_s;
  json v = evaluation_json(st.best_problem, st.validation);
  v["seed"] = st.validation_seed;
  v.erase("name");
  j["validation"] = v;
  json constraints = json::array();
  for (std::size_t i = 0; i < st.constraint_names.size(); ++i)
    constraints.push_back(
        {{"name", st.constraint_names[i]}, {"value_deg", st.constraint_values_deg[i]}});
  j["constraints"] = constraints;
  j["warnings"] = st.warnings;
  json x = json::object();
  for (std::size_t i = 0; i < st.variable_names.size(); ++i)
    x[st.variable_names[i]] = st.search.best_x[i];
  j["best_x"] = x;
  json trace = json::array();
  for (double b : st.search.best_so_far)
    trace.push_back(std::isfinite(b) ? json(b) : json(nullptr));
  j["trace"] = trace;
  j["problem"] = resolved_json(st.best_problem);
  for (std::size_t t = 0; t < st.best_problem.trackers.size(); ++t)
    j["trackers"][t]["fixed"] = st.best_problem.trackers[t].fixed;
  return j;
}

std::string study_text(const StudyResult& st) {
  std::ostringstream o;
  o << evaluation_text(st.best_problem, st.best);
  char line[256];
  std::snprintf(
      line, sizeof line,
      "\nvalidation on fresh random streams: objective %.6f +- %.6f (in-sample %.6f +- %.6f)\n",
      st.validation.objective, st.validation.objective_se, st.best.objective, st.best.objective_se);
  o << line;
  for (std::size_t t = 0; t < st.validation.trackers.size(); ++t) {
    std::snprintf(line, sizeof line, "  %-10s T_rel %.4f +- %.4f\n",
                  st.best_problem.trackers[t].tracker.name.c_str(),
                  st.validation.trackers[t].t_rel.mean, st.validation.trackers[t].t_rel.se);
    o << line;
  }
  o << "\nsearch: " << st.search.method << "\n  " << st.search.evaluations << " evaluations in "
    << std::fixed;
  o.precision(1);
  o << st.wall_s << " s, last NLopt result " << st.search.result_code
    << (st.search.interrupted ? ", INTERRUPTED" : "") << "\n";
  if (!st.constraint_names.empty()) {
    o << "constraints at the best placement (<= 0 holds; deg):\n";
    for (std::size_t i = 0; i < st.constraint_names.size(); ++i) {
      std::snprintf(line, sizeof line, "  %-34s %9.3f\n", st.constraint_names[i].c_str(),
                    st.constraint_values_deg[i]);
      o << line;
    }
  }
  for (const std::string& w : st.warnings) o << "warning: " << w << "\n";
  return o.str();
}

void write_history_csv(std::ostream& out, const StudyResult& st) {
  out << "evaluation,run";
  for (const std::string& name : st.variable_names) out << "," << name;
  out << ",objective,feasible,max_violation_deg,best_feasible_objective\n";
  char buffer[64];
  for (std::size_t i = 0; i < st.search.history.size(); ++i) {
    const EvaluationRecord& e = st.search.history[i];
    out << i + 1 << "," << e.run;
    for (double v : e.x) {
      std::snprintf(buffer, sizeof buffer, ",%.10g", v);
      out << buffer;
    }
    std::snprintf(buffer, sizeof buffer, ",%.10g,%d,%.6g", e.objective,
                  e.max_violation <= 0 ? 1 : 0, e.max_violation);
    out << buffer;
    const double best = st.search.best_so_far[i];
    if (std::isnan(best))
      out << ",";
    else {
      std::snprintf(buffer, sizeof buffer, ",%.10g", best);
      out << buffer;
    }
    out << "\n";
  }
}

}  // namespace stplace
