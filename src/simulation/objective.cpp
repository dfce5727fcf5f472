#include "stplace/simulation/objective.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

#include "stplace/simulation/metrics.hpp"

namespace stplace {

std::string ObjectiveTerm::key() const {
  switch (kind) {
    case Kind::mean_t_rel:
      return "mean_t_rel";
    case Kind::min_t_rel:
      return "min_t_rel";
    case Kind::at_least:
      return "at_least_" + std::to_string(m);
    case Kind::longest_outage:
      return "longest_outage_" + std::to_string(m);
    case Kind::accuracy_met:
      return "accuracy_met";
    case Kind::device:
      return device_name + "." + std::string(device_field_name(field));
  }
  return "";
}

std::optional<ObjectiveTerm> ObjectiveTerm::parse(std::string_view key, double weight) {
  if (key == "mean_t_rel") return ObjectiveTerm{Kind::mean_t_rel, 0, weight};
  if (key == "min_t_rel") return ObjectiveTerm{Kind::min_t_rel, 0, weight};
  if (key == "accuracy_met") return ObjectiveTerm{Kind::accuracy_met, 0, weight};
  for (const auto& [prefix, kind] :
       {std::pair{std::string_view("at_least_"), Kind::at_least},
        std::pair{std::string_view("longest_outage_"), Kind::longest_outage}}) {
    if (key.substr(0, prefix.size()) != prefix) continue;
    const std::string_view digits = key.substr(prefix.size());
    if (digits.empty() || digits.size() > 3) return std::nullopt;
    int m = 0;
    for (char c : digits) {
      if (c < '0' || c > '9') return std::nullopt;
      m = m * 10 + (c - '0');
    }
    return ObjectiveTerm{kind, m, weight};
  }
  return std::nullopt;
}

double objective_term_value(const Evaluation& ev, const ObjectiveTerm& term) {
  const double window_s = static_cast<double>(ev.steps) * ev.step_s;
  double value = 0;
  {
    switch (term.kind) {
      case ObjectiveTerm::Kind::mean_t_rel:
        for (const auto& t : ev.trackers) value += t.t_rel.mean;
        value /= static_cast<double>(ev.trackers.size());
        break;
      case ObjectiveTerm::Kind::min_t_rel:
        value = std::numeric_limits<double>::infinity();
        for (const auto& t : ev.trackers) value = std::min(value, t.t_rel.mean);
        break;
      case ObjectiveTerm::Kind::at_least:
        value = ev.at_least.at(static_cast<std::size_t>(term.m - 1)).mean;
        break;
      case ObjectiveTerm::Kind::longest_outage:
        value = ev.outages.at(static_cast<std::size_t>(term.m - 1)).longest_s / window_s;
        break;
      case ObjectiveTerm::Kind::accuracy_met:
        if (!ev.accuracy)
          throw std::logic_error("objective_value: accuracy_met without the accuracy measures");
        value = ev.accuracy->met.mean;
        break;
      case ObjectiveTerm::Kind::device:
        if (term.device >= ev.devices.size())
          throw std::logic_error("objective_value: the term " + term.key() +
                                 " names a device the evaluation did not count");
        value = device_field_value(ev.devices[term.device], term.field);
        break;
    }
  }
  return value;
}

double objective_value(const Evaluation& ev, const std::vector<ObjectiveTerm>& terms) {
  double sum = 0;
  for (const ObjectiveTerm& term : terms) sum += term.weight * objective_term_value(ev, term);
  return sum;
}

std::string Requirement::key() const {
  switch (term.kind) {
    case ObjectiveTerm::Kind::longest_outage:
      return "constraints.max_outage_s." + std::to_string(term.m);
    case ObjectiveTerm::Kind::at_least:
      return "constraints.min_at_least." + std::to_string(term.m);
    case ObjectiveTerm::Kind::min_t_rel:
      return "constraints.min_t_rel";
    case ObjectiveTerm::Kind::accuracy_met:
      return "constraints.min_accuracy_met";
    case ObjectiveTerm::Kind::device:
      return (maximum ? "constraints.device_max." : "constraints.device_min.") + term.key();
    case ObjectiveTerm::Kind::mean_t_rel:
      break;
  }
  throw std::logic_error("Requirement::key: no requirement on " + term.key());
}

double Requirement::value(const Evaluation& ev) const {
  if (term.kind == ObjectiveTerm::Kind::longest_outage)
    return ev.outages.at(static_cast<std::size_t>(term.m - 1)).longest_s;
  return objective_term_value(ev, term);
}

double Requirement::shortfall(const Evaluation& ev) const {
  return at_most() ? value(ev) - bound : bound - value(ev);
}

std::string Requirement::describe(const Evaluation& ev) const {
  auto number = [&](double v) {
    char text[48];
    if (in_seconds())
      std::snprintf(text, sizeof text, "%.0f s", v);
    else
      std::snprintf(text, sizeof text, "%.4f", v);
    return std::string(text);
  };
  const bool outage = term.kind == ObjectiveTerm::Kind::longest_outage;
  const std::string what = outage                                     ? "longest outage "
                           : term.kind == ObjectiveTerm::Kind::device ? term.key() + " "
                                                                      : "";
  std::string out = key() + ": " + what + number(value(ev)) +
                    (at_most() ? ", at most " : ", at least ") + number(bound);
  if (shortfall(ev) > 0)
    out += (at_most() ? " (over by " : " (short by ") + number(shortfall(ev)) + ")";
  return out;
}

double Requirement::search_margin(const Evaluation& ev) const {
  return in_seconds() ? shortfall(ev) / ev.step_s : 100.0 * shortfall(ev);
}

}  // namespace stplace
