// The Sun in body axes over the flight (sun_geometry.hpp).
#include "stplace/simulation/sun_geometry.hpp"

#include <algorithm>
#include <cmath>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/simulation/parallel.hpp"

namespace stplace {

std::string_view face_name(int face) {
  static constexpr std::string_view kNames[kFaces] = {"+X_B", "-X_B", "+Y_B",
                                                     "-Y_B", "+Z_B", "-Z_B"};
  return kNames[face];
}

Vec3 face_normal(int face) {
  const double sign = face % 2 == 0 ? 1.0 : -1.0;
  const int axis = face / 2;
  return {axis == 0 ? sign : 0.0, axis == 1 ? sign : 0.0, axis == 2 ? sign : 0.0};
}

Vec3 SunTally::mean_B() const {
  const double n = norm(sum_B);
  return n > 1e-9 * static_cast<double>(std::max<std::size_t>(sunlit_steps, 1))
             ? (1.0 / n) * sum_B
             : Vec3{};
}

double SunTally::lit_fraction(int face) const {
  return sunlit_steps ? static_cast<double>(lit[static_cast<std::size_t>(face)]) /
                            static_cast<double>(sunlit_steps)
                      : 0.0;
}

double SunTally::above_fraction(std::size_t d) const {
  return sunlit_steps ? static_cast<double>(above[d]) / static_cast<double>(sunlit_steps) : 0.0;
}

void SunTally::add(const SunTally& o) {
  sunlit_steps += o.sunlit_steps;
  sum_B = sum_B + o.sum_B;
  nadir_sum_B = nadir_sum_B + o.nadir_sum_B;
  for (int f = 0; f < kFaces; ++f)
    lit[static_cast<std::size_t>(f)] += o.lit[static_cast<std::size_t>(f)];
  if (above.size() < o.above.size()) above.resize(o.above.size());
  for (std::size_t d = 0; d < o.above.size(); ++d) above[d] += o.above[d];
}

int SunInBody::sun_face() const {
  int best = 0;
  for (int f = 1; f < kFaces; ++f)
    if (all.lit[static_cast<std::size_t>(f)] > all.lit[static_cast<std::size_t>(best)]) best = f;
  return best;
}

int SunInBody::earth_face() const {
  // The Earth-pointing modes' nadir (Sun pointing turns the body away from the Earth);
  // every mode's when the flight never points at the Earth.
  Vec3 n;
  for (std::size_t m = 0; m < by_mode.size(); ++m)
    if (static_cast<AttitudeMode>(m) != AttitudeMode::sun_pointing)
      n = n + by_mode[m].nadir_sum_B;
  if (norm(n) == 0.0) n = all.nadir_sum_B;
  const double c[3] = {n.x, n.y, n.z};
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(c[a]) > std::abs(c[axis])) axis = a;
  return 2 * axis + (c[axis] < 0 ? 1 : 0);
}

int SunInBody::side_sun_face() const {
  // Of the two side axes, the one whose faces the Sun favours most unequally; its more
  // lit face.
  const int earth_axis = earth_face() / 2;
  int best = -1;
  long long best_gap = -1;
  for (int axis = 0; axis < 3; ++axis) {
    if (axis == earth_axis) continue;
    const auto plus = static_cast<long long>(all.lit[static_cast<std::size_t>(2 * axis)]);
    const auto minus = static_cast<long long>(all.lit[static_cast<std::size_t>(2 * axis + 1)]);
    if (std::llabs(plus - minus) > best_gap) {
      best_gap = std::llabs(plus - minus);
      best = plus >= minus ? 2 * axis : 2 * axis + 1;
    }
  }
  return best;
}

int SunInBody::cold_face() const {
  return side_sun_face() ^ 1;  // the opposite face: 2a and 2a + 1
}

SunInBody sun_in_body(const SimulationSetup& setup, const ExecutionContext& run,
                      const std::vector<Vec3>& directions, std::size_t max_steps) {
  const std::size_t steps = setup.steps();
  const std::size_t replications =
      std::clamp<std::size_t>(max_steps / std::max<std::size_t>(steps, 1), 1, setup.replications);
  const std::size_t per_replication = std::min(steps, max_steps);
  std::vector<SunInBody> parts(replications);
  parallel_for(replications, run.threads, [&](std::size_t rep, std::size_t) {
    SunInBody& part = parts[rep];
    for (SunTally& t : part.by_mode) t.above.assign(directions.size(), 0);
    Flight flight(setup, rep);
    FlightStep s;
    for (std::size_t k = 0; k < per_replication; ++k) {
      flight.next(s);
      if (s.eclipse) continue;
      SunTally& t = part.by_mode[static_cast<std::size_t>(s.mode)];
      ++t.sunlit_steps;
      t.sum_B = t.sum_B + s.sun_B;
      t.nadir_sum_B = t.nadir_sum_B + s.nadir_B;
      const double c[3] = {s.sun_B.x, s.sun_B.y, s.sun_B.z};
      for (int axis = 0; axis < 3; ++axis) {
        if (c[axis] > 0) ++t.lit[static_cast<std::size_t>(2 * axis)];
        if (c[axis] < 0) ++t.lit[static_cast<std::size_t>(2 * axis + 1)];
      }
      for (std::size_t d = 0; d < directions.size(); ++d) t.above[d] += dot(s.sun_B, directions[d]) > 0;
    }
  });
  SunInBody out;
  out.replications = replications;
  out.steps = replications * per_replication;
  out.all.above.assign(directions.size(), 0);
  for (SunTally& t : out.by_mode) t.above.assign(directions.size(), 0);
  for (const SunInBody& part : parts)  // in replication order: the same sums on any threads
    for (std::size_t m = 0; m < out.by_mode.size(); ++m) {
      out.by_mode[m].add(part.by_mode[m]);
      out.all.add(part.by_mode[m]);
    }
  return out;
}

}  // namespace stplace
