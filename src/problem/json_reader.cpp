#include "stplace/problem/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stplace {

std::string join_path(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string join_path(const std::string& path, std::size_t index) {
  return join_path(path, std::to_string(index));
}

std::string show(const json& value) {
  // replace: a string with invalid UTF-8 (possible through --set) must not throw here.
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

std::string printable(std::string_view text) {
  std::string out;
  auto escape = [&](unsigned char b) {
    static const char* hex = "0123456789abcdef";
    out += "\\x";
    out += hex[b >> 4];
    out += hex[b & 15];
  };
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    if (b < 0x80) {
      if (b < 0x20 || b == 0x7f)
        escape(b);
      else
        out += static_cast<char>(b);
      ++i;
      continue;
    }
    // The length a lead byte announces, and the smallest code point of that length
    // (overlong forms and surrogates are not UTF-8 either).
    const std::size_t n = b >= 0xf0 && b <= 0xf4  ? 4
                          : b >= 0xe0             ? 3
                          : b >= 0xc2 && b < 0xe0 ? 2
                                                  : 0;
    bool valid = n > 0 && i + n <= text.size();
    std::uint32_t cp = n == 4 ? b & 7u : n == 3 ? b & 15u : b & 31u;
    for (std::size_t k = 1; valid && k < n; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      valid = (c & 0xc0) == 0x80;
      cp = (cp << 6) | (c & 0x3fu);
    }
    valid = valid && !(n == 3 && (cp < 0x800 || (cp >= 0xd800 && cp < 0xe000))) &&
            !(n == 4 && (cp < 0x10000 || cp > 0x10ffff));
    if (!valid) {
      escape(b);
      ++i;
      continue;
    }
    out.append(text.substr(i, n));
    i += n;
  }
  return out;
}

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string format_number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.12g", x);
  return buffer;
}

std::string type_name(const json& value) {
  if (value.is_number()) return "a number";
  if (value.is_string()) return "a string";
  if (value.is_boolean()) return "a boolean";
  if (value.is_array()) return "a list";
  if (value.is_object()) return "an object";
  return "null";
}

}  // namespace

std::string closest_key(std::string_view key, const std::vector<std::string>& allowed) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, key.size() / 3) + 1;
  for (const std::string& candidate : allowed) {
    // A key that lacks only its unit suffix ("inclination" for "inclination_deg") is a near miss
    // too.
    const bool prefix = key.size() >= 3 && candidate.rfind(key, 0) == 0;
    const std::size_t d = prefix ? 1 : edit_distance(key, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best;
}

void check_range(const std::string& path, double value, const Range& r) {
  std::string unit;
  if (!r.unit.empty()) unit.append(" ").append(r.unit);
  const bool low = r.lo && (r.lo_open ? !(value > *r.lo) : !(value >= *r.lo));
  const bool high = r.hi && (r.hi_open ? !(value < *r.hi) : !(value <= *r.hi));
  if (!low && !high) return;
  std::string expected;
  if (r.lo && r.hi) {
    expected = std::string("must be in ") + (r.lo_open ? "(" : "[") + format_number(*r.lo) + ", " +
               format_number(*r.hi) + (r.hi_open ? ")" : "]") + unit;
  } else if (r.lo) {
    expected = (r.lo_open ? "must be above " : "must be at least ") + format_number(*r.lo) + unit;
  } else {
    expected = (r.hi_open ? "must be below " : "must be at most ") + format_number(*r.hi) + unit;
  }
  throw InputError(path, expected + ", got " + format_number(value));
}

double as_number(const json& value, const std::string& path, const Range& range) {
  if (!value.is_number())
    throw InputError(path, "expected a number, got " + type_name(value) + " " + show(value));
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw InputError(path, "expected a finite number, got " + show(value));
  check_range(path, x, range);
  return x;
}

long long as_integer(const json& value, const std::string& path, long long lo, long long hi) {
  const double x = as_number(value, path, Range::any());
  if (x != std::floor(x)) throw InputError(path, "expected a whole number, got " + show(value));
  check_range(path, x, Range::closed(static_cast<double>(lo), static_cast<double>(hi), ""));
  if (value.is_number_unsigned()) return static_cast<long long>(value.get<unsigned long long>());
  if (value.is_number_integer()) return value.get<long long>();
  return static_cast<long long>(x);
}

bool as_bool(const json& value, const std::string& path) {
  if (!value.is_boolean())
    throw InputError(path, "expected true or false, got " + type_name(value) + " " + show(value));
  return value.get<bool>();
}

std::string as_string(const json& value, const std::string& path) {
  if (!value.is_string())
    throw InputError(path, "expected a string, got " + type_name(value) + " " + show(value));
  return value.get<std::string>();
}

ObjectReader::ObjectReader(const json& value, std::string path, std::vector<std::string> allowed)
    : value_(value), path_(std::move(path)) {
  if (!value_.is_object())
    throw InputError(path_.empty() ? "(file)" : path_,
                     "expected an object {...}, got " + type_name(value_) + " " + show(value_));
  for (const auto& item : value_.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) != allowed.end()) continue;
    const std::string near = closest_key(item.key(), allowed);
    std::string message = "unknown key";
    if (!near.empty()) {
      message += "; did you mean " + near + "?";
    } else {
      message += "; expected one of:";
      for (std::size_t i = 0; i < allowed.size(); ++i) message += (i ? ", " : " ") + allowed[i];
    }
    throw InputError(path_of(item.key()), message);
  }
}

const json* ObjectReader::find(const std::string& key) const {
  const auto it = value_.find(key);
  return it == value_.end() ? nullptr : &*it;
}

const json& ObjectReader::require(const std::string& key) const {
  const json* v = find(key);
  if (!v) throw InputError(path_of(key), "required key is missing");
  return *v;
}

double ObjectReader::number(const std::string& key, double fallback, const Range& range) const {
  const json* v = find(key);
  return v ? as_number(*v, path_of(key), range) : fallback;
}

std::optional<double> ObjectReader::optional_number(const std::string& key,
                                                    const Range& range) const {
  const json* v = find(key);
  if (!v) return std::nullopt;
  return as_number(*v, path_of(key), range);
}

long long ObjectReader::integer(const std::string& key, long long fallback, long long lo,
                                long long hi) const {
  const json* v = find(key);
  return v ? as_integer(*v, path_of(key), lo, hi) : fallback;
}

bool ObjectReader::boolean(const std::string& key, bool fallback) const {
  const json* v = find(key);
  return v ? as_bool(*v, path_of(key)) : fallback;
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback) const {
  const json* v = find(key);
  return v ? as_string(*v, path_of(key)) : fallback;
}

std::string ObjectReader::choice(const std::string& key, const std::string& fallback,
                                 std::initializer_list<std::string_view> choices) const {
  const std::string s = string(key, fallback);
  for (std::string_view c : choices)
    if (s == c) return s;
  std::string expected = "expected one of";
  bool first = true;
  for (std::string_view c : choices) {
    expected += (first ? " \"" : ", \"") + std::string(c) + "\"";
    first = false;
  }
  throw InputError(path_of(key), expected + ", got " + show(json(s)));
}

void ObjectReader::exclusive(const std::string& a, const std::string& b) const {
  if (has(a) && has(b))
    throw InputError(path_of(b), "give either " + a + " or " + b + ", not both");
}

}  // namespace stplace
