#include "stplace/search/placement.hpp"

#include <algorithm>
#include <cmath>

#include "stplace/core/error.hpp"
#include "stplace/model/rng.hpp"

namespace stplace {

namespace {
// What process 0 of a team announces before an evaluation (PlacementProblem::serve): the
// kind, then the number of placements and their decision vectors.
constexpr double kRelease = 0, kObjective = 1, kCounts = 2, kBreakdown = 3;
}  // namespace

PlacementProblem::PlacementProblem(const Problem& problem, const ExecutionContext& run)
    : problem_(problem), team_(run.team && run.team->size() > 1 ? run.team : nullptr) {
  for (std::size_t t = 0; t < problem_.trackers.size(); ++t)
    if (!problem_.trackers[t].fixed) free_.push_back(t);
  for (std::size_t d = 0; d < problem_.devices.size(); ++d)
    if (!problem_.devices[d].fixed) free_devices_.push_back(d);
  if (free_.empty() && free_devices_.empty())
    throw InputError("trackers", problem_.devices.empty()
                                     ? "every tracker is fixed: there is nothing to optimise"
                                     : "every tracker and every device is fixed: there is "
                                       "nothing to optimise");
  // x: each free tracker's az, el, then each free device's, in file order.
  const auto add_variables = [&](const std::optional<Region>& region, const std::string& name) {
    if (region) {
      const auto box = region->bounds_deg();
      lower_.insert(lower_.end(), {box[0], box[2]});
      upper_.insert(upper_.end(), {box[1], box[3]});
      constraint_names_.push_back(name + " region");
    } else {
      lower_.insert(lower_.end(), {-180.0, -90.0});
      upper_.insert(upper_.end(), {180.0, 90.0});
    }
  };
  for (std::size_t t : free_)
    add_variables(problem_.trackers[t].region, problem_.trackers[t].tracker.name);
  for (std::size_t d : free_devices_)
    add_variables(problem_.devices[d].region, problem_.devices[d].device.name);
  for (std::size_t t : free_)
    if (problem_.trackers[t].structure_view)
      constraint_names_.push_back(problem_.trackers[t].tracker.name + " structure");
  const auto& sep = problem_.constraints;
  const std::size_t n = problem_.trackers.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (problem_.trackers[i].fixed && problem_.trackers[j].fixed) continue;
      const std::string pair =
          problem_.trackers[i].tracker.name + "-" + problem_.trackers[j].tracker.name;
      if (sep.min_separation_rad > 0) constraint_names_.push_back(pair + " min separation");
      if (sep.max_separation_rad) constraint_names_.push_back(pair + " max separation");
    }
  for (std::size_t d = 0; d < problem_.devices.size(); ++d)
    for (std::size_t t = 0; t < n; ++t)
      if (device_tracker_pair_constrained(d, t))
        constraint_names_.push_back(problem_.devices[d].device.name + "-" +
                                    problem_.trackers[t].tracker.name + " min separation");
  flown_ = problem_.tracker_list();
  devices_ = problem_.device_list();
  counted_terms_ = problem_.objective;
  for (const Requirement& q : problem_.requirements) {
    ObjectiveTerm term = q.term;
    term.weight = 0;
    counted_terms_.push_back(std::move(term));
  }
  ExecutionContext cache_run = run;
  cache_run.team = team_;
  cache_ = std::make_unique<HistoryCache>(problem_.flight, cache_run);
}

void PlacementProblem::announce(double kind, std::span<const std::vector<double>> xs) const {
  if (!team_) return;
  std::vector<double> message{kind, static_cast<double>(xs.size())};
  for (const std::vector<double>& x : xs) message.insert(message.end(), x.begin(), x.end());
  team_->broadcast(message);
}

void PlacementProblem::serve() const {
  if (!team_ || team_->root()) return;
  for (;;) {
    const std::vector<double> message = team_->broadcast({});
    if (message.size() < 2 || message[0] == kRelease) return;
    const auto n = static_cast<std::size_t>(message[1]);
    const std::size_t d = dimension();
    if (message.size() != 2 + n * d)
      throw std::logic_error("PlacementProblem::serve: a malformed announcement");
    std::vector<std::vector<double>> xs;
    for (std::size_t i = 0; i < n; ++i)
      xs.emplace_back(message.begin() + static_cast<std::ptrdiff_t>(2 + i * d),
                      message.begin() + static_cast<std::ptrdiff_t>(2 + (i + 1) * d));
    const Placements p = placements_at(xs);
    if (message[0] == kObjective)
      cache_->objective_evaluations(p.trackers, counted_terms_, p.devices);
    else
      cache_->evaluate(p.trackers.at(0), counted_terms_, message[0] == kBreakdown, p.devices.at(0));
  }
}

void PlacementProblem::release() const {
  if (team_ && team_->root()) team_->broadcast({kRelease, 0});
}

std::size_t PlacementProblem::cached_replications() const {
  return cache_->cached_replications();
}

std::vector<Tracker> PlacementProblem::trackers_at(std::span<const double> x,
                                                   bool with_structure) const {
  std::vector<Tracker> trackers = flown_;  // the fixed ones' obstruction is already known
  for (std::size_t k = 0; k < free_.size(); ++k) {
    Tracker& t = trackers[free_[k]];
    t.boresight_B = boresight_from_az_el(x[2 * k] * kDeg, x[2 * k + 1] * kDeg);
    if (!with_structure) continue;
    const std::optional<double> margin =
        problem_.trackers[free_[k]].structure_margin_rad(t.boresight_B);
    t.obstructed = margin && *margin < 0.0;
    t.part_blocked = problem_.trackers[free_[k]].part_blocked(t.boresight_B);  // docs/model.md 20
  }
  return trackers;
}

bool PlacementProblem::device_tracker_pair_constrained(std::size_t d, std::size_t t) const {
  const DeviceEntry& e = problem_.devices[d];
  return e.min_tracker_separation_rad > 0 && !(e.fixed && problem_.trackers[t].fixed);
}

std::vector<Device> PlacementProblem::devices_at(std::span<const double> x) const {
  std::vector<Device> devices = devices_;
  const std::size_t at = 2 * free_.size();
  for (std::size_t k = 0; k < free_devices_.size(); ++k)
    devices[free_devices_[k]].axis_B =
        boresight_from_az_el(x[at + 2 * k] * kDeg, x[at + 2 * k + 1] * kDeg);
  return devices;
}

std::vector<double> PlacementProblem::constraints(std::span<const double> x) const {
  std::vector<double> c;
  c.reserve(constraint_count());
  for (std::size_t k = 0; k < free_.size(); ++k) {
    const TrackerEntry& e = problem_.trackers[free_[k]];
    if (e.region) c.push_back(e.region->signed_distance_deg(x[2 * k], x[2 * k + 1]));
  }
  for (std::size_t k = 0; k < free_devices_.size(); ++k) {
    const DeviceEntry& e = problem_.devices[free_devices_[k]];
    const std::size_t i = 2 * (free_.size() + k);
    if (e.region) c.push_back(e.region->signed_distance_deg(x[i], x[i + 1]));
  }
  // The structure: clearance - distance, continuous in the angles (docs/model.md 16).
  for (std::size_t k = 0; k < free_.size(); ++k) {
    const TrackerEntry& e = problem_.trackers[free_[k]];
    if (const auto margin =
            e.structure_margin_rad(boresight_from_az_el(x[2 * k] * kDeg, x[2 * k + 1] * kDeg)))
      c.push_back(-*margin / kDeg);
  }
  const std::vector<Tracker> trackers = trackers_at(x, false);
  const auto& sep = problem_.constraints;
  for (std::size_t i = 0; i < trackers.size(); ++i)
    for (std::size_t j = i + 1; j < trackers.size(); ++j) {
      if (problem_.trackers[i].fixed && problem_.trackers[j].fixed) continue;
      const double angle_deg =
          angle_between(trackers[i].boresight_B, trackers[j].boresight_B) / kDeg;
      if (sep.min_separation_rad > 0) c.push_back(sep.min_separation_rad / kDeg - angle_deg);
      if (sep.max_separation_rad) c.push_back(angle_deg - *sep.max_separation_rad / kDeg);
    }
  const std::vector<Device> devices = devices_at(x);
  for (std::size_t d = 0; d < devices.size(); ++d)
    for (std::size_t t = 0; t < trackers.size(); ++t)
      if (device_tracker_pair_constrained(d, t))
        c.push_back(problem_.devices[d].min_tracker_separation_rad / kDeg -
                    angle_between(devices[d].axis_B, trackers[t].boresight_B) / kDeg);
  return c;
}

double PlacementProblem::objective(std::span<const double> x) const {
  if (team_) {
    const std::vector<double> one(x.begin(), x.end());
    return objective_evaluations({&one, 1}).front().objective;
  }
  return cache_->objective(trackers_at(x), counted_terms_, devices_at(x));
}

// Every evaluation of the objective and the requirements' measures goes through here (or
// through objective() alone, the same numbers): one pass over the histories for all xs.
std::vector<Evaluation> PlacementProblem::objective_evaluations(
    std::span<const std::vector<double>> xs) const {
  announce(kObjective, xs);
  const Placements p = placements_at(xs);
  return cache_->objective_evaluations(p.trackers, counted_terms_, p.devices);
}

PlacementProblem::Placements PlacementProblem::placements_at(
    std::span<const std::vector<double>> xs) const {
  Placements p;
  for (const auto& x : xs) {
    p.trackers.push_back(trackers_at(x));
    p.devices.push_back(devices_at(x));
  }
  return p;
}

std::vector<double> PlacementProblem::objectives(std::span<const std::vector<double>> xs) const {
  std::vector<double> out;
  for (const Evaluation& ev : objective_evaluations(xs)) out.push_back(ev.objective);
  return out;
}

std::vector<Measurement> PlacementProblem::measures(std::span<const std::vector<double>> xs) const {
  if (problem_.requirements.empty()) {
    std::vector<Measurement> out;
    for (double f : objectives(xs)) out.push_back({f, {}});
    return out;
  }
  std::vector<Measurement> out;
  for (const Evaluation& ev : objective_evaluations(xs)) {
    Measurement m{ev.objective, {}};
    for (const Requirement& q : problem_.requirements)
      m.requirements.push_back(q.search_margin(ev));
    out.push_back(std::move(m));
  }
  return out;
}

Evaluation PlacementProblem::evaluate(std::span<const double> x, bool breakdown) const {
  const std::vector<double> one(x.begin(), x.end());
  announce(breakdown ? kBreakdown : kCounts, {&one, 1});
  return cache_->evaluate(trackers_at(x), counted_terms_, breakdown, devices_at(x));
}

std::vector<double> PlacementProblem::initial_x() const {
  std::vector<Vec3> axes;
  for (std::size_t t : free_) axes.push_back(problem_.trackers[t].tracker.boresight_B);
  for (std::size_t d : free_devices_) axes.push_back(problem_.devices[d].device.axis_B);
  std::vector<double> x;
  for (const Vec3& axis : axes) {
    double az, el;
    az_el_from_boresight(axis, az, el);
    az /= kDeg;
    el /= kDeg;
    // Bring the azimuth into the bounds when the region is written beyond +-180 deg.
    const std::size_t k = x.size();
    for (double shift : {0.0, 360.0, -360.0})
      if (az + shift >= lower_[k] && az + shift <= upper_[k]) {
        az += shift;
        break;
      }
    x.push_back(az);
    x.push_back(el);
  }
  return x;
}

std::vector<double> PlacementProblem::sample(std::uint64_t seed, std::uint64_t stream) const {
  RandomStream random(seed ^ 0x5bd1e9955bd1e995ULL, stream);
  std::vector<const std::optional<Region>*> regions;
  for (std::size_t t : free_) regions.push_back(&problem_.trackers[t].region);
  for (std::size_t d : free_devices_) regions.push_back(&problem_.devices[d].region);
  std::vector<double> x;
  for (const std::optional<Region>* region : regions) {
    const double u1 = random.uniform(), u2 = random.uniform(), u3 = random.uniform();
    if (*region) {
      const AzElPoint p = (*region)->sample(u1, u2, u3);
      x.push_back(p[0]);
      x.push_back(p[1]);
    } else {  // uniform on the sphere: el = asin(2u - 1)
      x.push_back(-180.0 + 360.0 * u1);
      x.push_back(std::asin(2.0 * u2 - 1.0) / kDeg);
    }
  }
  return x;
}

std::vector<std::string> PlacementProblem::variable_names() const {
  std::vector<std::string> names;
  for (std::size_t t : free_) {
    names.push_back(problem_.trackers[t].tracker.name + "_az_deg");
    names.push_back(problem_.trackers[t].tracker.name + "_el_deg");
  }
  for (std::size_t d : free_devices_) {
    names.push_back(problem_.devices[d].device.name + "_az_deg");
    names.push_back(problem_.devices[d].device.name + "_el_deg");
  }
  return names;
}

double max_violation(std::span<const double> constraints) {
  double worst = -std::numeric_limits<double>::infinity();
  for (double c : constraints) worst = std::max(worst, c);
  return constraints.empty() ? 0.0 : worst;
}

}  // namespace stplace
