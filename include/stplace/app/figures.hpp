#pragma once
// What the figures draw, computed (src/output draws it): the structure's obstructed cells
// on a sky map, the timeline strip's steps, the outages' durations, the attitude knowledge
// step by step, the Sun's directions in body axes; and the study report, computed then
// written (output/study_report.hpp).
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "stplace/model/vec3.hpp"
#include "stplace/output/sky_chart.hpp"
#include "stplace/output/study_report.hpp"
#include "stplace/output/view.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/simulation/execution.hpp"
#include "stplace/simulation/skymap.hpp"
#include "stplace/simulation/timeline.hpp"

namespace stplace {

/// The structure on a map of tracker `tracker` (docs/model.md 16, 20): marks the directions
/// its clearance cone finds obstructed (SkyMap::obstructed: 1 by the fixed mesh or by a
/// moving part at every drive angle, 2 by a moving part at some angles) and sets the gain
/// to 0 where it is 1 (a head put there would deliver nothing). Nothing without structure.
/// The map's values themselves count the sky alone (the parts' share is in evaluate).
void apply_structure(const Problem& problem, std::size_t tracker, SkyMap& map);
/// DeviceSkyMap::obstructed for device `device` with `devices[].position_m` (nothing
/// without): the ray from its position along each mapped direction against the fixed mesh
/// and the parts, these at every 8th tabulated drive angle (2 deg apart; a fixed part at
/// its angle), all parts at the same index.
void apply_device_structure(const Problem& problem, std::size_t device, DeviceSkyMap& map);

/// The timeline's steps over the first `duration_s` of replication 0 (at most its steps).
std::vector<TimelineStep> timeline_steps(const Problem& problem, double duration_s);
/// docs/model.md 21's sky picture: the stars of the first head with the star test (else
/// the Bright Star Catalogue to V 5.5) and every head's boresight in J2000 axes over the
/// first Keplerian period of replication 0, its star-poor steps marked.
SkyChart sky_chart(const Problem& problem);
/// The 3-D view's data (`view`, docs/view.md): the structure, the heads and devices, and
/// replication 0's first `duration_s` of steps as the timeline decides them.
ViewData view_data(const Problem& problem, double duration_s);
/// The view's page (view_html with Debian's three.js read from /usr/share/javascript/three;
/// std::runtime_error, naming libjs-three, where it is missing).
std::string view_page(const Problem& problem, double duration_s);

/// `timeline --svg`: the strip of the first `duration_s` of replication 0 (SVG).
/// Every interval of replication 0 (TimelineInterval), by subject in the problem's order
/// (each head, the heads together, each radiator and relay antenna), by cause, by start.
std::vector<TimelineInterval> timeline_intervals(const Problem& problem);

std::string timeline_strip(const Problem& problem, double duration_s);

/// Every outage of the placement of `problem`, in s, for m = 1 .. max_m.
std::vector<std::vector<double>> outage_durations(const Problem& problem, int max_m, int threads);

/// The worst-direction 1-sigma attitude error of the placement of `problem` at each of
/// the first `steps` steps of replication r (docs/model.md 15), arcsec, infinite where no
/// tracker delivers: the delivering sets evaluate counts. Needs `accuracy`.
std::vector<double> knowledge_errors_arcsec(const Problem& problem, std::size_t replication,
                                            std::size_t steps);

/// The Sun in body axes along replication 0, sunlit steps, about 150 of them (the drawing's
/// yellow dots).
std::vector<Vec3> sunlit_sun_directions(const Problem& problem);

/// `draw`: the spacecraft from its mesh with its trackers' cones and the Sun (SVG).
std::string draw_spacecraft(const Problem& problem);

/// `report`, `optimize --report`: the self-contained HTML study report of an `optimize
/// --json` result (which embeds the resolved problem of the best placement and the
/// convergence trace): its maps, timeline, outages and knowledge computed on `run`.
std::string study_report(const nlohmann::json& result, const ExecutionContext& run);
/// What that report draws, computed (throws InputError for a file that is no such result).
StudyReportData study_report_data(const nlohmann::json& result, const ExecutionContext& run);

}  // namespace stplace
