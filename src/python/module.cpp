// stplace._stplace: the library's commands for Python (pybind11). The package
// python/stplace/__init__.py wraps it; results are the command line's --json documents
// (output/commands.hpp) turned into Python objects, maps and timelines into NumPy arrays.
// The GIL is released while the library computes; an optimisation polls Ctrl-C from its
// progress callback and stops cleanly.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stplace/app/commands.hpp"
#include "stplace/app/figures.hpp"
#include "stplace/app/sweep.hpp"
#include "stplace/core/error.hpp"
#include "stplace/core/version.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/output/drawing.hpp"
#include "stplace/output/figures.hpp"
#include "stplace/output/map_report.hpp"
#include "stplace/output/study_report.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/simulation/simulation.hpp"

namespace py = pybind11;
using nlohmann::json;
using namespace stplace;

namespace {

PyObject* g_input_error = nullptr;  // stplace.InputError, made once at import

// A JSON document as Python objects, key order kept. NaN and infinities become None,
// as the command line's --json prints them (null), so the two compare equal.
py::object to_python(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return py::none();
    case json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case json::value_t::number_float: {
      const double x = j.get<double>();
      return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none());
    }
    case json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case json::value_t::array: {
      py::list list;
      for (const json& item : j) list.append(to_python(item));
      return list;
    }
    case json::value_t::object: {
      py::dict dict;
      for (auto it = j.begin(); it != j.end(); ++it)
        dict[py::str(it.key())] = to_python(it.value());
      return dict;
    }
    default:
      return py::none();
  }
}

// A JSON array of numbers (null: NaN) as a float64 array.
py::array_t<double> to_array(const json& values) {
  py::array_t<double> a(static_cast<py::ssize_t>(values.size()));
  double* out = a.mutable_data();
  for (std::size_t i = 0; i < values.size(); ++i)
    out[i] = values[i].is_number() ? values[i].get<double>() : std::nan("");
  return a;
}

// A map layer stored [i_az * n_el + i_el] as a 2-D array [i_el, i_az]: rows are
// elevations, so pcolormesh(az, el, layer) and imshow(origin="lower") draw it upright.
py::array_t<double> to_grid(const json& values, std::size_t n_az, std::size_t n_el) {
  py::array_t<double> a({static_cast<py::ssize_t>(n_el), static_cast<py::ssize_t>(n_az)});
  auto g = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n_az; ++i)
    for (std::size_t k = 0; k < n_el; ++k) {
      const json& v = values[i * n_el + k];
      g(static_cast<py::ssize_t>(k), static_cast<py::ssize_t>(i)) =
          v.is_number() ? v.get<double>() : std::nan("");
    }
  return a;
}

py::object map_to_python(const json& j) {
  const std::size_t n_az = j["az_deg"].size(), n_el = j["el_deg"].size();
  py::dict d;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    if (key == "layout") continue;  // the NumPy layout is [i_el, i_az], said in the docs
    if (key == "az_deg" || key == "el_deg")
      d[py::str(key)] = to_array(it.value());
    else if (it.value().is_array() && it.value().size() == n_az * n_el && n_az * n_el > 0) {
      py::array_t<double> grid = to_grid(it.value(), n_az, n_el);
      d[py::str(key)] = key == "obstructed" ? py::object(grid.attr("astype")("bool")) : grid;
    } else
      d[py::str(key)] = to_python(it.value());
  }
  return d;
}

struct Loaded {
  LoadedProblem loaded;
};

std::shared_ptr<Loaded> load(const std::string& text, const std::string& source,
                             const std::vector<std::string>& overrides,
                             const std::string& base_directory, bool strict, double max_steps) {
  InputLimits limits;
  if (max_steps > 0) limits.max_steps = max_steps;
  auto l = std::make_shared<Loaded>();
  {
    py::gil_scoped_release release;  // a mesh can take a moment
    l->loaded = load_problem_text(text, source, overrides, base_directory, limits);
  }
  if (strict) refuse_warnings(l->loaded.problem);
  return l;
}

std::vector<std::string> tracker_names(const Loaded& l) {
  std::vector<std::string> names;
  for (const TrackerEntry& t : l.loaded.problem.trackers) names.push_back(t.tracker.name);
  return names;
}

// (result document, the evaluation's own warnings)
py::tuple evaluate(const Loaded& l, bool reference, int threads) {
  json j;
  std::vector<std::string> seen;
  {
    py::gil_scoped_release release;
    const EvaluateOutcome o = evaluate_loaded(l.loaded, reference, threads);
    j = evaluate_result_json(l.loaded, o);
    seen = o.warnings;
  }
  return py::make_tuple(to_python(j), seen);
}

py::object map(const Loaded& l, const std::string& tracker, const std::string& what,
               const std::string& gain_term, double grid_deg,
               std::optional<std::pair<double, double>> az_deg,
               std::optional<std::pair<double, double>> el_deg, int threads,
               const std::string& svg_path, std::optional<std::vector<double>> levels,
               const std::string& device) {
  MapOptions m;
  m.tracker = tracker;
  m.device = device;
  m.what = what;
  m.gain_term = gain_term;
  m.grid_deg = grid_deg;
  m.az_deg = az_deg;
  m.el_deg = el_deg;
  json j;
  {
    py::gil_scoped_release release;
    const MapOutcome out = map_loaded(l.loaded, m, threads);
    j = map_result_json(l.loaded, out);
    if (!svg_path.empty()) {
      const std::vector<double> lv = levels ? *levels : default_map_levels(out.what);
      write_file_atomically(svg_path, map_svg(l.loaded, out, lv));
    }
  }
  return map_to_python(j);
}

// The timeline's columns as {name: array}, straight from timeline_table: float64 (the
// CSV digits' values, flags 0 and 1, no knowledge as inf), the mode as an array of str.
py::object table_to_python(const TimelineTable& t) {
  py::module_ np = py::module_::import("numpy");
  py::dict d;
  for (std::size_t c = 0; c < t.names.size(); ++c) {
    if (!t.texts[c].empty()) {
      py::list cells;
      for (const std::string& s : t.texts[c]) cells.append(py::str(s));
      d[py::str(t.names[c])] = np.attr("array")(cells);
      continue;
    }
    py::array_t<double> a(static_cast<py::ssize_t>(t.numbers[c].size()));
    std::copy(t.numbers[c].begin(), t.numbers[c].end(), a.mutable_data());
    d[py::str(t.names[c])] = a;
  }
  return d;
}

py::object timeline(const Loaded& l, const std::string& svg_path, double orbits,
                    const std::string& oem_path, const std::string& aem_path) {
  TimelineTable table;
  {
    py::gil_scoped_release release;
    check_timeline_memory(l.loaded.problem, true, InputLimits{});
    table = timeline_result_table(l.loaded);
    if (!oem_path.empty()) write_file_atomically(oem_path, replay_oem(l.loaded.problem));
    if (!aem_path.empty()) write_file_atomically(aem_path, replay_aem(l.loaded.problem));
    if (!svg_path.empty()) {
      const double period = summarize_orbit(l.loaded.problem.flight).keplerian_period_s;
      write_file_atomically(svg_path, timeline_strip(l.loaded.problem, orbits * period));
    }
  }
  return table_to_python(table);
}

// (result document, stopped by Ctrl-C). `save_problem`: where to write the user's
// document with the best placement (--save-problem), `report`: the HTML report.
// `with_costs`: each requirement's cost (--requirement-costs).
// `progress(evaluations, max_evals, best_objective or None)` is called after every
// evaluation, at most every `progress_interval_s` unless it is the last; its exceptions
// stop the search and are raised here.
py::tuple optimize(const Loaded& l, int threads, const py::object& progress,
                   double progress_interval_s, double cache_mib, const std::string& report_path,
                   const std::string& save_problem_path, bool with_costs) {
  std::atomic<bool> stop{false};
  bool interrupted_by_signal = false;
  std::exception_ptr callback_error;
  const auto start = std::chrono::steady_clock::now();
  auto last = start - std::chrono::hours(1);
  const ProgressFunction on_evaluation = [&](const SearchResult& r, int max_evals) {
    const auto now = std::chrono::steady_clock::now();
    const bool due = std::chrono::duration<double>(now - last).count() >= progress_interval_s ||
                     r.evaluations >= max_evals;
    py::gil_scoped_acquire acquire;
    // Ctrl-C: Python's handler only sets a flag; looking at it needs the GIL.
    if (PyErr_CheckSignals() != 0) {
      PyErr_Clear();
      interrupted_by_signal = true;
      stop = true;
      return;
    }
    if (progress.is_none() || !due || callback_error) return;
    last = now;
    try {
      progress(
          r.evaluations, max_evals,
          r.found_feasible ? py::object(py::float_(r.best_objective)) : py::object(py::none()));
    } catch (py::error_already_set&) {
      callback_error = std::current_exception();
      stop = true;
    }
  };
  json j;
  {
    py::gil_scoped_release release;
    // As the command line: a requirement that cannot be met even alone is dropped from
    // the search and said (in the result's warnings and requirements_dropped).
    const std::vector<RequirementBound> bounds = bound_requirements(l.loaded.problem, threads);
    std::vector<RequirementBound> dropped;
    for (const RequirementBound& b : bounds)
      if (!b.reachable) dropped.push_back(b);
    const Problem searched =
        dropped.empty() ? l.loaded.problem : without_unreachable(l.loaded.problem, bounds);
    const ExecutionContext run = ExecutionContext(threads).with_stop(&stop).with_cache_bytes(
        static_cast<std::size_t>(cache_mib * 1024.0 * 1024.0));
    const StudyResult study = optimize_placement(searched, run, on_evaluation);
    j = optimize_result_json(l.loaded, study);
    if (with_costs && !searched.requirements.empty() && !study.search.interrupted)
      j["requirement_costs"] =
          requirement_table_json(searched, study, requirement_costs(searched, run));
    if (!dropped.empty()) {
      j["requirements_dropped"] =
          dropped_requirements_json(l.loaded.problem, dropped, study.validation);
      for (const RequirementBound& b : dropped)
        j["warnings"].push_back(unreachable_text(l.loaded.problem, b) +
                                "; the search went on without it");
    }
    if (!save_problem_path.empty())
      write_file_atomically(save_problem_path,
                            saved_problem_text(l.loaded, study, save_problem_path));
    if (!report_path.empty()) write_file_atomically(report_path, study_report(j, threads));
  }
  if (callback_error) std::rethrow_exception(callback_error);
  return py::make_tuple(to_python(j), interrupted_by_signal);
}

// A sweep (sweep.hpp) from its JSON text: runs what `out` does not hold yet, writes the
// files, returns (summary.json as a dict, every record as a list of dicts, stopped by Ctrl-C).
py::tuple sweep(const std::string& text, const std::string& name, const std::string& folder,
                const std::string& out, int threads) {
  const InputLimits limits;
  SweepSpec spec;
  SweepOutcome outcome;
  json summary;
  bool interrupted_by_signal = false;
  std::atomic<bool> stop{false};
  {
    py::gil_scoped_release release;
    spec = load_sweep(parse_json_text(text, name, limits), folder, limits);
    const SweepExecutor here = [&](const std::vector<SweepCase>& pending,
                                   const std::function<void(const json&)>& finished) {
      for (const SweepCase& c : pending) {
        {
          py::gil_scoped_acquire acquire;
          if (PyErr_CheckSignals() != 0) {
            PyErr_Clear();
            interrupted_by_signal = true;
          }
        }
        if (interrupted_by_signal) break;
        finished(run_sweep_case(spec, c, threads));
      }
    };
    outcome = run_sweep(spec, out, threads, &stop, here);
    summary = write_sweep_outputs(spec, outcome, out);
  }
  py::list records;
  for (const json& r : outcome.records) records.append(to_python(r));
  return py::make_tuple(to_python(summary), records, interrupted_by_signal);
}

}  // namespace

namespace {

// stplace.InputError (a ValueError with key_path and message), and the translation of
// the library's InputError into it.
void register_input_error(py::module_& m) {
  g_input_error = PyErr_NewExceptionWithDoc(
      "stplace.InputError",
      "A problem, an override or an argument that stplace refuses. `key_path` names the "
      "key (\"trackers.1.az_deg\", or an argument: \"what=\"), `message` says what is wrong and "
      "what was "
      "expected; str() is both, as the command line prints it.",
      PyExc_ValueError, nullptr);
  m.attr("InputError") = py::handle(g_input_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      std::string what = e.what();
      std::string key = e.key_path();
      const std::string message =
          !key.empty() && what.rfind(key + ": ", 0) == 0 ? what.substr(key.size() + 2) : what;
      // The command line's option is a keyword argument here: --gain-term is gain_term=.
      if (key.rfind("--", 0) == 0) {
        key = key == "--max-input-mib" ? "max_mib" : key.substr(2);
        for (char& c : key)
          if (c == '-') c = '_';
        key += "=";
        what = key + ": " + message;
      }
      py::object error = py::reinterpret_borrow<py::object>(g_input_error)(what);
      error.attr("key_path") = key;
      error.attr("message") = message;
      PyErr_SetObject(g_input_error, error.ptr());
    }
  });
}

}  // namespace

PYBIND11_MODULE(_stplace, m) {
  m.doc() = "stplace's library for Python; use the package `stplace`, which wraps it.";
  m.attr("__version__") = version();

  register_input_error(m);

  m.def(
      "read_text_file",
      [](const std::string& path, double max_mib) {
        if (!(max_mib >= 0.001 && max_mib <= 4096))  // as --max-input-mib
          throw std::invalid_argument("max_mib: must be in [0.001, 4096], got " +
                                      std::to_string(max_mib));
        return read_text_file(path, static_cast<std::size_t>(max_mib * 1048576.0));
      },
      py::arg("path"), py::arg("max_mib") = 16.0);

  py::class_<Loaded, std::shared_ptr<Loaded>>(m, "LoadedProblem")
      .def_property_readonly("tracker_names", &tracker_names)
      .def_property_readonly("warnings", [](const Loaded& l) { return l.loaded.problem.warnings; })
      .def_property_readonly("notes", [](const Loaded& l) { return l.loaded.problem.notes; })
      .def_property_readonly("document",
                             [](const Loaded& l) { return to_python(l.loaded.document); })
      .def("resolved", [](const Loaded& l) { return to_python(resolved_json(l.loaded.problem)); })
      .def("check",
           [](const Loaded& l, bool resolved) {
             json j;
             {
               py::gil_scoped_release release;
               const SunSides sides = sun_sides(l.loaded.problem, 0);
               j = check_result_json(l.loaded, resolved, &sides);
             }
             return to_python(j);
           })
      .def("evaluate", &evaluate)
      .def("map", &map)
      .def("timeline", &timeline)
      .def("intervals",
           [](const Loaded& l) {
             json j;
             {
               py::gil_scoped_release release;
               j = intervals_json(l.loaded.problem, timeline_intervals(l.loaded.problem));
               j["provenance"] = provenance_json(l.loaded.provenance, l.loaded.problem);
             }
             return to_python(j);
           })
      .def("draw", [](const Loaded& l) { return draw_spacecraft(l.loaded.problem); })
      .def("optimize", &optimize);
  m.def("load", &load);
  m.def("sweep", &sweep);
  m.def("optimizer_overrides",
        [](const std::string& algorithm, long long max_evals, long long starts, long long seed) {
          OptimizeSettings s;
          s.algorithm = algorithm;
          s.max_evals = max_evals;
          s.starts = starts;
          s.seed = seed;
          return optimizer_overrides(s);
        });
}
