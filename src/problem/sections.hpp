#pragma once
// The problem file's sections (docs/problem-files.md), one file each: section_<name>.cpp
// reads its blocks into a Problem (read_*), writes them back with every default filled in
// (write_*: resolved_json's pieces) and adds the warnings it can tell (warn_*:
// problem_warnings' pieces, in the order they are printed). load_problem and resolved_json
// (problem.cpp) call them in the file's order. Private to the problem layer.
#include <string>
#include <vector>

#include "stplace/problem/json_reader.hpp"
#include "stplace/problem/problem.hpp"

namespace stplace {

/// What the `preset` key changes before the sections are read.
struct Preset {
  SunModel sun = SunModel::almanac;
  bool j2_mean_motion = true;
  bool sun_blinding_in_eclipse = false;
};

// section_orbit.cpp: `constants`, `models`, `orbit`.
void read_constants(const json* value, Constants& c);
void read_models(const json* value, const Preset& preset, Problem& p);
void read_orbit(const json* value, Problem& p, const std::string& base_directory,
                const InputLimits& limits);
void write_orbit(const Problem& p, json& j);
void warn_orbit(const Problem& p, std::vector<std::string>& w);
std::string eclipse_name(EclipseModel model);

// section_simulation.cpp: `simulation`, and the tables' cover of every step flown.
void read_simulation(const json* value, Problem& p, const InputLimits& limits);
void check_tables_cover(const Problem& p);
void write_simulation(const Problem& p, json& j);
void warn_simulation(const Problem& p, std::vector<std::string>& w);

// section_attitude.cpp: `attitude`.
void read_attitude(const json* value, Problem& p, const std::string& base_directory,
                   const InputLimits& limits);
void write_attitude(const Problem& p, json& j);

// section_trackers.cpp: `trackers`.
void read_trackers(const json* value, Problem& p);
void write_trackers(const Problem& p, json& j);
void warn_trackers(const Problem& p, std::vector<std::string>& w);

// section_spacecraft.cpp: `spacecraft` (after the trackers: each one's view of the mesh).
void read_spacecraft(const json* value, Problem& p, const std::string& base_directory,
                     const InputLimits& limits);
void write_spacecraft(const Problem& p, json& j);

// section_stars.cpp: `stars` (after the trackers: each star test's field of the catalogue).
void read_stars(const json* value, Problem& p, const std::string& base_directory);
void write_stars(const Problem& p, json& j);

// section_goals.cpp: `accuracy`, `constraints`, `objective`.
void read_accuracy(const json* value, Problem& p);
void read_constraints(const json* value, Problem& p);
void read_objective(const json* value, Problem& p);
void write_goals(const Problem& p, json& j);
void warn_goals(const Problem& p, std::vector<std::string>& w);

// section_optimizer.cpp: `optimizer`.
void read_optimizer(const json* value, Problem& p);
void write_optimizer(const Problem& p, json& j);

// problem.cpp: what the sections share.
/// A file named by the problem, relative to the problem file's folder, made absolute.
std::string resolve_path(const std::string& given, const std::string& base_directory);
/// A number in a warning: six significant digits, no trailing zeros (600, 5676.98).
std::string warning_number(double x);
/// [x, y, z].
json vector_json(Vec3 v);

}  // namespace stplace
