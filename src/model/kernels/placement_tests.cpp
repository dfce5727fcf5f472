// The single-precision form of the trackers' tests, worked out once a placement
// (what the kernels of kernel_loops.hpp read through kernel_args.hpp).
#include <cmath>
#include <span>

#include "stplace/model/kernels/kernels.hpp"

namespace stplace {

TrackerTest::TrackerTest(const Tracker& t, double earth_radius_m)
    : ex(static_cast<float>(t.boresight_B.x)),
      ey(static_cast<float>(t.boresight_B.y)),
      ez(static_cast<float>(t.boresight_B.z)),
      cos_sun(static_cast<float>(std::cos(t.sun_exclusion_rad))),
      cos_extra(static_cast<float>(std::cos(t.earth_exclusion_rad))),
      sin_extra(static_cast<float>(std::sin(t.earth_exclusion_rad))),
      limb_radius(static_cast<float>(earth_radius_m + t.atmosphere_m)),
      cos_extra_dark(static_cast<float>(std::cos(t.dark_exclusion_rad()))),
      sin_extra_dark(static_cast<float>(std::sin(t.dark_exclusion_rad()))),
      cos_moon(t.moon_exclusion_rad ? static_cast<float>(std::cos(*t.moon_exclusion_rad)) : 2.0f),
      moon_min_illumination(static_cast<float>(t.moon_min_illumination)),
      moon(t.moon_exclusion_rad.has_value()),
      dark_limb(cos_extra_dark != cos_extra || sin_extra_dark != sin_extra) {}

PlacementTests::PlacementTests(std::span<const Tracker> trackers, double earth_radius_m) {
  tests.reserve(trackers.size());
  for (const Tracker& t : trackers) {
    tests.emplace_back(t, earth_radius_m);
    const std::size_t i = tests.size() - 1;
    const TrackerTest &a = tests[i], &b = tests[i > 0 ? i - 1 : 0];
    limit_as_previous.push_back(i > 0 && a.limb_radius == b.limb_radius &&
                                a.cos_extra == b.cos_extra && a.sin_extra == b.sin_extra &&
                                a.cos_extra_dark == b.cos_extra_dark &&
                                a.sin_extra_dark == b.sin_extra_dark);
    moon = moon || a.moon;
    moon_phase = moon_phase || (a.moon && a.moon_min_illumination > 0.0f);
    dark_limb = dark_limb || a.dark_limb;
  }
}

}  // namespace stplace
