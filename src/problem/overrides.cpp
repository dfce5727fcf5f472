#include "stplace/problem/overrides.hpp"

#include <charconv>
#include <string>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"
#include "stplace/problem/problem.hpp"

namespace stplace {

void apply_override(nlohmann::json& document, std::string_view assignment, int max_depth) {
  const std::string where = "--set " + std::string(assignment);
  const auto equals = assignment.find('=');
  if (equals == std::string_view::npos || equals == 0)
    throw InputError(where, "expected key.path=VALUE, e.g. trackers.0.az_deg=45");
  const std::string_view path = assignment.substr(0, equals);
  const std::string text(assignment.substr(equals + 1));
  try {
    check_json_nesting(text, "the value", max_depth);
  } catch (const InputError& e) {
    throw InputError("--set " + std::string(path), e.what());
  }
  nlohmann::json value;
  try {
    value = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {  // not JSON, or a number out of range (1e999)
    value = text;                               // not JSON: a bare string such as sso or LN_COBYLA
    try {
      (void)value.dump();  // every string of a problem must be valid UTF-8, as in a file
    } catch (const nlohmann::json::exception&) {
      throw InputError(where, "the value is not valid UTF-8 text");
    }
  }
  nlohmann::json* node = &document;
  nlohmann::json* parent = nullptr;
  std::string walked, last_key;
  std::size_t start = 0;
  while (true) {
    parent = node;
    const std::size_t dot = path.find('.', start);
    const std::string part(
        path.substr(start, dot == std::string_view::npos ? path.npos : dot - start));
    if (part.empty()) throw InputError(where, "empty component in the key path");
    walked += (walked.empty() ? "" : ".") + part;
    const bool last = dot == std::string_view::npos;
    if (node->is_array()) {
      std::size_t index = 0;
      const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), index);
      if (ec != std::errc() || end != part.data() + part.size())
        throw InputError(where, walked + " is a list: expected an index, got " + part);
      if (index >= node->size())
        throw InputError(where, walked + ": index out of range (the list has " +
                                    std::to_string(node->size()) + " items)");
      node = &(*node)[index];
    } else if (node->is_object() || node->is_null()) {
      if (node->is_null()) *node = nlohmann::json::object();
      // The maps whose keys hold a dot, "<device>.<field>" (docs/problem-files.md): the
      // rest of the path is one key there.
      const std::string parent_path = walked.substr(0, walked.size() - part.size());
      if (!last && (parent_path == "objective." || parent_path == "constraints.device_min." ||
                    parent_path == "constraints.device_max.")) {
        const std::string key(path.substr(start));
        parent = node;
        last_key = key;
        node = &(*node)[key];
        break;
      }
      last_key = part;
      node = &(*node)[part];
    } else {
      throw InputError(where, walked + ": cannot descend into a " + std::string(node->type_name()));
    }
    if (last) break;
    start = dot + 1;
  }
  // null removes a key (back to its default), e.g. --set orbit.ltan_h=null.
  if (value.is_null() && parent && parent->is_object()) {
    parent->erase(last_key);
    return;
  }
  *node = std::move(value);
}

}  // namespace stplace
