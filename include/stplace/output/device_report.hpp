#pragma once
// What the commands print about the devices (docs/model.md 17): their part of
// `evaluate --json` and of its table, `check`'s list, and the timeline's columns.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "stplace/problem/problem.hpp"
#include "stplace/simulation/metrics.hpp"

namespace stplace {

/// `evaluate --json`'s "devices": name, type, mounting, the type's measures with their
/// standard errors (docs/problem-files.md, "Devices").
nlohmann::json devices_evaluation_json(const Problem& problem, const Evaluation& evaluation);
/// The same as a table (evaluate's text).
std::string devices_evaluation_text(const Problem& problem, const Evaluation& evaluation);
/// `check`'s list: each device's type, mounting, settings and region, one line each.
std::string devices_text(const Problem& problem);
nlohmann::json devices_json(const Problem& problem);

/// The timeline's columns for the devices: radiator <name>_sun_free, <name>_view_factor;
/// relay antenna <name>_linked; solar panel <name>_power.
std::vector<std::string> device_timeline_columns(const Problem& problem);
/// Their values at one step, in the same order, from each device's step (TimelineStep::devices:
/// evaluate's decisions).
std::vector<double> device_timeline_values(const Problem& problem,
                                           const std::vector<DeviceStep>& steps);

/// The angle between a device's axis and the nearest tracker boresight, rad (pi without
/// trackers).
double nearest_tracker_rad(const Problem& problem, const Device& device);

}  // namespace stplace
