// Requirements bounded on their own before the search (docs/search.md).
#include "stplace/app/requirements.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <optional>

#include <nlohmann/json.hpp>

#include "stplace/app/figures.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/skymap.hpp"

namespace stplace {
namespace {

using nlohmann::json;

// The grid a head or device is searched on: its region's bounding box at 5 deg, the whole
// sky at 10 deg without one, its own direction alone when it is fixed.
SkyMapRequest search_grid(const std::optional<Region>& region, bool fixed, Vec3 axis) {
  SkyMapRequest grid;
  if (fixed) {
    double az = 0, el = 0;
    az_el_from_boresight(axis, az, el);
    grid.grid_deg = 1;
    grid.az_min_deg = az / kDeg, grid.az_max_deg = az / kDeg + 1e-6;
    grid.el_min_deg = grid.el_max_deg = el / kDeg;
    return grid;
  }
  grid.grid_deg = 10;
  if (!region) return grid;
  grid.grid_deg = 5;
  const std::array<double, 4> box = region->bounds_deg();
  grid.az_min_deg = box[0], grid.az_max_deg = box[1] + 1e-9;  // az stops below its max
  grid.el_min_deg = box[2], grid.el_max_deg = box[3];
  return grid;
}

// The best of `layer` over the grid's cells inside the region (every cell of a fixed
// one's grid); `lowest` for an upper bound. Nothing when no cell is inside.
template <class Map>
std::optional<BestAlone> best_cell(const Map& map, const std::vector<double>& layer,
                                   const std::optional<Region>& region, bool fixed, bool lowest,
                                   const std::vector<char>& obstructed = {}) {
  std::optional<BestAlone> best;
  for (std::size_t i = 0; i < map.az_deg.size(); ++i)
    for (std::size_t k = 0; k < map.el_deg.size(); ++k) {
      if (!fixed && region && !region->contains(map.az_deg[i], map.el_deg[k])) continue;
      const std::size_t cell = i * map.el_deg.size() + k;
      // The structure in the field: the head never delivers there.
      const double v = cell < obstructed.size() && obstructed[cell] == 1 ? 0.0 : layer[cell];
      if (!std::isfinite(v)) continue;
      if (!best || (lowest ? v < best->value : v > best->value))
        best = BestAlone{"", v, map.az_deg[i], map.el_deg[k], fixed, region.has_value()};
    }
  return best;
}

std::optional<RequirementBound> bound_device(const Problem& p, std::size_t q, int threads) {
  const Requirement& r = p.requirements[q];
  const DeviceEntry& d = p.devices[r.term.device];
  if (d.fixed) return std::nullopt;  // not searched: evaluate says how it stands
  const SkyMapRequest grid = search_grid(d.region, false, {});
  const DeviceSkyMap map = compute_device_map(p.flight, d.device, grid, threads);
  std::optional<BestAlone> best =
      best_cell(map, map.layer(r.term.field), d.region, false, r.at_most());
  if (!best) return std::nullopt;  // a region narrower than the grid: not bounded
  best->name = d.device.name;
  RequirementBound b{q, r.key(), best->value, {*best}, grid.grid_deg, true};
  b.reachable = r.at_most() ? b.best <= r.bound : b.best >= r.bound;
  return b;
}

// Each head's best T_rel in its region (its own direction when fixed); nothing when a
// region is narrower than its grid.
std::optional<std::vector<BestAlone>> heads_alone(const Problem& p, int threads, double& grid_deg) {
  std::vector<BestAlone> out;
  const std::vector<Tracker> trackers = p.tracker_list();
  grid_deg = 0;
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    const TrackerEntry& e = p.trackers[t];
    SkyMapRequest grid = search_grid(e.region, e.fixed, e.tracker.boresight_B);
    grid.tracker = t;
    SkyMap map = compute_sky_map(p.flight, trackers, grid, threads);
    apply_structure(p, t, map);
    std::optional<BestAlone> best =
        best_cell(map, map.t_rel, e.region, e.fixed, false, map.obstructed);
    if (!best) return std::nullopt;
    best->name = e.tracker.name;
    out.push_back(*best);
    if (!e.fixed) grid_deg = std::max(grid_deg, grid.grid_deg);
  }
  return out;
}

RequirementBound bound_heads(const Problem& p, std::size_t q, const std::vector<BestAlone>& alone,
                             double grid_deg) {
  const Requirement& r = p.requirements[q];
  RequirementBound b{q, r.key(), 0, alone, grid_deg, true};
  if (r.term.kind == ObjectiveTerm::Kind::min_t_rel) {
    // Every head must reach it: the weakest head's best is the bound.
    const auto weakest = std::min_element(alone.begin(), alone.end(),
                                          [](auto& a, auto& c) { return a.value < c.value; });
    b.best = weakest->value;
    b.alone = {*weakest};
  } else {  // at_least m
    std::vector<double> v;
    for (const BestAlone& a : alone) v.push_back(a.value);
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size(), m = static_cast<std::size_t>(r.term.m);
    const double sum = std::accumulate(v.begin(), v.end(), 0.0);
    const double lowest = std::accumulate(v.begin(), v.begin() + static_cast<long>(n - m + 1), 0.0);
    b.best = std::min({1.0, sum / static_cast<double>(m), lowest});
  }
  b.reachable = b.best >= r.bound;
  return b;
}

std::string number(const Requirement& r, double v) {
  char text[48];
  std::snprintf(text, sizeof text, r.in_seconds() ? "%.0f s" : "%.4g", v);
  return text;
}

// A value of the table: whole seconds, or a fraction to 4 decimals.
std::string cell(const Requirement& r, double v) {
  char text[48];
  std::snprintf(text, sizeof text, r.in_seconds() ? "%.0f s" : "%.4f", v);
  return text;
}

std::string where(const BestAlone& a, double grid_deg) {
  char text[160];
  if (a.fixed)
    std::snprintf(text, sizeof text, "at its fixed az %.1f, el %.1f deg", a.az_deg, a.el_deg);
  else
    std::snprintf(text, sizeof text, "at az %.0f, el %.0f deg (on a %.0f deg grid)", a.az_deg,
                  a.el_deg, grid_deg);
  return text;
}

}  // namespace

std::vector<RequirementBound> bound_requirements(const Problem& p, int threads) {
  std::vector<RequirementBound> out;
  std::optional<std::vector<BestAlone>> heads;  // mapped once, for the first head requirement
  bool heads_mapped = false;
  double heads_grid = 0;
  for (std::size_t q = 0; q < p.requirements.size(); ++q) {
    const ObjectiveTerm::Kind kind = p.requirements[q].term.kind;
    if (kind == ObjectiveTerm::Kind::device) {
      if (auto b = bound_device(p, q, threads)) out.push_back(*b);
      continue;
    }
    if (kind != ObjectiveTerm::Kind::min_t_rel && kind != ObjectiveTerm::Kind::at_least) continue;
    if (!heads_mapped) heads = heads_alone(p, threads, heads_grid), heads_mapped = true;
    if (heads) out.push_back(bound_heads(p, q, *heads, heads_grid));
  }
  return out;
}

std::string unreachable_text(const Problem& p, const RequirementBound& b) {
  const Requirement& r = p.requirements[b.index];
  const std::string asked =
      std::string(r.at_most() ? "at most " : "at least ") + number(r, r.bound) + " is asked";
  if (r.term.kind == ObjectiveTerm::Kind::at_least) {
    // Heads with the same best at the same place (the same region and exclusions) once.
    std::vector<std::pair<std::string, std::string>> groups;  // names, "value where"
    for (const BestAlone& a : b.alone) {
      const std::string best = number(r, a.value) + " " + where(a, b.grid_deg);
      auto g =
          std::find_if(groups.begin(), groups.end(), [&](auto& x) { return x.second == best; });
      if (g == groups.end())
        groups.emplace_back(a.name, best);
      else
        g->first += ", " + a.name;
    }
    std::string heads;
    for (const auto& [names, best] : groups)
      heads += (heads.empty() ? "" : "; ") + names + ": " + best;
    return b.key + ": cannot be met even alone: with every head at its own best T_rel (" + heads +
           "), at least " + std::to_string(r.term.m) + " of " + std::to_string(b.alone.size()) +
           " see sky at most " + number(r, b.best) + " of the time, and " + asked;
  }
  const BestAlone& a = b.alone.front();
  const bool device = r.term.kind == ObjectiveTerm::Kind::device;
  const std::string what = device ? r.term.key() : a.name + "'s T_rel";
  return b.key + ": cannot be met even alone: the best that " + what +
         (a.fixed ? " has is "
                  : std::string(" reaches anywhere in ") +
                        (a.in_region ? "its region" : "the sky") + " is ") +
         number(r, a.value) + " " + where(a, b.grid_deg) + ", and " + asked;
}

json dropped_requirements_json(const Problem& p, const std::vector<RequirementBound>& dropped,
                               const Evaluation& validation) {
  json out = json::array();
  for (const RequirementBound& b : dropped) {
    const Requirement& r = p.requirements[b.index];
    json alone = json::array();
    for (const BestAlone& a : b.alone)
      alone.push_back({{"name", a.name},
                       {"best", a.value},
                       {"az_deg", a.az_deg},
                       {"el_deg", a.el_deg},
                       {"fixed", a.fixed}});
    json j = {{"key", b.key},
              {"bound", r.bound},
              {"best_alone", b.best},
              {"alone", alone},
              {"grid_deg", b.grid_deg},
              {"value", r.value(validation)},
              {"met", r.shortfall(validation) <= 0},
              {"note", "cannot be met even alone (a bound from a grid): dropped from the search"}};
    if (b.alone.size() == 1)
      j["best_at"] = {{"az_deg", b.alone[0].az_deg}, {"el_deg", b.alone[0].el_deg}};
    out.push_back(j);
  }
  return out;
}

std::string dropped_requirements_text(const Problem& p,
                                      const std::vector<RequirementBound>& dropped,
                                      const Evaluation& validation) {
  std::string text = "\nrequirements dropped before the search (cannot be met even alone)\n";
  for (const RequirementBound& b : dropped) {
    const Requirement& r = p.requirements[b.index];
    text += std::string("  ") + (r.shortfall(validation) <= 0 ? "met   " : "MISSED") + "  " +
            r.describe(validation) + "; best alone " + number(r, b.best);
    if (b.alone.size() == 1)
      text += " (" + b.alone[0].name + " " + where(b.alone[0], b.grid_deg) + ")";
    text += "\n";
  }
  return text;
}

Problem without_unreachable(const Problem& p, const std::vector<RequirementBound>& bounds) {
  Problem out = p;
  out.requirements.clear();
  for (std::size_t q = 0; q < p.requirements.size(); ++q) {
    bool dropped = false;
    for (const RequirementBound& b : bounds) dropped = dropped || (b.index == q && !b.reachable);
    if (!dropped) out.requirements.push_back(p.requirements[q]);
  }
  return out;
}

std::vector<RequirementCost> requirement_costs(const Problem& searched,
                                               const ExecutionContext& run) {
  std::vector<RequirementCost> out;
  for (std::size_t q = 0; q < searched.requirements.size(); ++q) {
    Problem relaxed = searched;
    relaxed.requirements.erase(relaxed.requirements.begin() + static_cast<long>(q));
    const StudyResult r = optimize_placement(relaxed, run);
    out.push_back({q, r.best.objective});
  }
  return out;
}

json requirement_table_json(const Problem& p, const StudyResult& study,
                            const std::vector<RequirementCost>& costs) {
  json out = json::array();
  for (std::size_t q = 0; q < p.requirements.size(); ++q) {
    const Requirement& r = p.requirements[q];
    const double shortfall = r.shortfall(study.best);
    json row = {{"key", r.key()},
                {r.at_most() ? "at_most" : "at_least", r.bound},
                {"value", r.value(study.best)},
                {"met", shortfall <= 0},
                {shortfall <= 0 ? "margin" : "short_by", std::abs(shortfall)},
                {"unit", r.in_seconds() ? "s" : "fraction"}};
    for (const RequirementCost& c : costs)
      if (c.index == q) {
        row["objective_relaxed"] = c.objective_relaxed;
        row["cost"] = c.objective_relaxed - study.best.objective;
      }
    out.push_back(row);
  }
  return out;
}

std::string requirement_table_text(const Problem& p, const StudyResult& study,
                                   const std::vector<RequirementCost>& costs) {
  if (p.requirements.empty()) return "";
  std::string text =
      costs.empty() ? "\nrequirements at the best placement (what each costs the objective: "
                      "--requirement-costs, one more search each)\n"
                    : "\nrequirements at the best placement, and what each cost: the objective "
                      "of the same search with it relaxed, less this one's\n";
  char line[400];
  std::snprintf(line, sizeof line, "  %-34s %-12s %-10s %-26s%s\n", "requirement", "bound", "value",
                "verdict", costs.empty() ? "" : " relaxed   cost");
  text += line;
  for (std::size_t q = 0; q < p.requirements.size(); ++q) {
    const Requirement& r = p.requirements[q];
    const double shortfall = r.shortfall(study.best);
    const std::string verdict = (shortfall <= 0 ? "met, " + cell(r, -shortfall) + " to spare"
                                                : "MISSED by " + cell(r, shortfall));
    std::string cost;
    for (const RequirementCost& c : costs)
      if (c.index == q) {
        char b[80];
        std::snprintf(b, sizeof b, " %.6f %+.6f", c.objective_relaxed,
                      c.objective_relaxed - study.best.objective);
        cost = b;
      }
    std::snprintf(line, sizeof line, "  %-34s %-12s %-10s %-26s%s\n", r.key().c_str(),
                  ((r.at_most() ? "<= " : ">= ") + cell(r, r.bound)).c_str(),
                  cell(r, r.value(study.best)).c_str(), verdict.c_str(), cost.c_str());
    text += line;
  }
  return text;
}

}  // namespace stplace
