#pragma once
// `--set key.path=VALUE`: one key of the problem document overridden before
// it is loaded. VALUE is JSON; text that is not JSON is taken as a string
// (so `--set orbit.inclination_deg=sso` works); `null` removes the key, back to its
// default (`--set orbit.ltan_h=null`). List items by index.
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace stplace {

/// Applies one "a.b.0.c=VALUE" assignment to `document`. Throws InputError
/// naming the assignment when the path cannot be followed, or when VALUE nests deeper than
/// max_depth (InputLimits::max_nesting; --max-json-depth), which a file is held to too.
void apply_override(nlohmann::json& document, std::string_view assignment, int max_depth = 64);

}  // namespace stplace
