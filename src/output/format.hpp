#pragma once
// Number formatting shared by the output layer's tables and JSON (private to src/output).
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace::format {

/// x with `digits` decimals; NaN (an undefined standard error) is "n/a", and a value that
/// rounds to zero prints without a sign ("-0.000" reads as a result).
inline std::string fixed(double x, int digits) {
  if (std::isnan(x)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  std::string text = buffer;
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

/// One number through a printf format ("%.1f deg"): the figures' and reports' labels.
inline std::string fmt(const char* format, double v) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

/// A body direction's entries of a result: its azimuth and elevation (docs/model.md 7's
/// convention, degrees) and the unit vector itself under `vector_key` ("boresight_body",
/// "normal_body"). Added to `j`, whose keys JSON keeps sorted.
inline void put_direction(nlohmann::json& j, Vec3 direction_B, const char* vector_key) {
  double az, el;
  az_el_from_boresight(direction_B, az, el);
  j["az_deg"] = az / kDeg;
  j["el_deg"] = el / kDeg;
  j[vector_key] = {direction_B.x, direction_B.y, direction_B.z};
}

/// NaN and infinities become null in JSON.
inline nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

/// The attitude modes in the order the tables show them.
inline constexpr AttitudeMode kModes[] = {AttitudeMode::imaging, AttitudeMode::sun_pointing,
                                          AttitudeMode::eclipse, AttitudeMode::nadir};

}  // namespace stplace::format
