#include "stplace/model/dynamics/history.hpp"

namespace stplace {

void store_star_dcm(AttitudeHistory& h, std::size_t k, const Mat3& c_jb) {
  double* out = h.star_dcm.data() + k;
  const std::size_t s = h.star_stride;
  for (std::size_t c = 0; c < 3; ++c)
    out[3 * c * s] = c_jb.col[c].x, out[(3 * c + 1) * s] = c_jb.col[c].y,
                out[(3 * c + 2) * s] = c_jb.col[c].z;
}

AttitudeHistory allocate_history(std::size_t steps, bool with_moon, bool with_rate, bool with_slews,
                                 std::size_t relays, std::size_t parts, std::size_t rays,
                                 bool with_stars) {
  AttitudeHistory h;
  h.steps = steps;
  h.part_stride = steps;
  h.ray_blocked.resize(rays * steps);
  if (parts) {
    h.part_index.resize(parts * steps);
    h.part_angle_rad.resize(parts * steps);
  }
  if (relays) {
    h.relay_stride = steps;
    for (auto* v : {&h.relay_x, &h.relay_y, &h.relay_z}) v->resize(relays * steps);
  }
  for (auto* v :
       {&h.sun_x, &h.sun_y, &h.sun_z, &h.nadir_x, &h.nadir_y, &h.nadir_z, &h.inv_radius_per_m})
    v->resize(steps);
  if (with_moon)
    for (auto* v : {&h.moon_x, &h.moon_y, &h.moon_z, &h.moon_illumination}) v->resize(steps);
  if (with_rate) h.rate_rad_s.resize(steps);
  if (with_stars) h.star_dcm.resize(9 * steps), h.star_stride = steps;
  if (with_slews) h.slewing.resize(steps);
  h.sun_can_blind.resize(steps);
  h.eclipse.resize(steps);
  h.mode.resize(steps);
  return h;
}

}  // namespace stplace
