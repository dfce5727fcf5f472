// What the problem asks of a placement (docs/problem-files.md): `accuracy`, `constraints` (the
// separations and the requirements) and `objective`, read, written back and warned about.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "problem/devices.hpp"
#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

namespace {

// {"<m>": bound, ...}: a requirement for each m in 1..n (the object's keys are m).
void read_requirements_by_m(const ObjectReader& r, const std::string& key, ObjectiveTerm::Kind kind,
                            const Range& range, const char* example, Problem& p) {
  const json* value = r.find(key);
  if (!value) return;
  const std::string path = r.path_of(key);
  const int n = static_cast<int>(p.trackers.size());
  if (!value->is_object())  // {} is allowed: no requirement (a sweep may empty it)
    throw InputError(path, std::string("expected an object from the number of trackers m to its "
                                       "bound, such as ") +
                               example + ", got " + show(*value));
  for (const auto& item : value->items()) {
    const std::string at = join_path(path, item.key());
    int m = 0;
    for (char c : item.key()) m = (c >= '0' && c <= '9' && m < 1000) ? 10 * m + (c - '0') : -1;
    if (item.key().empty() || item.key()[0] == '0' || m < 1 || m > n)
      throw InputError(at, "the key is m, the number of trackers, from 1 to " + std::to_string(n) +
                               ", such as " + example);
    Requirement q;
    q.term = ObjectiveTerm{kind, m, 0.0};
    q.bound = as_number(item.value(), at, range);
    p.requirements.push_back(std::move(q));
  }
}

}  // namespace

// The attitude-knowledge requirement (docs/model.md 15): a number (the worst direction) or
// [x, y, z] (about each body axis), arcsec, against sigma_multiple times 1 sigma.
void read_accuracy(const json* value, Problem& p) {
  p.flight.accuracy.reset();
  if (!value) return;
  const ObjectReader r(*value, "accuracy", {"requirement_arcsec", "sigma_multiple", "comment"});
  AccuracyRequirement a;
  const json& req = r.require("requirement_arcsec");
  const std::string path = r.path_of("requirement_arcsec");
  if (req.is_array()) {
    if (req.size() != 3)
      throw InputError(path,
                       "expected a number (the worst direction) or [x, y, z] (about each "
                       "body axis), arcsec, got " +
                           show(req));
    const Range positive = Range::above(0, "arcsec");
    a.per_axis_rad = Vec3{as_number(req[0], join_path(path, 0), positive) * kArcsec,
                          as_number(req[1], join_path(path, 1), positive) * kArcsec,
                          as_number(req[2], join_path(path, 2), positive) * kArcsec};
  } else {
    a.worst_rad = as_number(req, path, Range::above(0, "arcsec")) * kArcsec;
  }
  a.sigma_multiple = r.number("sigma_multiple", 3, Range::above(0, ""));
  if (p.trackers.size() > kMaxAccuracyTrackers)
    throw InputError("accuracy", "at most " + std::to_string(kMaxAccuracyTrackers) +
                                     " trackers (the measures count the steps in each of the "
                                     "2^T sets of delivering trackers), got " +
                                     std::to_string(p.trackers.size()));
  for (std::size_t i = 0; i < p.trackers.size(); ++i)
    if (!p.trackers[i].tracker.noise)
      throw InputError(join_path(join_path("trackers", i), "noise_cross_arcsec"),
                       "missing: accuracy needs every tracker's noise (noise_cross_arcsec and "
                       "noise_roll_arcsec, 1 sigma)");
  p.flight.accuracy = a;
}

void read_constraints(const json* value, Problem& p) {
  if (!value) return;
  const ObjectReader r(
      *value, "constraints",
      {"min_separation_deg", "max_separation_deg", "max_outage_s", "min_t_rel", "min_at_least",
       "min_accuracy_met", "min_device_tracker_separation_deg", "device_min", "device_max"});
  p.constraints.min_separation_rad =
      r.number("min_separation_deg", 0, Range::closed(0, 180, "deg")) * kDeg;
  if (const auto mx = r.optional_number("max_separation_deg", Range::closed(0, 180, "deg"))) {
    if (*mx * kDeg < p.constraints.min_separation_rad)
      throw InputError(r.path_of("max_separation_deg"),
                       "must not be below min_separation_deg, got " + show(json(*mx)));
    p.constraints.max_separation_rad = *mx * kDeg;
  }
  // The requirements, in file order of kinds: outages, T_rel, A_m, accuracy.
  read_requirements_by_m(r, "max_outage_s", ObjectiveTerm::Kind::longest_outage,
                         Range::at_least(0, "s"), "{\"2\": 60}", p);
  if (const auto t = r.optional_number("min_t_rel", Range::closed(0, 1, "")))
    p.requirements.push_back({{ObjectiveTerm::Kind::min_t_rel, 0, 0.0}, *t});
  read_requirements_by_m(r, "min_at_least", ObjectiveTerm::Kind::at_least, Range::closed(0, 1, ""),
                         "{\"2\": 0.99}", p);
  if (const auto a = r.optional_number("min_accuracy_met", Range::closed(0, 1, ""))) {
    if (!p.flight.accuracy)
      throw InputError(r.path_of("min_accuracy_met"),
                       "needs an accuracy section (accuracy.requirement_arcsec) and every "
                       "tracker's noise");
    p.requirements.push_back({{ObjectiveTerm::Kind::accuracy_met, 0, 0.0}, *a});
  }
  // The devices (docs/model.md 17): requirements on their fields, and the least angle
  // between each device's axis and every boresight (a device's own key wins).
  read_device_requirements(r, p);
  if (const auto sep =
          r.optional_number("min_device_tracker_separation_deg", Range::closed(0, 180, "deg"))) {
    if (p.devices.empty())
      throw InputError(r.path_of("min_device_tracker_separation_deg"),
                       "the problem has no devices (the devices list)");
    for (DeviceEntry& e : p.devices)  // a panel on a part turns: no separation to keep
      if (!e.separation_given && e.part_name.empty()) e.min_tracker_separation_rad = *sep * kDeg;
  }
}

void read_objective(const json* value, Problem& p) {
  const int n = static_cast<int>(p.trackers.size());
  if (!value) {
    p.objective = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0}};
    return;
  }
  if (!value->is_object() || value->empty())
    throw InputError(
        "objective",
        "expected an object of weights such as {\"mean_t_rel\": 1}, got " + show(*value));
  std::vector<std::string> known = {"mean_t_rel", "min_t_rel", "accuracy_met"};
  for (int m = 1; m <= n; ++m) {
    known.push_back("at_least_" + std::to_string(m));
    known.push_back("longest_outage_" + std::to_string(m));
  }
  for (const auto& item : value->items()) {
    const std::string path = join_path("objective", item.key());
    const double weight = as_number(item.value(), path, Range::any());
    std::optional<ObjectiveTerm> term = read_device_term(item.key(), weight, p, path);
    if (!term) term = ObjectiveTerm::parse(item.key(), weight);
    if (!term) {
      const std::string near = closest_key(item.key(), known);
      throw InputError(path, "unknown objective term" +
                                 (near.empty() ? std::string("; expected mean_t_rel, min_t_rel, "
                                                             "at_least_<m>, longest_outage_<m>, "
                                                             "accuracy_met or <device>.<field>")
                                               : "; did you mean " + near + "?"));
    }
    if (term->kind == ObjectiveTerm::Kind::accuracy_met && !p.flight.accuracy)
      throw InputError(path,
                       "needs an accuracy section (accuracy.requirement_arcsec) and every "
                       "tracker's noise");
    if ((term->kind == ObjectiveTerm::Kind::at_least ||
         term->kind == ObjectiveTerm::Kind::longest_outage) &&
        (term->m < 1 || term->m > n))
      throw InputError(
          path, "m must be between 1 and the number of trackers (" + std::to_string(n) + ")");
    p.objective.push_back(*term);
  }
}

void write_goals(const Problem& p, json& j) {
  if (const auto& req = p.flight.accuracy) {
    j["accuracy"] = {{"sigma_multiple", req->sigma_multiple}};
    if (req->worst_rad)
      j["accuracy"]["requirement_arcsec"] = *req->worst_rad / kArcsec;
    else
      j["accuracy"]["requirement_arcsec"] = {req->per_axis_rad->x / kArcsec,
                                             req->per_axis_rad->y / kArcsec,
                                             req->per_axis_rad->z / kArcsec};
  }
  j["constraints"] = {{"min_separation_deg", p.constraints.min_separation_rad / kDeg}};
  if (p.constraints.max_separation_rad)
    j["constraints"]["max_separation_deg"] = *p.constraints.max_separation_rad / kDeg;
  for (const Requirement& q : p.requirements) {
    json& c = j["constraints"];
    switch (q.term.kind) {
      case ObjectiveTerm::Kind::longest_outage:
        c["max_outage_s"][std::to_string(q.term.m)] = q.bound;
        break;
      case ObjectiveTerm::Kind::at_least:
        c["min_at_least"][std::to_string(q.term.m)] = q.bound;
        break;
      case ObjectiveTerm::Kind::min_t_rel:
        c["min_t_rel"] = q.bound;
        break;
      case ObjectiveTerm::Kind::accuracy_met:
        c["min_accuracy_met"] = q.bound;
        break;
      case ObjectiveTerm::Kind::device:
        c[q.maximum ? "device_max" : "device_min"][q.term.key()] = q.bound;
        break;
      case ObjectiveTerm::Kind::mean_t_rel:
        break;
    }
  }
  j["objective"] = json::object();
  for (const ObjectiveTerm& term : p.objective) j["objective"][term.key()] = term.weight;
}

void warn_goals(const Problem& p, std::vector<std::string>& w) {
  const FlightSetup& f = p.flight;
  for (const Requirement& q : p.requirements)
    if (q.at_most() && q.in_seconds() && q.bound > 0 && q.bound < f.step_s)
      w.push_back(q.key() + ": " + warning_number(q.bound) + " s is shorter than one step (" +
                  warning_number(f.step_s) +
                  " s): outages last whole steps, so only none at all meets it");
  for (const ObjectiveTerm& term : p.objective) {
    const std::string at = "objective." + term.key();
    // Less is better for an outage, a relay's gap and a radiator's view of the Earth.
    const bool device = term.kind == ObjectiveTerm::Kind::device;
    const bool outage = term.kind == ObjectiveTerm::Kind::longest_outage ||
                        (device && (term.field == DeviceField::longest_gap_s ||
                                    term.field == DeviceField::earth_view_factor));
    if (outage && term.weight > 0)
      w.push_back(at + (device && term.field == DeviceField::earth_view_factor
                            ? ": a positive weight rewards a radiator that sees more of the "
                              "warm Earth; give it a negative weight to penalise that"
                            : ": a positive weight rewards longer outages; give it a negative "
                              "weight to penalise them"));
    if (!outage && term.weight < 0)
      w.push_back(at +
                  ": a negative weight rewards less of it; give it a positive weight to "
                  "ask for more");
  }
}

}  // namespace stplace
