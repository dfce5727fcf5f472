// A tracker's boresight and its delivery rule on step bytes (docs/model.md sections 7
// and 14). The blinding tests themselves run in the kernels (src/model/kernels/).
#include "stplace/model/sensors/tracker.hpp"

#include "stplace/model/environment/stars.hpp"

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

namespace {

// The runs [first, first + count) of the angles where at_angle is `value`.
std::vector<std::array<std::uint16_t, 2>> runs_of(const std::vector<std::uint8_t>& at_angle,
                                                  std::uint8_t value) {
  std::vector<std::array<std::uint16_t, 2>> runs;
  for (std::size_t i = 0; i < at_angle.size();) {
    if (at_angle[i] != value) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < at_angle.size() && at_angle[j] == value) ++j;
    runs.push_back({static_cast<std::uint16_t>(i), static_cast<std::uint16_t>(j - i)});
    i = j;
  }
  return runs;
}

}  // namespace

PartBlocking part_blocking(std::vector<std::uint8_t> at_angle) {
  PartBlocking b;
  b.spans = runs_of(at_angle, 1);
  if (!b.spans.empty()) {
    std::vector<std::array<std::uint16_t, 2>> clear = runs_of(at_angle, 0);
    if (clear.size() < b.spans.size()) {
      b.spans = std::move(clear);
      b.clear_spans = true;
    }
  }
  b.at_angle = std::move(at_angle);
  return b;
}

std::uint64_t parts_clear(const Tracker& tracker, const AttitudeHistory& h, std::size_t begin,
                          std::size_t end, std::uint8_t* clear) {
  const std::size_t n = end - begin;
  std::fill(clear, clear + n, std::uint8_t{1});
  if (!tracker.part_blocked) return 0;
  const std::vector<PartBlocking>& table = *tracker.part_blocked;
  for (std::size_t p = 0; p < table.size(); ++p) {
    const std::uint8_t* blocked = table[p].at_angle.data();
    const std::uint16_t* index = h.part_index.data() + p * h.part_stride + begin;
    for (std::size_t j = 0; j < n; ++j)
      clear[j] &= static_cast<std::uint8_t>(1u - blocked[index[j]]);
  }
  std::uint64_t obstructed = 0;
  for (std::size_t j = 0; j < n; ++j) obstructed += 1u - clear[j];
  return obstructed;
}

std::uint64_t apply_delivery_rule(const Tracker& tracker, double step_s, const float* rate_rad_s,
                                  std::uint8_t* sky, std::size_t n, std::uint64_t& run,
                                  std::uint64_t& over_limit, std::uint8_t* causes,
                                  const std::uint8_t* clear, const std::uint8_t* rich) {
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
    const std::uint64_t free = (tracker.obstructed ? 0u : 1u) & (clear ? clear[k] : 1u);  // structure
    const std::uint64_t star = rich ? rich[k] : 1u;  // enough stars (docs/model.md 21)
    const std::uint64_t good = (sky[k] != 0) & within & free & star;
    over += 1u - within;
    r = std::min(r + 1, c + 1) * good;  // consecutive good steps, held at c + 1
    const std::uint8_t deliver = r > c;
    if (causes)
      causes[k] |= static_cast<std::uint8_t>(((1u - free) << 4) | ((1u - star) << 5) |
                                             ((sky[k] & free & star & (1u - deliver)) << 3));
    sky[k] = deliver;
    delivering += deliver;
  }
  run = r;
  over_limit += over;
  return delivering;
}

}  // namespace stplace
