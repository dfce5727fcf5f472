// A problem file's text to JSON: the size and nesting limits checked before the parser
// builds a tree, and its errors given with where they are.
#include <cstddef>
#include <string>

#include "stplace/core/error.hpp"
#include "stplace/problem/json_reader.hpp"
#include "stplace/problem/problem.hpp"

namespace stplace {
namespace {

// Line and column (1-based) of byte `offset` of `text`.
std::string position_of(const std::string& text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// Calls each(i) for the bytes i of JSON text that lie outside its strings (quotes and
// escapes tracked); each(i) returns the next index to look at (i + 1 to go on, the
// text's size to stop).
template <class Each>
void outside_strings(const std::string& text, Each each) {
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      ++i;
    } else if (c == '"') {
      in_string = true;
      ++i;
    } else {
      i = each(i);
    }
  }
}

// nlohmann's copy and dump recurse: refuse deep nesting before building the tree.
// Brackets inside strings are text, not nesting.
}  // namespace

void check_json_nesting(const std::string& text, const std::string& what, int max_depth) {
  int depth = 0;
  outside_strings(text, [&](std::size_t i) {
    if (text[i] == '[' || text[i] == '{') {
      if (++depth > max_depth)
        throw InputError("", what + ": JSON nested deeper than " + std::to_string(max_depth) +
                                 " levels at " + position_of(text, i) +
                                 " (raise it with --max-json-depth N)");
    } else if (text[i] == ']' || text[i] == '}') {
      --depth;
    }
    return i + 1;
  });
}

namespace {

// Where the first number outside a string lies that no double holds (1e999), and what
// it is: the JSON library reports the number but not its place.
std::string overflowing_number(const std::string& text) {
  std::string found = "a number beyond the range of a double";
  outside_strings(text, [&](std::size_t i) {
    if (text[i] != '-' && (text[i] < '0' || text[i] > '9')) return i + 1;
    std::size_t end = i;
    while (end < text.size() && std::strchr("+-0123456789.eE", text[end])) ++end;
    const std::string token = text.substr(i, end - i);
    errno = 0;
    const double v = std::strtod(token.c_str(), nullptr);
    if (errno != ERANGE || !std::isinf(v)) return end;
    found = "the number " + printable(token) + " at " + position_of(text, i) +
            " is beyond the range of a double";
    return text.size();
  });
  return found;
}

}  // namespace

json parse_json_text(const std::string& text, const std::string& what, const InputLimits& limits) {
  const std::size_t kMaxBytes = limits.max_file_bytes;
  if (text.size() > kMaxBytes)
    throw InputError("", what + ": file is larger than the " + std::to_string(kMaxBytes >> 20) +
                             " MiB limit (" + std::to_string(text.size()) +
                             " bytes; raise it with --max-input-mib N)");
  check_json_nesting(text, what, limits.max_nesting);
  try {
    return json::parse(text);
  } catch (const json::out_of_range& e) {  // 1e999: nlohmann says which number, not where
    throw InputError("", what + ": not valid JSON (" + overflowing_number(text) + ")");
  } catch (const json::exception& e) {
    // Drop nlohmann's "[json.exception.parse_error.101] " tag: the reader wants the reason.
    std::string message = e.what();
    const auto tag_end = message.find("] ");
    if (message.rfind("[json.exception.", 0) == 0 && tag_end != std::string::npos)
      message.erase(0, tag_end + 2);
    throw InputError("", what + ": not valid JSON (" + printable(message) + ")");
  }
}

}  // namespace stplace
