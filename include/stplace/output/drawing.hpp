#pragma once
// The spacecraft drawn from its mesh (docs/model.md section 16): four views (from +X_B,
// from -Y_B, from the zenith, and an oblique one), hidden faces removed by painting from
// the far side, each tracker's field-of-view cone, its clearance cone and boresight, and
// the Sun's directions over the mission. SVG.
#include <string>
#include <vector>

#include "stplace/model/vec3.hpp"
#include "stplace/problem/problem.hpp"

namespace stplace {

/// The drawing of `problem`'s spacecraft with its trackers as placed, and `suns`, the Sun's
/// unit directions in body axes (sunlit_sun_directions, app/figures.hpp); throws InputError
/// (spacecraft.mesh) when the problem has no mesh.
std::string spacecraft_svg(const Problem& problem, const std::vector<Vec3>& suns);

}  // namespace stplace
