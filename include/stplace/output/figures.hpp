#pragma once
// stplace's figures: sky maps, the timeline strip, convergence and outage
// histograms, as SVG text, and the whole study report as one HTML file.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "stplace/problem/problem.hpp"
#include "stplace/simulation/skymap.hpp"
#include "stplace/simulation/timeline.hpp"

namespace stplace {

/// The colour of an attitude mode in the strips and the 3-D view ("#9c755f").
std::string mode_colour(AttitudeMode mode);

/// A head's state at a step, from its verdict (StepVerdicts::Verdict's sky and cause bits):
/// 0 sky, 1 Sun, 2 Earth, 3 Moon, 4 structure (whatever the sky), 5 too few stars in a
/// clear sky, 6 no measurement (rate limit, re-acquisition), 7 several causes. The strips,
/// the report and the 3-D view colour and name it alike.
inline constexpr int kTrackerStates = 8;
int tracker_state(bool sky, unsigned cause);
const char* state_colour(int state);  ///< "#59a14f", ...
const char* state_name(int state);    ///< "sky", "sun", ... "no measurement", "several"

/// A sky map of layer `what` ("t_rel", "sun", "earth", "moon" or "gain"); the directions
/// SkyMap::obstructed marks (apply_structure, app/figures.hpp) hatched.
std::string sky_map_svg(const Problem& problem, const SkyMap& map, std::size_t tracker,
                        const std::string& what, const std::vector<double>& levels);

/// `map --device`: one field of device `device` over its mounting directions, its region,
/// the trackers and the other devices marked (docs/model.md 17).
std::string device_map_svg(const Problem& problem, const DeviceSkyMap& map, std::size_t device,
                           DeviceField field, const std::vector<double>& levels);

/// Mode, eclipse and per-tracker sky/Sun/Earth over these first steps of replication 0
/// (timeline_steps, app/figures.hpp).
std::string timeline_strip_svg(const Problem& problem, std::span<const TimelineStep> steps);

/// Best feasible objective against evaluations.
std::string convergence_svg(const std::vector<double>& best_so_far);

/// Outage durations (s, whole numbers of step_s) for m = 1, 2, ... over every replication,
/// as histograms.
std::string outage_histogram_svg(const std::vector<std::vector<double>>& durations_by_m,
                                 double step_s);

/// The worst-direction attitude error over the first steps of replication 0
/// (knowledge_errors_arcsec, app/figures.hpp), with the requirement.
std::string knowledge_timeline_svg(const Problem& problem, const std::vector<double>& errors);
/// Its distribution over every step of every replication (one vector a replication).
std::string knowledge_histogram_svg(const std::vector<std::vector<double>>& per_replication);

}  // namespace stplace
