#pragma once
// What the requirements (constraints.min_t_rel, min_at_least, max_outage_s, device_min, ...)
// allow and what they cost (docs/search.md, "Requirements: bounds and costs").
// Before the search, each is bounded on its own: the best its measure can reach with every
// head and device it depends on at its own best direction in its region, read off a grid.
// A requirement beyond that bound cannot be met by any placement (up to the grid's
// resolution), so the search is told so up front instead of trading it silently against the
// others. After the search, each kept requirement's cost: the objective the same search
// reaches with it relaxed, less the objective with it.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "stplace/problem/problem.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/execution.hpp"
#include "stplace/simulation/metrics.hpp"

namespace stplace {

/// A head's or device's best value of one measure anywhere in its region, on a grid.
struct BestAlone {
  std::string name;  ///< the head or device
  double value = 0;  ///< the measure's units (a fraction, s, contacts per orbit)
  double az_deg = 0, el_deg = 0;
  bool fixed = false;      ///< not searched: its value where it is mounted
  bool in_region = false;  ///< searched over its region (else over the whole sky)
};

/// A requirement bounded on its own before the search.
struct RequirementBound {
  std::size_t index = 0;  ///< into Problem::requirements
  std::string key;        ///< constraints.device_min.RAD1.sun_free, constraints.min_t_rel, ...
  /// The best the requirement's measure can reach: for one device or min_t_rel, the
  /// limiting one's best; for A_m, min(1, sum of the heads' bests / m, sum of the
  /// n - m + 1 smallest bests) (at least m of n see sky only if at least one of any
  /// n - m + 1 does, and on average the heads see sky at least m times as often as A_m).
  double best = 0;
  std::vector<BestAlone> alone;  ///< what the bound is made of, in the problem's order
  double grid_deg = 0;           ///< the finest grid used
  bool reachable = true;
};

/// Bounds the requirements that a grid can bound: a free device's field (`device_min`,
/// `device_max`), every head's T_rel (`min_t_rel`) and A_m (`min_at_least`). Each head or
/// device is mapped once over its region's bounding box (5 deg grid; 10 deg over the whole
/// sky without a region; a fixed one at its own direction), with the structure's
/// obstruction counted as never seeing sky. The longest outage and the knowledge depend on
/// when the heads see sky together, which no single-head map bounds: not bounded.
std::vector<RequirementBound> bound_requirements(const Problem& problem, int threads);
/// "constraints.min_t_rel: cannot be met even alone: the best that ST1's T_rel reaches
/// anywhere in its region is 0.62 at az 10, el 60 deg (a bound from a 5 deg grid), and at
/// least 0.98 is asked".
std::string unreachable_text(const Problem& problem, const RequirementBound& bound);
/// The requirements dropped before the search, each with its bound and how the result
/// stands against it (`validation`: the result's evaluation on fresh streams).
nlohmann::json dropped_requirements_json(const Problem& problem,
                                         const std::vector<RequirementBound>& dropped,
                                         const Evaluation& validation);
std::string dropped_requirements_text(const Problem& problem,
                                      const std::vector<RequirementBound>& dropped,
                                      const Evaluation& validation);
/// The problem less the requirements that `bounds` found unreachable.
Problem without_unreachable(const Problem& problem, const std::vector<RequirementBound>& bounds);

/// A kept requirement's cost to the objective: the search run again, the same settings
/// and seed, with that requirement relaxed (removed).
struct RequirementCost {
  std::size_t index = 0;         ///< into the searched problem's requirements
  double objective_relaxed = 0;  ///< in-sample, the search's own streams
};
/// One search per requirement of `searched` (the problem the study ran on), with that
/// requirement relaxed. As reproducible as the study.
std::vector<RequirementCost> requirement_costs(const Problem& searched,
                                               const ExecutionContext& run);
/// After the search, each requirement of `searched`: its bound, its value at the best
/// placement in-sample, met or missed and by how much, and (with `costs`) what it cost.
nlohmann::json requirement_table_json(const Problem& searched, const StudyResult& study,
                                      const std::vector<RequirementCost>& costs);
std::string requirement_table_text(const Problem& searched, const StudyResult& study,
                                   const std::vector<RequirementCost>& costs);

}  // namespace stplace
