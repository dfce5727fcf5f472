// The problem file's `simulation` block (docs/problem-files.md), and the check that the OEM and AEM
// tables cover every step flown.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/dynamics/ephemeris.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

namespace {

// What a problem file may cost before any work starts (documented in docs/problem-files.md).
constexpr std::size_t kMaxStepsPerReplication = 100'000'000;
constexpr long long kMaxReplications = 100'000;

}  // namespace

void read_simulation(const json* value, Problem& p, const InputLimits& limits) {
  FlightSetup& f = p.flight;
  auto check_work = [&](const std::string& path) {
    const double total = static_cast<double>(f.steps()) * static_cast<double>(f.replications);
    if (total > limits.max_steps)
      throw InputError(
          path,
          "asks for " + std::to_string(f.steps()) + " steps x " + std::to_string(f.replications) +
              " replications = " + std::to_string(static_cast<long long>(total)) +
              " steps; the limit is " + std::to_string(static_cast<long long>(limits.max_steps)) +
              " (raise it with --max-steps N)");
  };
  if (!value) {
    check_work("simulation");
    return;
  }
  const ObjectReader r(*value, "simulation",
                       {"duration_s", "step_s", "replications", "seed", "epoch_spread_days"});
  f.step_s = r.number("step_s", f.step_s, Range::closed(1e-3, 86400, "s"));
  f.duration_s = r.number("duration_s", f.duration_s, Range::closed(0, 100 * 365.25 * 86400, "s"));
  if (f.duration_s < f.step_s * (1 - 1e-12))
    throw InputError(r.path_of("duration_s"), "must be at least step_s (" + show(json(f.step_s)) +
                                                  " s), got " + show(json(f.duration_s)));
  if (f.steps() > kMaxStepsPerReplication)
    throw InputError(r.path_of("duration_s"), "asks for " + std::to_string(f.steps()) +
                                                  " steps per replication; the limit is " +
                                                  std::to_string(kMaxStepsPerReplication) +
                                                  " (raise step_s or lower duration_s)");
  f.replications = static_cast<std::size_t>(r.integer("replications", 16, 1, kMaxReplications));
  const json* seed = r.find("seed");
  if (seed) {
    if (!seed->is_number_unsigned() && !(seed->is_number_integer() && seed->get<long long>() >= 0))
      throw InputError(r.path_of("seed"), "expected a whole number >= 0, got " + show(*seed));
    f.seed = seed->get<std::uint64_t>();
  }
  f.epoch_spread_days = r.number("epoch_spread_days", 0, Range::closed(0, 100 * 365.25, "days"));
  check_work(r.has("replications") ? r.path_of("replications") : r.path_of("duration_s"));
}

namespace {

// The first stretch of [t0, t1] that no OEM segment covers when it lies between two of
// them (a gap the file has), s; none when the flight only runs past the file's ends.
std::optional<std::pair<double, double>> gap_between_segments(const OrbitEphemeris& e, double t0,
                                                              double t1) {
  const std::vector<OrbitSegment>& segments = e.segments();
  double reach = segments.front().records.back().t_s;
  for (std::size_t k = 1; k < segments.size(); ++k) {
    const double start = segments[k].records.front().t_s;
    if (start > reach && reach < t1 && start > t0) return std::make_pair(reach, start);
    reach = std::max(reach, segments[k].records.back().t_s);
  }
  return std::nullopt;
}

}  // namespace

// Every step of every replication must lie inside the OEM's and the AEM's records.
void check_tables_cover(const Problem& p) {
  const FlightSetup& f = p.flight;
  const double last = static_cast<double>(f.steps() - 1) * f.step_s;
  for (std::size_t rep = 0; rep < f.replications; ++rep) {
    const double t0 = f.replication_start_s(rep), t1 = t0 + last;
    const auto fail = [&](const std::string& key, const std::string& path, double start,
                          double stop) {
      throw InputError(
          key, path + " covers " + format_epoch(f.epoch, start) + " to " +
                   format_epoch(f.epoch, stop) + ", but replication " + std::to_string(rep) +
                   " flies " + format_epoch(f.epoch, t0) + " to " + format_epoch(f.epoch, t1) +
                   (rep > 0 && f.epoch_spread_days > 0
                        ? " (simulation.epoch_spread_days spreads the replications over " +
                              show(json(f.epoch_spread_days)) +
                              " days; 0 flies them all from "
                              "the epoch)"
                        : ""));
    };
    if (f.orbit_table && !f.orbit_table->covers(t0, t1)) {
      if (const auto gap = gap_between_segments(*f.orbit_table, t0, t1))
        throw InputError("orbit.oem_file",
                         p.oem_path + " has no records from " + format_epoch(f.epoch, gap->first) +
                             " to " + format_epoch(f.epoch, gap->second) +
                             " (a gap between two of its segments), where replication " +
                             std::to_string(rep) + " flies " + format_epoch(f.epoch, t0) + " to " +
                             format_epoch(f.epoch, t1));
      fail("orbit.oem_file", p.oem_path, f.orbit_table->start_s(), f.orbit_table->stop_s());
    }
    if (f.attitude_table && !f.attitude_table->covers(t0, t1))
      fail("attitude.aem_file", p.aem_path, f.attitude_table->start_s(),
           f.attitude_table->stop_s());
  }
}

void write_simulation(const Problem& p, json& j) {
  const FlightSetup& f = p.flight;
  j["simulation"] = {{"duration_s", f.duration_s},
                     {"step_s", f.step_s},
                     {"replications", f.replications},
                     {"seed", f.seed},
                     {"epoch_spread_days", f.epoch_spread_days}};
}

void warn_simulation(const Problem& p, std::vector<std::string>& w) {
  const FlightSetup& f = p.flight;
  const double period_s = Orbit(f.elements, f.constants, f.j2).keplerian_period_s();
  if (f.step_s > period_s / 20.0)
    w.push_back("simulation.step_s: " + warning_number(f.step_s) +
                " s is more than 1/20 of the orbit (" + warning_number(period_s) +
                " s): the eclipse, the retargets and the outages are resolved coarsely");
  if (f.duration_s < period_s)
    w.push_back("simulation.duration_s: " + warning_number(f.duration_s) +
                " s is shorter than one orbit (" + warning_number(period_s) +
                " s): each replication sees only part of it");
}

}  // namespace stplace
