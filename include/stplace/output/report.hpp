#pragma once
// What the commands print: JSON results, readable tables and the timeline
// CSV. Library code, so that the command line stays a thin layer.
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/simulation/metrics.hpp"
#include "stplace/simulation/sun_geometry.hpp"
#include "stplace/simulation/timeline.hpp"

namespace stplace {

/// Where a result came from: program version, input file hash, overrides, seed.
struct Provenance {
  std::string input_path;
  std::string input_sha256;
  std::vector<std::string> overrides;
};

nlohmann::json provenance_json(const Provenance& provenance, const Problem& problem);

nlohmann::json orbit_summary_json(const OrbitSummary& summary);

/// `check`'s "Sun in body axes": the Sun side and the cold side, the fraction of sunlit
/// time the Sun lies on each face's side, overall and per attitude mode, with the mean
/// direction; each tracker's and radiator's mounting against it.
nlohmann::json sun_sides_json(const SunSides& sides);
std::string sun_sides_text(const SunSides& sides);
std::string orbit_summary_text(const Problem& problem, const OrbitSummary& summary);
/// Every tracker's boresight, exclusions, rate limit, noise and region (its solid angle
/// on the sphere, deg^2 of sky), one line each: what `check` lists.
/// "bus.off: 1 284 triangles (closed), 2.60 x 6.10 x 1.40 m in body x, y, z (mesh unit m)".
std::string spacecraft_text(const Spacecraft& spacecraft);
std::string trackers_text(const Problem& problem);
nlohmann::json trackers_json(const Problem& problem);

/// Which exclusions and shadow the problem models ("Sun, Earth (lit and dark limb), Moon;
/// shadow conical (umbra, penumbra)"), as text and as {sun, earth_lit, earth_dark, moon, eclipse}.
std::string exclusions_text(const Problem& problem);
nlohmann::json exclusions_json(const Problem& problem);

/// The attitude's turns (docs/model.md 14): "instantaneous turns", or the slew limits with
/// the time of the largest retarget (2 x max off-nadir, about pitch) and of the first
/// turn from imaging (or nadir) to Sun pointing of replication 0.
std::string slews_text(const Problem& problem);
/// The same as {max_rate_deg_s, max_accel_deg_s2, largest_retarget_deg, largest_retarget_s,
/// sun_pointing_turn_deg, sun_pointing_turn_s}, or null without attitude.slew.
nlohmann::json slews_json(const Problem& problem);

/// Why the per-cause columns (Sun-blinded, Earth-blocked, Moon-blinded) can add up, with
/// T_rel, past 1: a step blinded by several causes counts in each of them.
inline constexpr const char* kCausesOverlap =
    "The causes overlap: a step blinded by two causes at once (the Sun and the Earth, say) "
    "counts in both columns, so T_rel and the causes can add up past 1.";

/// Each requirement (Problem::requirements) with its value at `evaluation` and
/// whether it is met: the JSON array and the text block of evaluate and optimize.
nlohmann::json requirements_json(const Problem& problem, const Evaluation& evaluation);
std::string requirements_text(const Problem& problem, const Evaluation& evaluation);
/// Whether `evaluation` meets every requirement (true without any).
bool requirements_met(const Problem& problem, const Evaluation& evaluation);

nlohmann::json evaluation_json(const Problem& problem, const Evaluation& evaluation);
std::string evaluation_text(const Problem& problem, const Evaluation& evaluation);

/// The number of columns of the problem's timeline (timeline_columns): for estimating
/// its size before it is flown.
std::size_t timeline_column_count(const Problem& problem);

/// `intervals` (and `timeline --intervals`): each interval of replication 0 as a row
/// subject,cause,start_utc,end_utc,start_s,end_s,duration_s (CSV), as {"intervals":
/// [...], "summary": [...]} (JSON, the summary a row per subject and cause with its
/// count, total and longest), or as text (the summary, then the intervals).
std::string intervals_csv(const Problem& problem, const std::vector<TimelineInterval>& intervals);
nlohmann::json intervals_json(const Problem& problem,
                              const std::vector<TimelineInterval>& intervals);
std::string intervals_text(const Problem& problem, const std::vector<TimelineInterval>& intervals);

/// One CSV row per step of `timeline` (replication 0; docs/problem-files.md `timeline`), plus per
/// tracker `<name>_sun` and `<name>_earth` (1 when blinded / blocked).
void write_timeline_csv(std::ostream& out, const Problem& problem, Timeline& timeline);
/// The same as {"columns": [...], "rows": [[...], ...]}: each number the value the CSV's
/// digits denote, flags 0 and 1, the mode a string, no attitude knowledge ("inf") null.
nlohmann::json timeline_json(const Problem& problem, Timeline& timeline);
/// The same by column, for NumPy: each column's numbers (the values the CSV's digits
/// denote, flags 0 and 1, no attitude knowledge as infinity) or, for the mode, its texts.
struct TimelineTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> numbers;     ///< [column]; empty for a text column
  std::vector<std::vector<std::string>> texts;  ///< [column]; empty for a number column
};
TimelineTable timeline_table(const Problem& problem, Timeline& timeline);
/// Replication 0's orbit as a CCSDS OEM (EME2000, UTC, km; a record every step) and its
/// attitude as an AEM (EME2000 to SC_BODY_1, scalar-first quaternions): timeline --oem,
/// --aem, for other tools to replay the flight stplace simulated.
std::string timeline_oem(const Problem& problem, Timeline& timeline);
std::string timeline_aem(const Problem& problem, Timeline& timeline);

}  // namespace stplace
