#pragma once
// Reading one JSON object of an input file: every key checked against the
// allowed list (unknown keys are errors, with a near-miss suggestion), every
// value checked for type, finiteness and range, and every error an
// InputError naming the full key path, the value and what was expected.
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"

namespace stplace {

using nlohmann::json;

/// "a.b" + "c" -> "a.b.c" (or "c" at the root); "a.b" + 3 -> "a.b.3".
std::string join_path(const std::string& path, std::string_view key);
std::string join_path(const std::string& path, std::size_t index);

/// The value as it appears in the file, shortened for messages.
/// Text as it may go into a message: valid UTF-8 stays, control characters and bytes
/// that are not UTF-8 become \\xNN, so a message never carries raw bytes.
std::string printable(std::string_view text);
std::string show(const json& value);

/// The allowed key closest to `key` when it is a plausible typo, else "".
std::string closest_key(std::string_view key, const std::vector<std::string>& allowed);

/// Bounds for a number; an absent side is unbounded.
struct Range {
  std::optional<double> lo, hi;
  bool lo_open = false, hi_open = false;
  std::string_view unit;  ///< "km", "deg", "s", ... shown in messages

  static Range at_least(double lo, std::string_view unit) { return {lo, {}, false, false, unit}; }
  static Range above(double lo, std::string_view unit) { return {lo, {}, true, false, unit}; }
  static Range closed(double lo, double hi, std::string_view unit) {
    return {lo, hi, false, false, unit};
  }
  static Range half_open(double lo, double hi, std::string_view unit) {
    return {lo, hi, false, true, unit};
  }
  static Range open(double lo, double hi, std::string_view unit) {
    return {lo, hi, true, true, unit};
  }
  static Range any() { return {}; }
};

/// Throws InputError(path, ...) unless value is inside range.
void check_range(const std::string& path, double value, const Range& range);

/// A finite number at `path`, inside `range`.
double as_number(const json& value, const std::string& path, const Range& range);
/// A whole number at `path`, inside [lo, hi].
long long as_integer(const json& value, const std::string& path, long long lo, long long hi);
bool as_bool(const json& value, const std::string& path);
std::string as_string(const json& value, const std::string& path);

class ObjectReader {
 public:
  /// Throws when `value` is not an object or has a key outside `allowed`.
  ObjectReader(const json& value, std::string path, std::vector<std::string> allowed);

  const std::string& path() const { return path_; }
  std::string path_of(std::string_view key) const { return join_path(path_, key); }
  bool has(const std::string& key) const { return value_.contains(key); }
  /// The value at `key`, or null when absent.
  const json* find(const std::string& key) const;
  const json& require(const std::string& key) const;

  double number(const std::string& key, double fallback, const Range& range) const;
  std::optional<double> optional_number(const std::string& key, const Range& range) const;
  long long integer(const std::string& key, long long fallback, long long lo, long long hi) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  /// One of `choices`.
  std::string choice(const std::string& key, const std::string& fallback,
                     std::initializer_list<std::string_view> choices) const;

  /// Throws naming both keys when both are present.
  void exclusive(const std::string& a, const std::string& b) const;

 private:
  const json& value_;
  std::string path_;
};

struct SearchSettings;

/// The optimizer keys every file shares (problem `optimizer` blocks, bench suite settings),
/// without `seed` and `max_evals`; and their reader.
std::vector<std::string> optimizer_keys();
void read_optimizer_fields(const ObjectReader& reader, SearchSettings& settings);

}  // namespace stplace
