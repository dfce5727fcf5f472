// A problem file's text to JSON: the size and nesting limits checked before the parser
// builds a tree, and its errors given with where they are.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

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

// The line (1-based) of byte `offset`.
std::size_t line_of(const std::string& text, std::size_t offset) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

// Throws InputError for the first key that an object of valid JSON text gives twice,
// with its key path and both lines: the parser keeps the last silently, so a second
// `inclination_deg` further down would win over the first without a word.
void check_duplicate_keys(const std::string& text, const std::string& what) {
  struct Frame {
    bool object = false, expecting_key = false;
    std::size_t index = 0;                                  // in an array: the element's index
    std::string key;                                        // in an object: the current key
    std::vector<std::pair<std::string, std::size_t>> seen;  // key, its offset
  };
  std::vector<Frame> stack;
  const auto path = [&] {
    std::string p;
    for (const Frame& f : stack) p = join_path(p, f.object ? f.key : std::to_string(f.index));
    return p;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '{' || c == '[') {
      stack.push_back({c == '{', c == '{', 0, "", {}});
    } else if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
    } else if (c == ',' && !stack.empty()) {
      if (stack.back().object)
        stack.back().expecting_key = true;
      else
        ++stack.back().index;
    } else if (c == '"') {
      const std::size_t start = i;
      for (++i; i < text.size() && text[i] != '"'; ++i)
        if (text[i] == '\\') ++i;
      if (stack.empty() || !stack.back().object || !stack.back().expecting_key) continue;
      Frame& f = stack.back();
      f.expecting_key = false;
      f.key = text.substr(start + 1, i - start - 1);
      for (const auto& [key, offset] : f.seen)
        if (key == f.key)
          throw InputError(path(), what + ": the key \"" + printable(key) + "\" is given twice, " +
                                       "at line " + std::to_string(line_of(text, offset)) +
                                       " and at line " + std::to_string(line_of(text, start)) +
                                       " (JSON would keep the second without a word); keep one");
      f.seen.emplace_back(f.key, start);
    }
  }
}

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
    json document = json::parse(text);
    check_duplicate_keys(text, what);
    return document;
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
