// Fuzz target: the problem loader end to end. JSON text in; either a valid
// problem (whose resolved form must load again) or a clean InputError out.
// Anything else escaping is a bug and crashes the fuzzer.
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/problem/problem.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  stplace::InputLimits limits;
  limits.max_steps = 2e5;  // keep each input's work small
  try {
    const stplace::Problem p =
        stplace::load_problem(stplace::parse_json_text(text, "fuzz", limits), limits);
    stplace::summarize_orbit(p.flight);
    // The resolved form is a valid problem file: loading it must not fail.
    stplace::load_problem(stplace::resolved_json(p), limits);
  } catch (const stplace::InputError&) {
  }
  return 0;
}
