// A tracker's boresight and its delivery rule on step bytes (docs/model.md sections 7
// and 14). The blinding tests themselves run in the kernels (src/model/kernels/).
#include "stplace/model/sensors/tracker.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace stplace {

Vec3 boresight_from_az_el(double az, double el) {
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}

void az_el_from_boresight(Vec3 e, double& az, double& el) {
  az = std::atan2(e.y, e.x);
  el = std::atan2(-e.z, std::hypot(e.x, e.y));
}

std::uint64_t reacquisition_steps(const Tracker& tracker, double step_s) {
  if (!(tracker.reacquisition_s > 0.0)) return 0;
  return static_cast<std::uint64_t>(std::ceil(tracker.reacquisition_s / step_s - 1e-9));
}

std::uint64_t apply_delivery_rule(const Tracker& tracker, double step_s, const float* rate_rad_s,
                                  std::uint8_t* sky, std::size_t n, std::uint64_t& run,
                                  std::uint64_t& over_limit, std::uint8_t* causes) {
  if (tracker.max_rate_rad_s && rate_rad_s == nullptr && n > 0)
    throw std::invalid_argument("apply_delivery_rule: tracker " + tracker.name +
                                " has a rate limit but the history has no body rate "
                                "(FlightSetup::body_rate)");
  const std::uint64_t c = reacquisition_steps(tracker, step_s);
  const bool limited = tracker.max_rate_rad_s.has_value();
  const double limit = tracker.max_rate_rad_s.value_or(0.0);
  std::uint64_t r = run, delivering = 0, over = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t within = limited ? static_cast<double>(rate_rad_s[k]) <= limit : 1u;
    const std::uint64_t good = (sky[k] != 0) & within & !tracker.obstructed;
    over += 1u - within;
    r = std::min(r + 1, c + 1) * good;  // consecutive good steps, held at c + 1
    const std::uint8_t deliver = r > c;
    if (causes) causes[k] |= static_cast<std::uint8_t>((sky[k] & (1u - deliver)) << 3);
    sky[k] = deliver;
    delivering += deliver;
  }
  run = r;
  over_limit += over;
  return delivering;
}

}  // namespace stplace
