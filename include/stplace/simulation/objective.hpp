#pragma once
// What a placement is asked for (docs/model.md section 10): the objective's terms, each a
// weighted measure of an Evaluation, and the requirements on measures the search keeps as
// constraints. The problem file names them (`objective`, `constraints`); the evaluations
// (metrics.hpp) measure them.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stplace/model/sensors/device.hpp"

namespace stplace {

struct Evaluation;  // metrics.hpp

/// One objective term: weight * measure.
struct ObjectiveTerm {
  enum class Kind { mean_t_rel, min_t_rel, at_least, longest_outage, accuracy_met, device };
  Kind kind = Kind::mean_t_rel;
  int m = 0;  ///< for at_least and longest_outage, 1..n
  double weight = 1;
  /// Kind::device: a device's measure (docs/model.md 17), "<device name>.<field>".
  std::size_t device = 0;  ///< index into Problem::devices and Evaluation::devices
  DeviceField field = DeviceField::sun_free;
  std::string device_name;

  /// The key of the problem file: "mean_t_rel", "at_least_2", "accuracy_met", "RAD1.sun_free"...
  std::string key() const;
  /// The term a key names (key()'s inverse; m of at most three digits), or nothing when
  /// the key names no term. m is not checked against a number of trackers here.
  static std::optional<ObjectiveTerm> parse(std::string_view key, double weight = 1);
};

/// A requirement on a measured quantity, kept by the search as a constraint
/// (`constraints.max_outage_s`, `min_t_rel`, `min_at_least`, `min_accuracy_met`,
/// `device_min`, `device_max`): the longest outage for m in seconds at most `bound`, a
/// fraction (T_rel of every tracker, A_m, accuracy_met) at least `bound`, or a device's
/// field at least or at most `bound`.
struct Requirement {
  ObjectiveTerm term;    ///< which measure (its weight is not used)
  double bound = 0;      ///< s for an outage or a gap, the field's own units otherwise
  bool maximum = false;  ///< a device field's upper bound (constraints.device_max)

  bool at_most() const {
    return term.kind == ObjectiveTerm::Kind::longest_outage ||
           (term.kind == ObjectiveTerm::Kind::device && maximum);
  }
  /// Whether the measure is in seconds (an outage, a relay's gap).
  bool in_seconds() const {
    return term.kind == ObjectiveTerm::Kind::longest_outage ||
           (term.kind == ObjectiveTerm::Kind::device && term.field == DeviceField::longest_gap_s);
  }
  /// The problem-file key path: "constraints.max_outage_s.2", "constraints.min_t_rel",
  /// "constraints.device_min.RAD1.sun_free", ...
  std::string key() const;
  /// The measure in the bound's units: the longest outage over every replication in s,
  /// or the replication-mean fraction.
  double value(const Evaluation& evaluation) const;
  /// How far the evaluation misses it, in the bound's units: <= 0 when met.
  double shortfall(const Evaluation& evaluation) const;
  /// "constraints.max_outage_s.2: longest outage 134 s, at most 60 s (short by 74 s)".
  std::string describe(const Evaluation& evaluation) const;
  /// The shortfall scaled for the search, about as steep as the geometric constraints'
  /// degrees: fractions in percentage points, outages in steps of the evaluation.
  double search_margin(const Evaluation& evaluation) const;
};

/// Sum of weight * term over `terms` (docs/model.md section 10); the longest-outage
/// term is the longest outage divided by the window K step_s; a device's term is its
/// field's value as reported (longest_gap_s in s).
double objective_value(const Evaluation& evaluation, const std::vector<ObjectiveTerm>& terms);
/// One term's measure, before its weight (a fraction of the window for longest_outage).
double objective_term_value(const Evaluation& evaluation, const ObjectiveTerm& term);

}  // namespace stplace
