#pragma once
// What `optimize` writes: its JSON and text, the evaluation history, and the
// self-contained HTML study report.
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include <optional>

#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/output/sky_chart.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/skymap.hpp"
#include "stplace/simulation/sun_geometry.hpp"
#include "stplace/simulation/timeline.hpp"

namespace stplace {

/// What `optimize --json` prints: evaluate's object for the best placement plus
/// evaluations, algorithm, result code, interrupted, validation, constraints, warnings.
nlohmann::json study_json(const StudyResult& study);
std::string study_text(const StudyResult& study);
/// Every evaluation: index, run, the decision variables, objective, feasible, max violation.
void write_history_csv(std::ostream& out, const StudyResult& study);

/// What the study report draws besides the result file's own numbers (app/figures.hpp's
/// study_report computes it).
struct StudyReportData {
  Problem problem;  ///< the result's resolved problem, at the best placement
  OrbitSummary orbit;
  /// Each free tracker's T_rel map (3 deg grid; with two trackers or more, its A_2 gain),
  /// the structure's obstructed cells marked: (tracker index, map).
  std::vector<std::pair<std::size_t, SkyMap>> tracker_maps;
  /// Each free device's map of its first field (5 deg grid): (device index, map).
  std::vector<std::pair<std::size_t, DeviceSkyMap>> device_maps;
  std::vector<TimelineStep> strip;             ///< the first three orbits of replication 0
  std::vector<std::vector<double>> outages;    ///< the outages' durations, s, m = 1, 2
  std::vector<double> knowledge_first;         ///< the knowledge error, the strip's steps
  std::vector<std::vector<double>> knowledge;  ///< every step of every replication
  std::vector<Vec3> suns;                      ///< the drawing's Sun directions (with a mesh)
  /// The star test's sky (docs/model.md 21), when a head has the test.
  std::optional<SkyChart> sky;
  /// The 3-D view of the first orbit (view_html), shown in a frame; empty without three.js.
  std::string view;
  SunSides sun;  ///< the Sun in body axes, the heads and radiators against it (sun_sides)
};

/// The self-contained HTML study report from an `optimize --json` result (which embeds
/// the resolved problem of the best placement, and the convergence trace) and what was
/// computed for it.
std::string study_report_html(const nlohmann::json& result, const StudyReportData& data);

}  // namespace stplace
