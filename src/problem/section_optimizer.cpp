// The problem file's `optimizer` block (docs/problem-files.md), whose fields a bench suite's
// settings share.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/optimizer/optimizer.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

namespace {

void read_algorithm(const ObjectReader& r, const std::string& key, std::string& out) {
  out = r.string(key, out);
  std::string why;
  if (!is_supported_algorithm(out, &why)) {
    // NLopt's names are upper case: ln_cobyla and LN_COBILA both mean LN_COBYLA.
    std::string upper = out;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    std::string near = is_supported_algorithm(upper) ? upper : "";
    if (near.empty()) near = closest_key(upper, supported_algorithms());
    throw InputError(r.path_of(key),
                     show(json(out)) + " " + why +
                         (near.empty() ? std::string(" (e.g. \"LN_COBYLA\", \"LN_SBPLX\", "
                                                     "\"GN_ISRES\", \"GN_DIRECT_L\")")
                                       : "; did you mean " + near + "?"));
  }
}

}  // namespace

std::vector<std::string> optimizer_keys() {
  return {"algorithm", "local_algorithm",  "starts",     "samples",
          "xtol_deg",  "initial_step_deg", "population", "polish_fraction"};
}

void read_optimizer_fields(const ObjectReader& r, SearchSettings& o) {
  read_algorithm(r, "algorithm", o.algorithm);
  read_algorithm(r, "local_algorithm", o.local_algorithm);
  if (o.local_algorithm.rfind("LN_", 0) != 0)
    throw InputError(
        r.path_of("local_algorithm"),
        "must be a local derivative-free algorithm (LN_*), got " + show(json(o.local_algorithm)));
  o.starts = static_cast<int>(r.integer("starts", o.starts, 1, 100'000));
  o.samples = static_cast<int>(r.integer("samples", o.samples, 0, 100'000'000));
  o.xtol = r.number("xtol_deg", o.xtol, Range::above(0, "deg"));
  o.initial_step = r.number("initial_step_deg", o.initial_step, Range::open(0, 360, "deg"));
  o.population = static_cast<int>(r.integer("population", o.population, 0, 1'000'000));
  o.polish_fraction = r.number("polish_fraction", o.polish_fraction, Range::half_open(0, 1, ""));
}

void read_optimizer(const json* value, Problem& p) {
  if (!value) return;
  std::vector<std::string> keys = optimizer_keys();
  keys.push_back("seed");
  keys.push_back("max_evals");
  const ObjectReader r(*value, "optimizer", keys);
  read_optimizer_fields(r, p.optimizer);
  p.optimizer.max_evals =
      static_cast<int>(r.integer("max_evals", p.optimizer.max_evals, 1, 100'000'000));
  p.optimizer.seed = static_cast<std::uint64_t>(
      r.integer("seed", static_cast<long long>(p.optimizer.seed), 0, 9'007'199'254'740'992LL));
}

void write_optimizer(const Problem& p, json& j) {
  j["optimizer"] = {{"algorithm", p.optimizer.algorithm},
                    {"local_algorithm", p.optimizer.local_algorithm},
                    {"max_evals", p.optimizer.max_evals},
                    {"starts", p.optimizer.starts},
                    {"samples", p.optimizer.samples},
                    {"xtol_deg", p.optimizer.xtol},
                    {"initial_step_deg", p.optimizer.initial_step},
                    {"population", p.optimizer.population},
                    {"polish_fraction", p.optimizer.polish_fraction},
                    {"seed", p.optimizer.seed}};
}

}  // namespace stplace
