#pragma once
// Paths inside the source tree, for the tests that read shipped files.
#include <string>
#include <string_view>

namespace stplace::testing {

/// STPLACE_SOURCE_DIR + "/" + relative ("problems/sso500_imager.json"). Built by
/// appending: GCC 12 warns (-Warray-bounds, a false positive, GCC PR 105329) on
/// std::string(...) + "..." at some optimisation levels.
inline std::string source_path(std::string_view relative) {
  std::string path = STPLACE_SOURCE_DIR;
  path.append("/").append(relative);
  return path;
}

}  // namespace stplace::testing
