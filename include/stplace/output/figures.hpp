#pragma once
// stplace's figures: sky maps, the timeline strip, convergence and outage
// histograms, as SVG text, and the whole study report as one HTML file.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "stplace/problem/problem.hpp"
#include "stplace/simulation/skymap.hpp"

namespace stplace {

/// What a sky map shows: "t_rel", "sun", "earth" or "gain".
/// The structure on a map of tracker `tracker` (docs/model.md 16): marks the directions its
/// clearance cone finds obstructed (SkyMap::obstructed) and sets the gain there to 0 (a
/// head put there would deliver nothing). Nothing without a mesh.
void apply_structure(const Problem& problem, std::size_t tracker, SkyMap& map);

std::string sky_map_svg(const Problem& problem, const SkyMap& map, std::size_t tracker,
                        const std::string& what, const std::vector<double>& levels);

/// `map --device`: one field of device `device` over its mounting directions, its region,
/// the trackers and the other devices marked (docs/model.md 17).
std::string device_map_svg(const Problem& problem, const DeviceSkyMap& map, std::size_t device,
                           DeviceField field, const std::vector<double>& levels);

/// Mode, eclipse and per-tracker sky/Sun/Earth over the first `duration_s` of replication 0.
std::string timeline_strip_svg(const Problem& problem, double duration_s);

/// Best feasible objective against evaluations.
std::string convergence_svg(const std::vector<double>& best_so_far);

/// Outage durations (s, whole numbers of step_s) for m = 1, 2, ... over every replication,
/// as histograms.
std::string outage_histogram_svg(const std::vector<std::vector<double>>& durations_by_m,
                                 double step_s);

/// Every outage of the placement of `problem`, in s, for m = 1 .. max_m.
std::vector<std::vector<double>> outage_durations(const Problem& problem, int max_m, int threads);

/// The worst-direction 1-sigma attitude error of the placement of `problem` at each of
/// the first `steps` steps of replication r (docs/model.md 15), arcsec, infinite where no
/// tracker delivers: the delivering sets evaluate counts. Needs `accuracy`.
std::vector<double> knowledge_errors_arcsec(const Problem& problem, std::size_t replication,
                                            std::size_t steps);
/// That error over the first duration_s of replication 0, with the requirement.
std::string knowledge_timeline_svg(const Problem& problem, double duration_s);
/// Its distribution over every step of every replication.
std::string knowledge_histogram_svg(const Problem& problem, int threads);

}  // namespace stplace
