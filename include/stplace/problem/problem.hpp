#pragma once
// The problem file (docs/problem-files.md): loading, validation against every rule,
// defaults, presets, and the fully resolved form. Everything in a Problem is
// SI (m, s, rad); the file's km and degrees are converted on load.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/slew_summary.hpp"
#include "stplace/model/sensors/device.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/model/structure/parts.hpp"
#include "stplace/model/structure/structure.hpp"
#include "stplace/optimizer/optimizer.hpp"
#include "stplace/problem/region.hpp"
#include "stplace/simulation/objective.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {

struct TrackerEntry {
  Tracker tracker;
  bool fixed = false;
  bool given_as_vector = false;  ///< `boresight_body` in the file rather than az/el
  /// No boresight in the file (a free tracker): it starts at its region's deepest point.
  bool boresight_defaulted = false;
  /// A defaulted start moved away from the heads before it (spread_default_starts): its
  /// least angle to them, rad; empty for the first, or one given a boresight.
  std::optional<double> start_spread;
  /// The centre of its entrance aperture, body axes, m (`position_m`; needed with a mesh).
  std::optional<Vec3> position_m;
  /// The half-angle of the cone that must be clear of structure, rad (default fov/2).
  double clearance_rad = 10 * kDeg;
  /// The structure seen from the aperture (with `spacecraft.mesh`), shared by copies.
  std::shared_ptr<const Structure::View> structure_view;
  /// Each moving part seen from the aperture (`spacecraft.parts`, docs/model.md 20), in
  /// the parts' order; empty without parts.
  std::vector<std::shared_ptr<const PartView>> part_views;
  /// Tracker::part_blocked at boresight e (body, unit) with this clearance: null when no
  /// part obstructs it at any drive angle.
  std::shared_ptr<const std::vector<PartBlocking>> part_blocked(Vec3 e) const;

  /// angular distance to the structure - clearance at boresight e (body, unit), rad:
  /// negative when obstructed; nothing without a mesh.
  std::optional<double> structure_margin_rad(Vec3 e) const;
  double fov_rad = 20 * kDeg;
  std::optional<Region> region;  ///< absent: may point anywhere
};

/// A radiator, relay antenna or solar panel of the `devices` list (docs/model.md 17),
/// mounted and placed like a tracker.
struct DeviceEntry {
  Device device;  ///< its relays index FlightSetup::relays
  bool fixed = false;
  bool given_as_vector = false;  ///< `normal_body` in the file rather than az/el
  bool axis_defaulted = false;   ///< none given (a free device): starts deepest in its region
  std::optional<Region> region;  ///< absent: may point anywhere
  /// The least angle between its axis and every tracker's boresight, rad (0: none):
  /// devices[].min_tracker_separation_deg, default constraints.min_device_tracker_separation_deg.
  double min_tracker_separation_rad = 0;
  std::vector<double> relay_longitudes_rad;  ///< relay antenna, as given (east positive)
  double graze_m = 100e3;                    ///< relay antenna
  /// Solar panel: the part it turns with (`devices[].part`, docs/model.md 20); empty: none.
  std::string part_name;
  /// A point of the device on the fixed body, m (`devices[].position_m`): its rays to the
  /// Sun and the relays are tested against the structure (docs/model.md 20).
  std::optional<Vec3> position_m;
  /// The rays from position_m through the structure (set with it; null without it).
  std::shared_ptr<const RayTest> ray_test;
  bool separation_given = false;  ///< its own min_tracker_separation_deg was in the file
};

struct SeparationConstraints {
  double min_separation_rad = 0;
  std::optional<double> max_separation_rad;
};

/// The spacecraft's structure (`spacecraft` block, docs/model.md section 16).
/// A part of `spacecraft.parts` (docs/model.md 20): its mesh at drive angle 0 and the point
/// of its axis; the drive itself (axis, normal, law) is FlightSetup::parts' entry of the
/// same index.
struct SpacecraftPart {
  std::string mesh_path;  ///< as resolved: absolute
  std::string mesh_unit = "m";
  std::shared_ptr<const Structure> structure;
  Vec3 pivot_m;
};

struct Spacecraft {
  std::string mesh_path;  ///< as resolved: absolute; empty: no fixed mesh (parts only)
  std::string mesh_unit = "m";
  double unit_m = 1.0;
  std::shared_ptr<const Structure> structure;  ///< null without spacecraft.mesh
  std::vector<SpacecraftPart> parts;
};

/// A file the problem reads besides itself (spacecraft.mesh, orbit.oem_file,
/// attitude.aem_file): the key that names it, its absolute path and the SHA-256 of its
/// bytes as read at load. The fingerprint of a study holds them (problem_fingerprint).
struct InputFile {
  std::string key, path, sha256;
};

struct Problem {
  std::string name;
  std::string description;  ///< the optional `description` / `comment` text
  std::string preset = "default";
  std::string epoch_text;
  SimulationSetup flight;
  bool inclination_was_sso = false;
  std::optional<double> ltan_h;
  /// The local time as the file gave it: "orbit.ltan_h" or "orbit.ltdn_h" and its value, h.
  std::string local_time_key;
  double local_time_given_h = 0;
  std::vector<TrackerEntry> trackers;
  /// `stars.catalogue` (docs/model.md 21): "bsc5" or the CSV file's path, as resolved
  /// (absolute); empty when no tracker has the star test.
  std::string star_catalogue;
  std::vector<DeviceEntry> devices;  ///< the `devices` list; empty: none
  std::optional<Spacecraft> spacecraft;
  /// orbit.oem_file / attitude.aem_file as absolute paths ("" when not used): the flight's
  /// orbit_table and attitude_table were read from them (docs/ccsds.md).
  std::string oem_path, aem_path;
  /// Every file read besides the problem's own text, in the order of the keys above.
  std::vector<InputFile> input_files;
  SeparationConstraints constraints;
  /// Requirements on measured quantities (constraints.max_outage_s, min_t_rel, ...): the
  /// search keeps them as constraints; evaluate reports each one's margin.
  std::vector<Requirement> requirements;
  std::vector<ObjectiveTerm> objective;
  SearchSettings optimizer;  ///< the `optimizer` block (x in deg: xtol, initial_step)
  /// With attitude.slew: the turns the slews take (summarize_slews, worked out at load:
  /// what check and evaluate print about them).
  std::optional<SlewSummary> slews;
  /// Inputs that are valid but almost surely not meant, each starting with its key path
  /// (problem_warnings); every command prints them, `--strict` refuses them.
  std::vector<std::string> warnings;
  /// What the loader chose for the user (a tracker's start point, ...), each starting with
  /// its key path: printed as notes, never refused.
  std::vector<std::string> notes;

  /// The trackers as flown: each one obstructed by the structure (Tracker::obstructed)
  /// delivers at no step.
  std::vector<Tracker> tracker_list() const;
  /// The devices as evaluated.
  std::vector<Device> device_list() const;
};

/// The sky a tracker may point at that is inside its region and clear of the structure,
/// deg^2: the region less the obstructed directions (clear_part, region.hpp: traced on a
/// `grid_deg` grid, CGAL Boolean set operations); the region's sky without a mesh.
double free_of_structure_deg2(const TrackerEntry& entry, double grid_deg = 1.0);

/// One geometric constraint of the search at the problem's placement: a head or device
/// inside its region, two heads' separation, a head's clearance of the structure, a
/// device's separation from the heads. `evaluate` prints each like a requirement.
struct GeometryCheck {
  std::string key;    ///< the key that sets it: "trackers.0.region", ...
  std::string what;   ///< "ST1 inside its region", "ST1-ST2 at least 40 deg apart"
  double value_deg;   ///< what it measures: the separation, the clearance, ...
  double margin_deg;  ///< by how much it is met (>= 0) or violated (< 0), deg
};

/// Every geometric constraint of the search at the problem's placement, in the order:
/// regions, separations, structure, devices.
std::vector<GeometryCheck> geometry_checks(const Problem& problem);

/// The warnings of a loaded problem (load_problem fills Problem::warnings with them): a
/// step longer than 1/20 of the orbit, a window shorter than one orbit, angles that look
/// like radians (an exclusion under 2 deg, an inclination in (0, 3.2) deg), a fixed
/// tracker outside its own region, a weight whose sign rewards a worse outcome, a region
/// edge spanning more than 180 deg of azimuth.
std::vector<std::string> problem_warnings(const Problem& problem);

/// A local time of day in hours as "hh:mm" (10.5 -> "10:30", 10.3 -> "10:18"), as every
/// echo of orbit.ltan_h / ltdn_h prints it beside the decimal.
std::string clock_time(double hours);

/// The name of `allowed` nearest to `name` (a small edit distance, or `name` a prefix of
/// it), "" when none is near: the did-you-mean of the error messages.
std::string closest_name(std::string_view name, const std::vector<std::string>& allowed);

/// What an input may cost before any work starts (docs/reliability.md); the
/// command line raises them with --max-input-mib and --max-steps.
struct InputLimits {
  std::size_t max_file_bytes = 16u << 20;  ///< a problem, suite or result file
  int max_nesting = 64;  ///< JSON depth (the JSON library's copy and dump recurse)
  /// steps x replications: a guard on run time (about 3 min of `evaluate` on two
  /// cores), not on memory: histories past the cache budget stream in tiles.
  double max_steps = 4e9;
  /// What one output may hold in memory before it is written (a timeline's rows, a
  /// sweep's records), bytes: estimated before the run, refused above it.
  double max_memory_bytes = 8.0 * 1024 * 1024 * 1024;
};

/// The index of the tracker named `name`; an InputError under `option` lists the
/// names there are when none is.
std::size_t tracker_index(const Problem& problem, const std::string& name,
                          const std::string& option);

/// The index of the device named `name`; an InputError under `option` lists the names
/// there are when none is.
std::size_t device_index(const Problem& problem, const std::string& name,
                         const std::string& option);

/// Loads and validates a problem from parsed JSON. Throws InputError naming
/// the key path, the value and what was expected.
/// `base_directory`: where relative file paths in it (spacecraft.mesh) are taken from,
/// the problem file's folder; "" for the working directory.
Problem load_problem(const nlohmann::json& document, const InputLimits& limits = {},
                     const std::string& base_directory = "");

/// The problem with every default filled in and "sso" and `ltan_h` resolved
/// (the node and the inclination as numbers), in the file's units.
nlohmann::json resolved_json(const Problem& problem);

/// SHA-256 (hex) of what the problem computes from: its resolved form and the contents
/// of every file it read (InputFile). A checkpoint or a sweep's record is reused only
/// under the same fingerprint, so a changed mesh, OEM or AEM is not taken for the old
/// one. Without files: the hash of resolved_json(problem).dump() alone.
std::string problem_fingerprint(const Problem& problem);

/// x, or the decimal of at most 12 significant digits within 4 units in the last place
/// of it: 29.999999999999996 (30 deg through radians and back) is written 30, a number
/// that needs all its digits is left alone.
double tidy_number(double x);
/// tidy_number on every floating-point number of `j` (resolved_json applies it).
void tidy_numbers(nlohmann::json& j);

/// Parses JSON text with a size and nesting limit; throws InputError("", ...)
/// with the line and column of a syntax error.
/// Throws InputError when `text`'s JSON nests arrays and objects deeper than max_depth
/// (brackets inside strings are text), saying where: before a parser or a copy recurses
/// into it.
void check_json_nesting(const std::string& text, const std::string& what, int max_depth);
nlohmann::json parse_json_text(const std::string& text, const std::string& what,
                               const InputLimits& limits = {});

}  // namespace stplace
