#include "stplace/search/study.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"
#include "stplace/problem/files.hpp"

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

std::vector<std::string> evaluation_warnings(const Problem& p, const Evaluation& ev) {
  std::vector<std::string> out;
  std::string blind;
  int delivering = 0;
  bool all_fixed = true;  // then no placement of the free ones helps
  for (std::size_t t = 0; t < ev.trackers.size(); ++t) {
    if (ev.trackers[t].t_rel.mean > 0) {
      ++delivering;
    } else {
      blind += (blind.empty() ? "" : ", ") + p.trackers.at(t).tracker.name;
      all_fixed = all_fixed && p.trackers.at(t).fixed;
    }
  }
  auto check = [&](const std::string& key, int m) {
    if (m > delivering)
      out.push_back(key + ": " + std::to_string(delivering) + " of the " +
                    std::to_string(ev.trackers.size()) + " trackers deliver at all (" + blind +
                    (blind.find(',') == std::string::npos ? " never does" : " never do") +
                    (all_fixed ? ", fixed" : " where it points") + "), so A_" + std::to_string(m) +
                    " is 0" + (all_fixed ? " wherever the free ones point" : ""));
  };
  for (const ObjectiveTerm& term : p.objective)
    if (term.kind == ObjectiveTerm::Kind::at_least) check("objective." + term.key(), term.m);
  for (const Requirement& q : p.requirements)
    if (q.term.kind == ObjectiveTerm::Kind::at_least) check(q.key(), q.term.m);
  return out;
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
std::size_t PlacementBlackBox::requirement_count() const {
  return p_.requirement_count();
}
double PlacementBlackBox::objective(std::span<const double> x) {
  return measure(x).objective;
}
std::vector<double> PlacementBlackBox::objectives(std::span<const std::vector<double>> xs) {
  std::vector<double> out;
  for (const Measurement& m : measures(xs)) out.push_back(m.objective);
  return out;
}
Measurement PlacementBlackBox::measure(std::span<const double> x) {
  const std::vector<double> one(x.begin(), x.end());
  return measures({&one, 1}).front();  // one way through the journal
}
std::vector<Measurement> PlacementBlackBox::measures(std::span<const std::vector<double>> xs) {
  // What the journal still replays comes from it (in order, as measure() would take
  // it); the rest is evaluated in one pass and journalled in order.
  std::vector<Measurement> out(xs.size());
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    std::optional<Measurement> replayed = journal_ ? journal_->replay(xs[i]) : std::nullopt;
    if (replayed && replayed->requirements.size() != p_.requirement_count())
      throw InputError("--resume", "the journal holds " +
                                       std::to_string(replayed->requirements.size()) +
                                       " requirement margins at evaluation " +
                                       std::to_string(journal_->replayed()) + ", the problem has " +
                                       std::to_string(p_.requirement_count()));
    if (replayed)
      out[i] = std::move(*replayed);
    else
      missing.push_back(i);
  }
  std::vector<std::vector<double>> to_evaluate;
  for (std::size_t i : missing) to_evaluate.push_back(xs[i]);
  std::vector<Measurement> values =
      to_evaluate.empty() ? std::vector<Measurement>{} : p_.measures(to_evaluate);
  for (std::size_t j = 0; j < missing.size(); ++j) {
    if (journal_) journal_->append(xs[missing[j]], values[j]);
    out[missing[j]] = std::move(values[j]);
  }
  return out;
}

std::vector<double> PlacementBlackBox::random_point(std::uint64_t seed, std::uint64_t k) const {
  return p_.sample(seed, k);
}

namespace {

// The search itself, its errors named by the key that caused them.
SearchResult run_search(const PlacementProblem& placement, const Problem& problem,
                        const ExecutionContext& run, const ProgressFunction& progress,
                        EvaluationJournal* journal) {
  PlacementBlackBox box(placement, journal);
  SearchResult result;
  try {
    result = maximise(box, problem.optimizer, run.stop, progress);
  } catch (const std::invalid_argument& e) {
    throw InputError("optimizer.algorithm", e.what());
  } catch (const InputError&) {
    throw;  // it names its own key (--resume, ...): not the constraints'
  } catch (const std::runtime_error& e) {
    if (!box.constraint_count()) throw;
    throw InputError("constraints", e.what());
  }
  if (!result.found_feasible)
    throw std::runtime_error("the search ended before it evaluated any feasible placement");
  return result;
}

// What the study's result says the user should know: a validation far from the in-sample
// objective (the search fitted its streams' noise), requirements missed, terms the problem
// cannot ask for, an interrupted search.
void add_study_warnings(const Problem& problem, StudyResult& out) {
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
  // Requirements: the search may have found none that meets them all, and one met on the
  // search's random streams may be missed on fresh ones (it sits on the bound).
  for (const Requirement& q : problem.requirements) {
    if (q.shortfall(out.best) > 0)
      out.warnings.push_back(
          "no evaluated placement meets every requirement; this one is the "
          "closest: " +
          q.describe(out.best));
    else if (q.shortfall(out.validation) > 0)
      out.warnings.push_back("met on the search's random streams but missed on fresh ones: " +
                             q.describe(out.validation) +
                             "; the placement sits on the bound: raise simulation.replications "
                             "or ask for a margin");
  }
  for (std::string& w : evaluation_warnings(problem, out.best))
    out.warnings.push_back(std::move(w));
  if (out.search.interrupted)
    out.warnings.push_back("interrupted: the best placement found so far");
}

}  // namespace

StudyResult optimize_placement(const Problem& problem, const ExecutionContext& run,
                               const ProgressFunction& progress, EvaluationJournal* journal) {
  const auto start = std::chrono::steady_clock::now();
  ExecutionContext alone = run;  // a team of one is no team
  if (alone.team && alone.team->size() == 1) alone.team = nullptr;
  ReplicationTeam* team = alone.team;
  const PlacementProblem placement(problem, alone);
  SimulationSetup fresh = problem.flight;
  const std::uint64_t validation_seed = mix(problem.flight.seed ^ mix(problem.optimizer.seed));
  fresh.seed = validation_seed;
  if (team && !team->root()) {
    // Take part in process 0's evaluations, then in the validation of the placement it
    // found (it sends none when it failed).
    placement.serve();
    const std::vector<double> x = team->broadcast({});
    if (x.size() == placement.dimension())
      evaluate_placement(fresh, placement.trackers_at(x), problem.objective, alone,
                         placement.devices_at(x));
    return {};
  }
  // Process 0 of a team: whatever ends the search (an error too) lets the others go.
  struct Release {
    const PlacementProblem& placement;
    ReplicationTeam* team;
    bool done = false;
    void operator()(const std::vector<double>& x) {
      if (!team || done) return;
      done = true;
      placement.release();
      team->broadcast(x);
    }
    ~Release() { (*this)({}); }
  } release{placement, team};
  StudyResult out;
  out.search = run_search(placement, problem, run, progress, journal);
  const std::vector<double>& x = out.search.best_x;
  out.best_problem = problem;
  const std::vector<Tracker> trackers = placement.trackers_at(x);
  for (std::size_t t = 0; t < trackers.size(); ++t)
    out.best_problem.trackers[t].tracker = trackers[t];
  const std::vector<Device> devices = placement.devices_at(x);
  for (std::size_t d = 0; d < devices.size(); ++d) out.best_problem.devices[d].device = devices[d];
  out.best = placement.evaluate(x, true);
  out.constraint_names = placement.constraint_names();
  out.constraint_values_deg = placement.constraints(x);
  out.variable_names = placement.variable_names();
  if (max_violation(out.constraint_values_deg) > 0)
    throw std::logic_error("internal error: the best placement violates a constraint");

  out.validation_seed = validation_seed;
  release(x);
  out.validation = evaluate_placement(fresh, trackers, problem.objective, alone, devices);
  add_study_warnings(problem, out);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace stplace
