// stplace sweep: cases of a design study, journalled, run, summarised (sweep.hpp).
#include "stplace/app/sweep.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "stplace/core/error.hpp"
#include "stplace/model/rng.hpp"
#include "stplace/output/plot.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/problem/json_reader.hpp"
#include "stplace/problem/overrides.hpp"

#include <unistd.h>

namespace stplace {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxCases = 1000000;
// What a case's record costs, bytes: held in memory (its JSON tree, in the journal's map
// and in the outcome) and written (a line of cases.jsonl, of cases.csv, of index.html).
// Measured on the shipped sweeps (about 0.7 kB of JSON text a record), rounded up.
constexpr double kRecordMemoryBytes = 6000.0;
constexpr double kRecordFileBytes = 2000.0;

std::string gib(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f GiB", bytes / 1073741824.0);
  return text;
}

SweepAxis read_axis(const json& value, const std::string& path, bool& any_range) {
  const ObjectReader r(value, path, {"name", "key", "keys", "values", "range", "integer"});
  SweepAxis a;
  r.exclusive("key", "keys");
  if (const json* key = r.find("key")) {
    a.keys.push_back(as_string(*key, r.path_of("key")));
  } else if (const json* keys = r.find("keys")) {
    if (!keys->is_array() || keys->empty())
      throw InputError(r.path_of("keys"),
                       "expected a non-empty list of key paths, got " + show(*keys));
    for (std::size_t i = 0; i < keys->size(); ++i)
      a.keys.push_back(as_string((*keys)[i], join_path(r.path_of("keys"), i)));
  } else {
    throw InputError(r.path_of("key"), "missing: the key path the axis sets (or keys: [...])");
  }
  for (const std::string& k : a.keys)
    if (k.empty() || k.find('=') != std::string::npos)
      throw InputError(r.path_of(a.keys.size() == 1 ? "key" : "keys"),
                       "expected a key path like orbit.ltan_h, got " + show(json(k)));
  a.name = r.string("name", a.keys.front());
  r.exclusive("values", "range");
  if (const json* values = r.find("values")) {
    if (!values->is_array() || values->empty())
      throw InputError(r.path_of("values"),
                       "expected a non-empty list of values, got " + show(*values));
    a.values.assign(values->begin(), values->end());
  } else if (const json* range = r.find("range")) {
    if (!range->is_array() || range->size() != 2)
      throw InputError(r.path_of("range"), "expected [low, high], got " + show(*range));
    a.lo = as_number((*range)[0], join_path(r.path_of("range"), std::size_t{0}), Range::any());
    a.hi = as_number((*range)[1], join_path(r.path_of("range"), std::size_t{1}), Range::any());
    if (!(a.hi > a.lo))
      throw InputError(r.path_of("range"), "expected low < high, got " + show(*range));
    // A width no double holds would sample NaN, which JSON writes as null (the key gone).
    if (!std::isfinite(a.hi - a.lo))
      throw InputError(
          r.path_of("range"),
          "the range " + show(*range) + " is wider than a double holds; give a narrower one");
    a.has_range = true;
    any_range = true;
  } else {
    throw InputError(r.path_of("values"),
                     "missing: the axis's values (or a range for a Latin "
                     "hypercube)");
  }
  a.integer = r.boolean("integer", false);
  constexpr double kExactIntegers = 9007199254740992.0;  // 2^53: beyond it, not every integer
  if (a.integer && a.has_range && (a.lo < -kExactIntegers || a.hi > kExactIntegers))
    throw InputError(r.path_of("range"),
                     "an integer axis' range must lie within +-2^53 "
                     "(9007199254740992), where every integer is a double");
  return a;
}

// A value as the sweep's files show it: a number, or its JSON text.
std::string value_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// The numbers that summarise a case, named for the CSV and the plots.
json case_measures(const json& result, bool optimized) {
  json m = json::object();
  const json& figures = optimized ? result["validation"] : result;
  m["objective"] = result["objective"];
  if (optimized) m["validation_objective"] = figures["objective"];
  for (const json& t : figures["trackers"]) m["t_rel_" + t["name"].get<std::string>()] = t["t_rel"];
  const json& joint = figures["joint"];
  for (std::size_t i = 0; i < joint["at_least"].size(); ++i)
    m["at_least_" + std::to_string(i + 1)] = joint["at_least"][i];
  for (std::size_t i = 0; i < joint["outages"].size(); ++i)
    m["longest_outage_" + std::to_string(i + 1) + "_s"] = joint["outages"][i]["longest_s"];
  if (figures.contains(
          "devices"))  // docs/model.md 17: "<device>.<field>", as the objective names them
    for (const json& d : figures["devices"]) {
      const std::string name = d["name"].get<std::string>();
      for (const char* field : {"sun_free", "earth_view_factor", "linked", "contacts_per_orbit",
                                "longest_gap_s", "power_factor"})
        if (d.contains(field)) m[name + "." + field] = d[field];
    }
  // Whether every requirement holds: the search's own verdict when optimising (in-sample,
  // like objective), each requirement's when evaluating.
  if (result.contains("requirements_met")) {
    m["requirements_met"] = result["requirements_met"];
  } else if (result.contains("requirements") && !result["requirements"].empty()) {
    bool met = true;
    for (const json& q : result["requirements"]) met = met && q.value("met", false);
    m["requirements_met"] = met;
  }
  if (optimized) m["evaluations"] = result["evaluations"];
  return m;
}

json placement_of(const json& result) {
  json p = json::object();
  for (const json& t : result["trackers"])
    p[t["name"].get<std::string>()] = {{"az_deg", t["az_deg"]}, {"el_deg", t["el_deg"]}};
  if (result.contains("devices"))
    for (const json& d : result["devices"])
      p[d["name"].get<std::string>()] = {{"az_deg", d["az_deg"]}, {"el_deg", d["el_deg"]}};
  return p;
}

// The sweep's `axes`: each read, their names and keys each given once.
void read_axes(const ObjectReader& root, SweepSpec& s) {
  const json& axes = root.require("axes");
  if (!axes.is_array() || axes.empty())
    throw InputError("axes", "expected a non-empty list of axes, got " + show(axes));
  bool any_range = false;
  for (std::size_t i = 0; i < axes.size(); ++i)
    s.axes.push_back(read_axis(axes[i], join_path("axes", i), any_range));
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.axes.size(); ++i)
    if (!names.insert(s.axes[i].name).second)
      throw InputError(join_path(join_path("axes", i), "name"),
                       "two axes are named " + show(json(s.axes[i].name)));
  // One key on two axes: the later axis would overwrite the earlier one in every case.
  std::map<std::string, std::size_t> axis_of_key;
  for (std::size_t i = 0; i < s.axes.size(); ++i)
    for (const std::string& key : s.axes[i].keys) {
      const auto [it, added] = axis_of_key.try_emplace(key, i);
      if (!added && it->second != i)
        throw InputError(join_path("axes", i),
                         "sets " + key + ", which axes." + std::to_string(it->second) +
                             " sets too: the later axis would overwrite the earlier one in "
                             "every case; give each key one axis");
      if (!added) throw InputError(join_path("axes", i), "names " + key + " twice in its keys");
    }
}

// The sweep's `design` (a factorial of the axes' values, or a Latin hypercube over their
// ranges), and its cases' cost in memory against the limit.
void read_design(const ObjectReader& root, SweepSpec& s) {
  const InputLimits& limits = s.limits;
  const json* design = root.find("design");
  if (design && design->is_object()) {
    const ObjectReader d(*design, "design", {"latin_hypercube"});
    const ObjectReader lh(d.require("latin_hypercube"), "design.latin_hypercube",
                          {"samples", "seed"});
    s.latin_hypercube = true;
    s.samples = static_cast<std::size_t>(lh.integer("samples", 10, 1, kMaxCases));
    s.seed = static_cast<std::uint64_t>(lh.integer("seed", 1, 0, 1LL << 62));
    for (std::size_t i = 0; i < s.axes.size(); ++i)
      if (!s.axes[i].has_range)
        throw InputError(join_path(join_path("axes", i), "range"),
                         "a Latin hypercube samples ranges: give [low, high] instead of values");
  } else {
    if (design && !(design->is_string() && design->get<std::string>() == "factorial"))
      throw InputError("design",
                       "expected \"factorial\" or {\"latin_hypercube\": {\"samples\": "
                       "N, \"seed\": S}}, got " +
                           show(*design));
    for (std::size_t i = 0; i < s.axes.size(); ++i)
      if (s.axes[i].has_range)
        throw InputError(join_path(join_path("axes", i), "range"),
                         "a factorial design takes listed values; a range needs design "
                         "{\"latin_hypercube\": {...}}");
    double cases = 1;
    for (const SweepAxis& a : s.axes) cases *= static_cast<double>(a.values.size());
    if (cases > static_cast<double>(kMaxCases))
      throw InputError(
          "axes", "the factorial has " + std::to_string(cases) + " cases; the limit is 1000000");
  }
  double planned = static_cast<double>(s.samples);  // the Latin hypercube's, or:
  if (!s.latin_hypercube) {
    planned = 1;
    for (const SweepAxis& a : s.axes) planned *= static_cast<double>(a.values.size());
  }
  if (planned * kRecordMemoryBytes > limits.max_memory_bytes)
    throw InputError("axes", "the sweep's " + std::to_string(static_cast<long long>(planned)) +
                                 " cases would hold about " + gib(planned * kRecordMemoryBytes) +
                                 " of records in memory (the limit is " +
                                 gib(limits.max_memory_bytes) +
                                 "): split the study, or raise the limit with --max-memory-gib N");
}

// What every case shares (study_sha256): the base problem's text, set, run, optimize.
std::string study_fingerprint(const SweepSpec& s) {
  const json shared = {{"problem_text_sha256", sha256_hex(s.problem_text)},
                       {"set", s.fixed_overrides},
                       {"run", s.optimize ? "optimize" : "evaluate"},
                       {"optimize",
                        {{"algorithm", s.settings.algorithm},
                         {"max_evals", s.settings.max_evals},
                         {"starts", s.settings.starts},
                         {"seed", s.settings.seed}}}};
  return sha256_hex(shared.dump());
}

}  // namespace

SweepSpec load_sweep(const json& document, const std::string& sweep_directory,
                     const InputLimits& limits) {
  const ObjectReader root(
      document, "",
      {"name", "comment", "description", "problem", "set", "axes", "design", "run", "optimize"});
  SweepSpec s;
  s.limits = limits;
  s.name = root.string("name", "");
  const std::string given = as_string(root.require("problem"), "problem");
  fs::path path(given);
  if (path.is_relative() && !sweep_directory.empty()) path = fs::path(sweep_directory) / path;
  s.problem_path = path.lexically_normal().string();
  try {
    s.problem_text = read_text_file(s.problem_path, limits.max_file_bytes);
  } catch (const InputError& e) {
    throw InputError("problem", e.what());
  }
  if (const json* set = root.find("set")) {
    if (!set->is_object()) throw InputError("set", "expected {\"key.path\": value, ...}");
    for (auto it = set->begin(); it != set->end(); ++it)
      s.fixed_overrides.push_back(it.key() + "=" + it.value().dump());
  }
  read_axes(root, s);
  read_design(root, s);
  s.optimize = root.choice("run", "evaluate", {"evaluate", "optimize"}) == "optimize";
  if (const json* o = root.find("optimize")) {
    const ObjectReader r(*o, "optimize", {"algorithm", "max_evals", "starts", "seed"});
    s.settings.algorithm = r.string("algorithm", "");
    s.settings.max_evals = r.integer("max_evals", 0, 1, 100000000);
    s.settings.starts = r.integer("starts", 0, 1, 100000);
    s.settings.seed = r.integer("seed", -1, 0, 1LL << 62);
    if (!s.optimize)
      throw InputError("optimize", "has no effect with run \"evaluate\" (set run: \"optimize\")");
  }
  s.fingerprint = study_fingerprint(s);
  // Every case must at least parse: the first one is loaded here, so a key path that does
  // not exist fails before anything runs.
  const SweepCase first = sweep_cases(s).front();
  load_problem_text(s.problem_text, s.problem_path, first.overrides,
                    fs::path(s.problem_path).parent_path().string(), s.limits);
  return s;
}

std::vector<SweepCase> sweep_cases(const SweepSpec& s) {
  std::vector<SweepCase> cases;
  const std::size_t n_axes = s.axes.size();
  std::vector<std::vector<json>> values(n_axes);
  std::size_t count = 1;
  if (s.latin_hypercube) {
    count = s.samples;
    // Each axis: the N strata in a random order, a uniform point in each (McKay, Beckman
    // and Conover 1979), from its own Philox stream.
    for (std::size_t a = 0; a < n_axes; ++a) {
      RandomStream random(s.seed, a);
      std::vector<std::size_t> order(count);
      for (std::size_t i = 0; i < count; ++i) order[i] = i;
      for (std::size_t i = count; i-- > 1;) {  // Fisher-Yates
        const auto j = static_cast<std::size_t>(random.uniform() * static_cast<double>(i + 1));
        std::swap(order[i], order[std::min(j, i)]);
      }
      const SweepAxis& axis = s.axes[a];
      for (std::size_t i = 0; i < count; ++i) {
        const double u =
            (static_cast<double>(order[i]) + random.uniform()) / static_cast<double>(count);
        const double x = axis.lo + (axis.hi - axis.lo) * u;
        values[a].push_back(axis.integer ? json(static_cast<long long>(std::llround(x))) : json(x));
      }
    }
  } else {
    for (const SweepAxis& a : s.axes) count *= a.values.size();
  }
  for (std::size_t i = 0; i < count; ++i) {
    SweepCase c;
    c.index = i;
    c.overrides = s.fixed_overrides;
    std::size_t rest = i;
    std::vector<json> picked(n_axes);
    for (std::size_t a = n_axes; a-- > 0;) {
      if (s.latin_hypercube) {
        picked[a] = values[a][i];
      } else {
        const std::size_t n = s.axes[a].values.size();
        picked[a] = s.axes[a].values[rest % n];
        rest /= n;
      }
    }
    for (std::size_t a = 0; a < n_axes; ++a)
      for (const std::string& key : s.axes[a].keys)
        c.overrides.push_back(key + "=" + picked[a].dump());
    c.values = std::move(picked);
    cases.push_back(std::move(c));
  }
  return cases;
}

json run_sweep_case(const SweepSpec& s, const SweepCase& c, int threads) {
  json record = {{"case", c.index}, {"overrides", c.overrides}, {"study_sha256", s.fingerprint}};
  json values = json::object();
  for (std::size_t a = 0; a < s.axes.size(); ++a) values[s.axes[a].name] = c.values[a];
  record["values"] = values;
  try {
    std::vector<std::string> overrides = c.overrides;
    if (s.optimize)
      for (const std::string& o : optimizer_overrides(s.settings)) overrides.push_back(o);
    const LoadedProblem l =
        load_problem_text(s.problem_text, s.problem_path, overrides,
                          fs::path(s.problem_path).parent_path().string(), s.limits);
    record["problem_sha256"] = problem_fingerprint(l.problem);
    if (!l.problem.input_files.empty()) {
      json files = json::object();
      for (const InputFile& f : l.problem.input_files) files[f.path] = f.sha256;
      record["input_files"] = files;
    }
    if (s.optimize) {
      const StudyResult study = optimize_placement(l.problem, threads);
      json result = optimize_result_json(l, study);
      record["measures"] = case_measures(result, true);
      record["placement"] = placement_of(result);
    } else {
      const json result = evaluate_result_json(l, evaluate_loaded(l, false, threads));
      record["measures"] = case_measures(result, false);
      record["placement"] = placement_of(result);
    }
  } catch (const InputError& e) {
    record["error"] = e.what();
  }
  return record;
}

namespace {

// Why a journal record is not case r["case"] of this sweep as it now stands ("" when it
// is): written by another sweep, by an older one whose axes had other names, or edited.
// A record reused must hold what the sweep's files read of it (values of every axis,
// measures and placement, or an error).
std::string record_mismatch(const json& r, const SweepSpec& s, const std::vector<SweepCase>& cases,
                            std::map<std::string, std::string>& file_hashes) {
  if (!r["case"].is_number_unsigned()) return "its \"case\" is not a case number";
  if (!r.contains("study_sha256"))
    return "it has no study_sha256 (written by an older stplace: run the sweep afresh)";
  if (r["study_sha256"] != s.fingerprint)
    return "it was run from another study: the base problem's text, `set`, `run` or the "
           "optimize settings have changed since";
  const auto index = r["case"].get<std::size_t>();
  if (index >= cases.size())
    return "case " + std::to_string(index) + ", but this sweep has " + std::to_string(cases.size());
  if (!r.contains("overrides") || r["overrides"] != json(cases[index].overrides))
    return "its overrides differ";
  if (!r.contains("values") || !r["values"].is_object()) return "it has no \"values\"";
  for (std::size_t a = 0; a < s.axes.size(); ++a) {
    const std::string& name = s.axes[a].name;
    if (!r["values"].contains(name))
      return "its values name no axis \"" + name + "\" (an axis renamed?)";
    if (r["values"][name] != cases[index].values[a]) return "its value of " + name + " differs";
  }
  const bool measured = r.contains("measures") && r["measures"].is_object() &&
                        r.contains("placement") && r["placement"].is_object();
  if (!measured && !(r.contains("error") && r["error"].is_string()))
    return "it has neither measures and a placement nor an error";
  if (r.contains("input_files")) {  // each file the case read, as it is now
    if (!r["input_files"].is_object()) return "its input_files is not an object";
    for (auto it = r["input_files"].begin(); it != r["input_files"].end(); ++it) {
      auto [known, added] = file_hashes.try_emplace(it.key());
      if (added) {
        try {
          known->second = sha256_hex(read_input_file(it.key(), s.limits.max_file_bytes));
        } catch (const InputError&) {
          known->second = "";
        }
      }
      if (known->second.empty()) return it.key() + ", which it read, cannot be read now";
      if (it.value() != known->second)
        return it.key() + ", which it read, has changed since (its SHA-256 differs)";
    }
  }
  return "";
}

// The results folder, made when missing: a path that is a file, or one that cannot be
// made (read-only, no permission), is the user's --out, named with the reason.
void make_results_folder(const std::string& dir) {
  if (dir.empty()) throw InputError("--out", "is empty: give the results folder");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("--out", dir + " is a file, not a folder: give a folder for the results");
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out", dir + ": cannot make the folder: " + ec.message());
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError("--out", dir + ": cannot write into the folder: " + std::strerror(errno));
}

}  // namespace

SweepOutcome run_sweep(const SweepSpec& s, const std::string& dir, int threads,
                       const std::atomic<bool>* stop, const SweepExecutor& executor) {
  make_results_folder(dir);
  const FolderLock lock(dir);
  const fs::path journal = fs::path(dir) / "cases.jsonl";
  const std::vector<SweepCase> cases = sweep_cases(s);
  std::map<std::size_t, json> done;
  std::map<std::string, std::string> file_hashes;
  bool ends_in_newline = true;
  if (fs::exists(journal)) {
    if (!fs::is_regular_file(journal))
      throw InputError(journal.string(), "is not a regular file; give another --out folder");
    std::ifstream in(journal, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ends_in_newline = text.empty() || text.back() == '\n';
    std::istringstream lines(text);
    std::string line;
    std::size_t number = 0;
    while (std::getline(lines, line)) {
      ++number;
      json r = json::parse(line, nullptr, false);
      // A line cut by a kill does not parse: that case runs again.
      if (r.is_discarded() || !r.is_object() || !r.contains("case")) continue;
      const std::string why = record_mismatch(r, s, cases, file_hashes);
      if (!why.empty())
        throw InputError(journal.string(), "line " + std::to_string(number) +
                                               " is not a case of this sweep (" + why +
                                               "); give another --out folder");
      const auto index = r["case"].get<std::size_t>();  // before r is moved from
      done[index] = std::move(r);
    }
  }
  // The files of the cases still to run must fit on the folder's disk.
  const double needed = static_cast<double>(cases.size() - done.size()) * kRecordFileBytes;
  std::error_code ec;
  const fs::space_info space = fs::space(dir, ec);
  if (!ec && needed > static_cast<double>(space.available))
    throw InputError("--out", dir + ": the sweep's files need about " + gib(needed) +
                                  " and the disk has " + gib(static_cast<double>(space.available)) +
                                  " free; free some space or give another --out folder");
  SweepOutcome out;
  out.planned = cases.size();
  out.reused = done.size();
  std::vector<SweepCase> pending;
  for (const SweepCase& c : cases)
    if (!done.count(c.index)) pending.push_back(c);
  {
    LineJournal append(journal.string(), false);
    if (!ends_in_newline) append.write_line("");  // the cut line's rest on a line of its own
    const auto finished = [&](const json& record) {
      append.write_line(record.dump());
      done[record["case"].get<std::size_t>()] = record;
      ++out.run_now;
    };
    if (executor) {
      executor(pending, finished);
    } else {
      for (const SweepCase& c : pending) {
        if (stop && stop->load()) break;
        finished(run_sweep_case(s, c, threads));
      }
    }
  }
  out.interrupted = done.size() < cases.size();
  for (auto& [index, record] : done) out.records.push_back(record);
  return out;
}

namespace {

bool numeric_axis(const SweepSpec& s, std::size_t a, const std::vector<json>& records) {
  for (const json& r : records)
    if (!r["values"][s.axes[a].name].is_number()) return false;
  return true;
}

std::string plot_name(std::string text) {
  for (char& ch : text)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_') ch = '_';
  return text;
}

const std::vector<std::string> kColours = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2",
                                           "#59a14f", "#edc948", "#b07aa1", "#ff9da7"};

// A two-axis factorial as a grid of coloured cells (viridis over the measure's range),
// each with its value written in it: the axes' values are categories, so every column
// and row is labelled with its own value rather than with ticks.
std::string case_grid_svg(const SweepSpec& s, const std::vector<json>& ok,
                          const std::string& measure) {
  const std::size_t nx = s.axes[0].values.size(), ny = s.axes[1].values.size();
  std::vector<double> v(nx * ny, std::nan(""));
  double lo = 1e300, hi = -1e300;
  for (const json& r : ok) {
    const json& x = r["measures"][measure];
    if (!x.is_number()) continue;
    v[r["case"].get<std::size_t>()] = x.get<double>();  // [i0 * n1 + i1]
    lo = std::min(lo, x.get<double>());
    hi = std::max(hi, x.get<double>());
  }
  const double cw = 90, ch = 44, left = 150, top = 60;
  const double width = left + cw * static_cast<double>(nx) + 30;
  const double height = top + ch * static_cast<double>(ny) + 70;
  char text[64], lo_text[32], hi_text[32];
  std::snprintf(lo_text, sizeof lo_text, "%.4f", lo);
  std::snprintf(hi_text, sizeof hi_text, "%.4f", hi);
  std::ostringstream g;
  g << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
       "fill=\"white\"/>\n<text x=\"10\" y=\"22\" font-size=\"14\" font-weight=\"bold\">"
    << plot::xml_escape(measure) << " of every case</text>\n<text x=\"10\" y=\"40\" fill=\"#555\">"
    << "colour from " << lo_text << " (dark) to " << hi_text << " (bright)</text>\n";
  for (std::size_t i = 0; i < nx; ++i)
    for (std::size_t k = 0; k < ny; ++k) {
      const double x = left + cw * static_cast<double>(i);
      const double y = top + ch * static_cast<double>(ny - 1 - k);  // the second axis upwards
      const double value = v[i * ny + k];
      const double t = hi > lo ? (value - lo) / (hi - lo) : 1.0;
      g << "<rect x=\"" << x << "\" y=\"" << y << "\" width=\"" << cw - 2 << "\" height=\""
        << ch - 2 << "\" fill=\""
        << (std::isfinite(value) ? plot::viridis(t) : std::string("#dddddd")) << "\"/>\n";
      std::snprintf(text, sizeof text, std::isfinite(value) ? "%.4f" : "error", value);
      g << "<text x=\"" << x + cw / 2 - 1 << "\" y=\"" << y + ch / 2 + 4
        << "\" text-anchor=\"middle\" fill=\"" << (t > 0.55 ? "black" : "white") << "\">" << text
        << "</text>\n";
    }
  for (std::size_t i = 0; i < nx; ++i)
    g << "<text x=\"" << left + cw * (static_cast<double>(i) + 0.5) << "\" y=\""
      << top + ch * static_cast<double>(ny) + 16 << "\" text-anchor=\"middle\">"
      << plot::xml_escape(value_text(s.axes[0].values[i])) << "</text>\n";
  for (std::size_t k = 0; k < ny; ++k)
    g << "<text x=\"" << left - 8 << "\" y=\""
      << top + ch * (static_cast<double>(ny - 1 - k) + 0.5) + 4 << "\" text-anchor=\"end\">"
      << plot::xml_escape(value_text(s.axes[1].values[k])) << "</text>\n";
  g << "<text x=\"" << left + cw * static_cast<double>(nx) / 2 << "\" y=\""
    << top + ch * static_cast<double>(ny) + 40 << "\" text-anchor=\"middle\">"
    << plot::xml_escape(s.axes[0].name) << "</text>\n<text x=\"14\" y=\""
    << top + ch * static_cast<double>(ny) / 2 << "\">" << plot::xml_escape(s.axes[1].name)
    << "</text>\n</svg>\n";
  return g.str();
}

// What the sweep's files are made of: the finished cases, the measures' and the trackers'
// names (in the order the first case with measures gives them), the cases with measures,
// the headline measure and the measures plotted (the headline first).
struct SweepView {
  std::vector<std::string> measures, trackers;
  std::vector<json> ok;
  std::string headline;
  std::vector<std::string> plotted;
};

// A figure of the sweep: its file under DIR, and its SVG.
using SweepFigure = std::pair<std::string, std::string>;

// The heads' and devices' names in the base problem's order (its arrays keep it).
std::vector<std::string> names_in_file_order(const SweepSpec& s) {
  std::vector<std::string> names;
  json base = json::parse(s.problem_text, nullptr, false);
  if (base.is_discarded()) return names;
  for (const std::string& assignment : s.fixed_overrides) {  // `set` may rename them
    try {
      apply_override(base, assignment, s.limits.max_nesting);
    } catch (const InputError&) {  // said by every case
    }
  }
  for (const char* list : {"trackers", "devices"})
    if (base.is_object() && base.contains(list) && base[list].is_array())
      for (const json& e : base[list])
        if (e.is_object() && e.contains("name") && e["name"].is_string())
          names.push_back(e["name"].get<std::string>());
  return names;
}

// Where a measure comes in the documented order (docs/sweeps.md): the objectives, each
// head's T_rel, A_m and the longest outages by m, the devices' fields, requirements_met,
// evaluations; heads and devices in the problem's order.
std::pair<int, long> measure_rank(const std::string& m, const std::vector<std::string>& names) {
  const auto position = [&](const std::string& name) {
    const auto at = std::find(names.begin(), names.end(), name);
    return static_cast<long>(at - names.begin());
  };
  const auto number_after = [&](std::size_t from) { return std::atol(m.c_str() + from); };
  if (m == "objective") return {0, 0};
  if (m == "validation_objective") return {1, 0};
  if (m.rfind("t_rel_", 0) == 0) return {2, position(m.substr(6))};
  if (m.rfind("at_least_", 0) == 0) return {3, number_after(9)};
  if (m.rfind("longest_outage_", 0) == 0) return {4, number_after(15)};
  if (m == "requirements_met") return {6, 0};
  if (m == "evaluations") return {7, 0};
  return {5, position(m.substr(0, m.find('.')))};  // "<device>.<field>"
}

SweepView sweep_view(const SweepSpec& s, const SweepOutcome& o) {
  SweepView view;
  std::vector<std::string>& measures = view.measures;
  std::vector<std::string>& trackers = view.trackers;
  for (const json& r : o.records)
    if (r.contains("measures")) {
      for (auto it = r["measures"].begin(); it != r["measures"].end(); ++it)
        if (std::find(measures.begin(), measures.end(), it.key()) == measures.end())
          measures.push_back(it.key());
      for (auto it = r["placement"].begin(); it != r["placement"].end(); ++it)
        if (std::find(trackers.begin(), trackers.end(), it.key()) == trackers.end())
          trackers.push_back(it.key());
    }
  // In the documented order, heads and devices as the problem lists them (a record's
  // objects sort their keys); ties (names the file does not give) by name.
  const std::vector<std::string> names = names_in_file_order(s);
  std::stable_sort(measures.begin(), measures.end(), [&](const auto& a, const auto& b) {
    return measure_rank(a, names) < measure_rank(b, names);
  });
  std::stable_sort(trackers.begin(), trackers.end(), [&](const auto& a, const auto& b) {
    return std::find(names.begin(), names.end(), a) < std::find(names.begin(), names.end(), b);
  });
  for (const json& r : o.records)
    if (r.contains("measures")) view.ok.push_back(r);
  view.headline = s.optimize ? "validation_objective" : "objective";
  // Every numeric measure, the headline first (requirements_met is a yes/no).
  view.plotted = {view.headline};
  for (const std::string& m : measures)
    if (m != view.headline && m != "requirements_met") view.plotted.push_back(m);
  return view;
}

// cases.csv: a row a case, its axes' values, measures, placement, problem hash and error.
std::string cases_csv(const SweepSpec& s, const SweepOutcome& o, const SweepView& view) {
  std::ostringstream csv;
  using plot::csv_field;
  csv << "case";
  for (const SweepAxis& a : s.axes) csv << "," << csv_field(a.name);
  for (const std::string& m : view.measures) csv << "," << csv_field(m);
  for (const std::string& t : view.trackers)
    csv << "," << csv_field(t + "_az_deg") << "," << csv_field(t + "_el_deg");
  csv << ",problem_sha256,error\n";
  const auto cell = [](const json& v) {  // a string quoted always, an array or object when needed
    if (v.is_null()) return std::string();
    if (v.is_string()) return csv_field(v.get<std::string>(), true);
    if (v.is_boolean()) return std::string(v.get<bool>() ? "1" : "0");
    return csv_field(v.dump());
  };
  for (const json& r : o.records) {
    csv << r["case"].get<std::size_t>();
    for (const SweepAxis& a : s.axes) csv << "," << cell(r["values"][a.name]);
    for (const std::string& m : view.measures)
      csv << "," << (r.contains("measures") ? cell(r["measures"].value(m, json())) : "");
    for (const std::string& t : view.trackers) {
      const json p =
          r.contains("placement") ? r["placement"].value(t, json::object()) : json::object();
      csv << "," << cell(p.value("az_deg", json())) << "," << cell(p.value("el_deg", json()));
    }
    const std::string error = r.value("error", "");
    csv << "," << r.value("problem_sha256", "") << ","
        << (error.empty() ? "" : csv_field(error, true)) << "\n";
  }
  return csv.str();
}

// Each numeric measure against each numeric axis (one line per value of the other axis when
// there are two), and a heat map of the headline over two axes, first.
std::vector<SweepFigure> sweep_figures(const SweepSpec& s, const SweepView& view) {
  std::vector<SweepFigure> figures;
  for (std::size_t a = 0; a < s.axes.size() && !view.ok.empty(); ++a) {
    if (!numeric_axis(s, a, view.ok)) continue;
    const std::size_t other = s.axes.size() == 2 ? 1 - a : s.axes.size();
    for (const std::string& m : view.plotted) {
      plot::LineChart chart;
      chart.title = m + " against " + s.axes[a].name +
                    (other < s.axes.size() ? ", a line for each " + s.axes[other].name : "");
      chart.x_label = s.axes[a].name;
      chart.y_label = m;
      std::map<std::string, plot::Series> by_other;
      for (const json& r : view.ok) {
        const json& v = r["measures"][m];
        if (!v.is_number()) continue;
        // With two axes, a line for each value of the other, named with its axis.
        const std::string group =
            other < s.axes.size()
                ? s.axes[other].name + " = " + value_text(r["values"][s.axes[other].name])
                : m;
        plot::Series& series = by_other[group];
        series.label = group;
        series.points.push_back({r["values"][s.axes[a].name].get<double>(), v.get<double>()});
      }
      std::size_t k = 0;
      for (auto& [group, series] : by_other) {
        std::sort(series.points.begin(), series.points.end(),
                  [](const plot::Point& p, const plot::Point& q) { return p.x < q.x; });
        series.color = kColours[k++ % kColours.size()];
        chart.series.push_back(series);
      }
      if (chart.series.empty()) continue;
      const std::string file =
          "plots/" + plot_name(m) + "_vs_" + plot_name(s.axes[a].name) + ".svg";
      figures.emplace_back(file, plot::line_chart_svg(chart));
    }
  }
  if (!s.latin_hypercube && s.axes.size() == 2 && !view.ok.empty()) {
    const std::string file = "plots/" + plot_name(view.headline) + "_grid.svg";
    figures.emplace(figures.begin(), file, case_grid_svg(s, view.ok, view.headline));
  }
  return figures;
}

// summary.json: what ran, and the best case of every numeric measure.
json sweep_summary(const SweepSpec& s, const SweepOutcome& o, const SweepView& view,
                   const std::vector<std::string>& figure_files) {
  json summary = {{"name", s.name},
                  {"problem", s.problem_path},
                  {"run", s.optimize ? "optimize" : "evaluate"},
                  {"design", s.latin_hypercube ? "latin_hypercube" : "factorial"},
                  {"cases_planned", o.planned},
                  {"cases_done", o.records.size()},
                  {"cases_failed", o.records.size() - view.ok.size()},
                  {"complete", !o.interrupted},
                  {"measures", view.measures},
                  {"figures", figure_files}};
  json axes = json::array();
  for (const SweepAxis& a : s.axes) axes.push_back({{"name", a.name}, {"keys", a.keys}});
  summary["axes"] = axes;
  json best = json::object();
  for (const std::string& m : view.measures) {
    const json* top = nullptr;
    for (const json& r : view.ok) {
      const json& v = r["measures"][m];
      if (v.is_number() && (!top || v.get<double>() > (*top)["measures"][m].get<double>()))
        top = &r;
    }
    if (top)
      best[m] = {
          {"case", (*top)["case"]}, {"value", (*top)["measures"][m]}, {"values", (*top)["values"]}};
  }
  summary["highest"] = best;
  return summary;
}

// index.html: the figures and the table of cases, self-contained.
std::string sweep_index_html(const SweepSpec& s, const SweepOutcome& o, const SweepView& view,
                             const std::vector<SweepFigure>& figures) {
  std::ostringstream html;
  const auto esc = plot::xml_escape;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>stplace sweep: "
       << esc(s.name) << "</title>\n<style>body{font-family:sans-serif;margin:2em;max-width:72em}"
       << "table{border-collapse:collapse;font-size:0.85em}td,th{border:1px solid #ccc;padding:"
       << "2px 6px;text-align:right}th{background:#eee}.fig{display:inline-block;margin:0.5em}"
       << "</style></head><body>\n<h1>Sweep: " << esc(s.name.empty() ? "(unnamed)" : s.name)
       << "</h1>\n<p>Base problem <code>" << esc(s.problem_path) << "</code>; "
       << (s.latin_hypercube ? "Latin hypercube of " + std::to_string(s.samples) + " cases"
                             : "full factorial of " + std::to_string(o.planned) + " cases")
       << ", each "
       << (s.optimize ? "optimised (the measures are on the validation's fresh "
                        "random streams, except <code>objective</code>, in-sample)"
                      : "evaluated")
       << ". " << o.records.size() << " of " << o.planned << " done"
       << (o.interrupted ? " (interrupted: rerun the same command to finish)" : "") << ".</p>\n";
  for (const auto& [file, svg] : figures) {
    const auto start = svg.find("<svg");
    html << "<div class=\"fig\">" << (start == std::string::npos ? svg : svg.substr(start))
         << "</div>\n";
  }
  html << "<h2>Cases</h2>\n<table><tr><th>case</th>";
  for (const SweepAxis& a : s.axes) html << "<th>" << esc(a.name) << "</th>";
  // The table's columns: the headline, T_rel, A_m, the longest outages, whether the
  // requirements are met.
  std::vector<std::string> columns;
  for (const std::string& m : view.measures)
    if (m == view.headline || m.rfind("t_rel_", 0) == 0 || m.rfind("at_least_", 0) == 0 ||
        m.rfind("longest_outage_", 0) == 0 || m == "requirements_met")
      columns.push_back(m);
  std::stable_partition(columns.begin(), columns.end(),
                        [&](const std::string& m) { return m == view.headline; });
  for (const std::string& m : columns) html << "<th>" << esc(m) << "</th>";
  html << "</tr>\n";
  for (const json& r : o.records) {
    html << "<tr><td>" << r["case"].get<std::size_t>() << "</td>";
    for (const SweepAxis& a : s.axes)
      html << "<td>" << esc(value_text(r["values"][a.name])) << "</td>";
    for (const std::string& m : columns) {
      const json v = r.contains("measures") ? r["measures"].value(m, json()) : json();
      char text[32] = "";
      if (v.is_boolean())
        std::snprintf(text, sizeof text, "%s", v.get<bool>() ? "yes" : "NO");
      else if (v.is_number() && m.rfind("longest_outage_", 0) == 0)
        std::snprintf(text, sizeof text, "%.0f", v.get<double>());
      else if (v.is_number())
        std::snprintf(text, sizeof text, "%.4f", v.get<double>());
      html << "<td>" << (r.contains("error") ? "error" : text) << "</td>";
    }
    html << "</tr>\n";
  }
  html << "</table>\n<p>Files: <code>cases.jsonl</code> (every case: values, overrides, the "
          "resolved problem's SHA-256, measures, placement), <code>cases.csv</code>, "
          "<code>summary.json</code>, <code>plots/</code>.</p>\n</body></html>\n";
  return html.str();
}

}  // namespace

json write_sweep_outputs(const SweepSpec& s, const SweepOutcome& o, const std::string& dir) {
  const fs::path folder(dir);
  make_results_folder(dir);
  const FolderLock lock(dir);
  fs::create_directories(folder / "plots");
  // The journal, sorted: the same bytes whatever order the cases finished in.
  std::string sorted;
  for (const json& r : o.records) sorted += r.dump() + "\n";
  write_file_atomically((folder / "cases.jsonl").string(), sorted);
  const SweepView view = sweep_view(s, o);
  write_file_atomically((folder / "cases.csv").string(), cases_csv(s, o, view));
  const std::vector<SweepFigure> figures = sweep_figures(s, view);
  std::vector<std::string> figure_files;
  for (const auto& [file, svg] : figures) {
    write_file_atomically((folder / file).string(), svg);
    figure_files.push_back(file);
  }
  const json summary = sweep_summary(s, o, view, figure_files);
  write_file_atomically((folder / "summary.json").string(), summary.dump(2) + "\n");
  write_file_atomically((folder / "index.html").string(), sweep_index_html(s, o, view, figures));
  return summary;
}

}  // namespace stplace
