#pragma once
// The problem file's shared value readers: vectors, positions and mounting regions, each
// checked and its errors naming the key path (trackers and devices both use them).
#include <optional>
#include <string>

#include "stplace/model/vec3.hpp"
#include "stplace/problem/json_reader.hpp"
#include "stplace/problem/region.hpp"

namespace stplace {

/// A direction [x, y, z], non-zero and finite, returned normalised.
Vec3 read_vector(const json& value, const std::string& path);
/// A position [x, y, z] in m (not normalised), each finite.
Vec3 read_position(const json& value, const std::string& path);
/// A mounting direction given as az_deg/el_deg or as the unit vector `vector_key`
/// (boresight_body, normal_body), not both: the direction in body axes and whether it was
/// a vector; none when neither is given.
struct GivenDirection {
  Vec3 direction_B;
  bool as_vector = false;
};
std::optional<GivenDirection> read_direction(const ObjectReader& r, const std::string& vector_key);
/// An allowed az/el region: one polygon {"outer", "holes"} or a list of them.
Region read_region(const json& value, const std::string& path);

}  // namespace stplace
