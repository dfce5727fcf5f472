// The flight's block form (flight_block.hpp): the vector passes over a block's steps, and
// the fast form of the history build that flies a block's steps pass by pass
// (Flight::fly_block_into) instead of one FlightStep at a time.
#include <algorithm>
#include <cmath>
#include <iterator>

#include "model/dynamics/flight_block.hpp"
#include "model/vector_clones.hpp"
#include "stplace/model/dynamics/flight.hpp"

namespace stplace {

using namespace detail;

namespace {

struct BlockConstants {
  const Orbit& orbit;
  const SunEphemeris& sun;
  double t0_s, step_s, epoch_days, earth_radius_m;
  std::size_t k0;
};

// The formulas of Flight::next's per-step form (the same inline functions, so the same
// bits: tests/model/dynamics/test_phase.cpp compares them), over independent steps, without a
// branch so that the compiler vectorises the loop.
template <bool almanac>
[[gnu::always_inline]] inline void fill_geometry_of(const BlockConstants& c, GeometryBlock& b) {
  constexpr std::size_t n = GeometryBlock::n;
  // The step indices as doubles first: x86 has no vector conversion from 64-bit integers
  // before AVX-512 (the same exact values).
  alignas(64) double index[n];
  for (std::size_t j = 0; j < n; ++j) index[j] = static_cast<double>(c.k0 + j);
  for (std::size_t j = 0; j < n; ++j) {
    const double t = c.t0_s + index[j] * c.step_s;
    const double days = c.epoch_days + t / kSecondsPerDay;
    const Vec3 sun = almanac ? c.sun.almanac_direction_I(days, b.cL[j], b.sL[j], b.cg[j], b.sg[j])
                             : c.sun.paper_direction_I(b.cL[j], b.sL[j]);
    OrbitAngles angles;
    angles.cos_raan = b.cO[j];
    angles.sin_raan = b.sO[j];
    angles.cos_u = b.cu[j];
    angles.sin_u = b.su[j];
    const StateVector st = c.orbit.circular_state_I(angles);
    const double inv_r = 1.0 / norm(st.r_m);
    // The conical model's fraction replaces it afterwards (Flight::fill_block).
    const double fraction = cylindrical_sun_fraction(st.r_m, sun, c.earth_radius_m);
    const Mat3 il = dcm_IL(st);
    const Vec3 sun_L = apply_transpose(il, sun);
    b.t_s[j] = t;
    b.days[j] = days;
    b.rx[j] = st.r_m.x, b.ry[j] = st.r_m.y, b.rz[j] = st.r_m.z;
    b.vx[j] = st.v_m_s.x, b.vy[j] = st.v_m_s.y, b.vz[j] = st.v_m_s.z;
    b.sx[j] = sun.x, b.sy[j] = sun.y, b.sz[j] = sun.z;
    b.inv_r[j] = inv_r;
    b.fraction[j] = fraction;
    for (int col = 0; col < 3; ++col) {  // not store_block_matrix: GCC then leaves it scalar
      b.m[3 * col][j] = il.col[col].x;
      b.m[3 * col + 1][j] = il.col[col].y;
      b.m[3 * col + 2][j] = il.col[col].z;
    }
    b.lx[j] = sun_L.x, b.ly[j] = sun_L.y, b.lz[j] = sun_L.z;
  }
}

STPLACE_AVX2_CLONES
void fill_geometry(const BlockConstants& c, GeometryBlock& b) {
  if (c.sun.model() == SunModel::almanac)
    fill_geometry_of<true>(c, b);
  else
    fill_geometry_of<false>(c, b);
}

// PhaseStepper::block (inline) compiled into the clones, so that its angle sums run in
// AVX2 vectors where the CPU has them.
STPLACE_AVX2_CLONES
void block_angles(const PhaseStepper& angle, std::size_t k0, double* c, double* s) {
  angle.block(k0, c, s);
}

// decided_sun_fraction over a block (orbit.hpp): one vector pass. `distance_m`: the Sun's
// distance at each step.
STPLACE_AVX2_CLONES
void decide_sun_fraction(GeometryBlock& b, const double* distance_m, double earth_radius_m) {
  for (std::size_t j = 0; j < GeometryBlock::n; ++j)
    b.fraction[j] =
        decided_sun_fraction({b.rx[j], b.ry[j], b.rz[j]},
                             distance_m[j] * Vec3{b.sx[j], b.sy[j], b.sz[j]}, earth_radius_m);
}

// The conical fraction of every step of the block when none is near a shadow edge
// (far_from_shadow_edges, orbit.hpp: six or seven blocks of an orbit's nine): into
// b.fraction, and true; false (b.fraction untouched) when a step needs the cones.
STPLACE_AVX2_CLONES
bool fraction_far_from_edges(GeometryBlock& b, const double* distance_m, double earth_radius_m) {
  alignas(64) double quick[GeometryBlock::n];
  for (std::size_t j = 0; j < GeometryBlock::n; ++j)
    quick[j] = far_from_shadow_edges({b.rx[j], b.ry[j], b.rz[j]}, {b.sx[j], b.sy[j], b.sz[j]},
                                     distance_m[j], earth_radius_m);
  std::int64_t undecided = 0;  // 64-bit, as the doubles' lanes: the reduction vectorises
  for (std::size_t j = 0; j < GeometryBlock::n; ++j) undecided += std::isnan(quick[j]) ? 1 : 0;
  if (undecided != 0) return false;
  std::copy(std::begin(quick), std::end(quick), std::begin(b.fraction));
  return true;
}

// The fast form's first pass over steps [j0, j1) of a block: Flight::next's imaging-zone
// test, dot(r_hat, S) >= sin h_min, into b.zone.
STPLACE_AVX2_CLONES
void imaging_zone(GeometryBlock& b, std::size_t j0, std::size_t j1, double sin_min_elevation) {
  for (std::size_t j = j0; j < j1; ++j) {
    const Vec3 r_hat = b.inv_r[j] * Vec3{b.rx[j], b.ry[j], b.rz[j]};
    b.zone[j] = dot(r_hat, {b.sx[j], b.sy[j], b.sz[j]}) >= sin_min_elevation ? 1.0 : 0.0;
  }
}

// The sun-pointing attitude into b.lb on the steps of [j0, j1) where b.sun_pointing is 1
// (the others keep theirs): after the sequential pass, over the span of the sun-pointing
// steps only, because its three roots and two divisions are most of the attitude's cost.
STPLACE_AVX2_CLONES
void sun_pointing_attitudes(GeometryBlock& b, std::size_t j0, std::size_t j1,
                            const Mat3& body_triad) {
  for (std::size_t j = j0; j < j1; ++j) {
    const Mat3 lb = dcm_LB_sun_pointing({b.lx[j], b.ly[j], b.lz[j]}, body_triad);
    const bool here = b.sun_pointing[j] != 0.0;
    for (int col = 0; col < 3; ++col) {
      b.lb[3 * col][j] = here ? lb.col[col].x : b.lb[3 * col][j];
      b.lb[3 * col + 1][j] = here ? lb.col[col].y : b.lb[3 * col + 1][j];
      b.lb[3 * col + 2][j] = here ? lb.col[col].z : b.lb[3 * col + 2][j];
    }
  }
}

// The body rate's two roots a step, out of the sequential pass (where each would wait for
// the step before): the orbit rate before it, |omega_B| after it (Flight::next's norms).
STPLACE_AVX2_CLONES
void orbit_rates(GeometryBlock& b, std::size_t j0, std::size_t j1) {
  for (std::size_t j = j0; j < j1; ++j) {
    b.orbit_rate[j] =
        orbit_rate_rad_s({b.rx[j], b.ry[j], b.rz[j]}, {b.vx[j], b.vy[j], b.vz[j]}, b.inv_r[j]);
  }
}

// The yaw-steered frame of every step of [j0, j1) (docs/model.md 19), as Flight::next's.
STPLACE_AVX2_CLONES
void yaw_angles(GeometryBlock& b, std::size_t j0, std::size_t j1, double earth_rotation_rad_s) {
  for (std::size_t j = j0; j < j1; ++j) {
    const StateVector st{{b.rx[j], b.ry[j], b.rz[j]}, {b.vx[j], b.vy[j], b.vz[j]}};
    const std::array<double, 2> cs =
        yaw_steering_cs(st, block_matrix(b.m, j), earth_rotation_rad_s);
    b.yc[j] = cs[0];
    b.ys[j] = cs[1];
  }
}

STPLACE_AVX2_CLONES
void record_rates(const GeometryBlock& b, std::size_t j0, std::size_t j1, float* rate_rad_s) {
  for (std::size_t i = 0; i < j1 - j0; ++i) {
    const std::size_t j = j0 + i;
    rate_rad_s[i] = static_cast<float>(norm(Vec3{b.wx[j], b.wy[j], b.wz[j]}));
  }
}

// Where the fast form's last pass writes step j0 of the block (history columns).
struct HistoryColumns {
  float *sun_x, *sun_y, *sun_z, *nadir_x, *nadir_y, *nadir_z, *inv_r;
  float *moon_x, *moon_y, *moon_z, *moon_k;
};

// The fast form's last passes: Flight::next's body-frame vectors and record_step's
// conversions over steps [j0, j1); then moon_step's Moon, in a loop of its own (one loop for both
// spills registers). The columns alias neither each other nor the block: ivdep says so, or GCC
// would need more run-time alias checks than it makes (ten) and leave the loops scalar.
STPLACE_AVX2_CLONES
void record_block(const GeometryBlock& b, std::size_t j0, std::size_t j1, const HistoryColumns& h) {
#pragma GCC ivdep
  for (std::size_t i = 0; i < j1 - j0; ++i) {
    const std::size_t j = j0 + i;
    const Mat3 lb = block_matrix(b.lb, j);
    const Vec3 sun_B = apply_transpose(lb, {b.lx[j], b.ly[j], b.lz[j]});
    h.sun_x[i] = static_cast<float>(sun_B.x);
    h.sun_y[i] = static_cast<float>(sun_B.y);
    h.sun_z[i] = static_cast<float>(sun_B.z);
    h.nadir_x[i] = static_cast<float>(lb.col[0].z);  // dcm_LB^T (0, 0, 1)
    h.nadir_y[i] = static_cast<float>(lb.col[1].z);
    h.nadir_z[i] = static_cast<float>(lb.col[2].z);
    h.inv_r[i] = static_cast<float>(b.inv_r[j]);
  }
}

STPLACE_AVX2_CLONES
void record_moon(const GeometryBlock& b, std::size_t j0, std::size_t j1, const HistoryColumns& h,
                 double earth_radius_m, double min_illumination) {
#pragma GCC ivdep
  for (std::size_t i = 0; i < j1 - j0; ++i) {
    const std::size_t j = j0 + i;
    const double inv_r = b.inv_r[j];
    const Vec3 r{b.rx[j], b.ry[j], b.rz[j]};
    const Vec3 r_hat = inv_r * r;
    const Vec3 d = Vec3{b.mx[j], b.my[j], b.mz[j]} - r;
    const double sin_rho = earth_radius_m * inv_r;
    const bool blank = moon_behind_earth(d, r_hat, sin_rho) | (b.mk[j] < min_illumination);
    const Vec3 d_B =
        apply_transpose(block_matrix(b.lb, j), apply_transpose(block_matrix(b.m, j), d));
    // Normalised in single precision: moon_step's operations, which normalise_moon repeats
    // over a tile in the step-by-step form.
    const auto x = static_cast<float>(d_B.x), y = static_cast<float>(d_B.y),
               z = static_cast<float>(d_B.z);
    const float inv = inverse_norm(x, y, z);
    h.moon_x[i] = blank ? 0.0f : x * inv;
    h.moon_y[i] = blank ? 0.0f : y * inv;
    h.moon_z[i] = blank ? 0.0f : z * inv;
    h.moon_k[i] = static_cast<float>(b.mk[j]);
  }
}

}  // namespace

void Flight::fill_block(std::size_t k0) {
  GeometryBlock& b = *block_;
  block_angles(sun_longitude_, k0, b.cL, b.sL);
  if (sun_.model() == SunModel::almanac) {
    block_angles(sun_anomaly_, k0, b.cg, b.sg);
  } else {
    std::fill(std::begin(b.cg), std::end(b.cg), 1.0);
    std::fill(std::begin(b.sg), std::end(b.sg), 0.0);
  }
  block_angles(raan_, k0, b.cO, b.sO);
  block_angles(latitude_or_perigee_, k0, b.cu, b.su);
  fill_geometry({orbit_, sun_, t0_s_, setup_.step_s, setup_.epoch.days_since_j2000,
                 setup_.constants.earth_radius_m, k0},
                b);
  if (setup_.eclipse == EclipseModel::conical) {
    // The cone's quick decisions for every step in one vector pass, its exact formula
    // (inverse trigonometry, branches) only for the steps they leave open.
    alignas(64) double distance_m[GeometryBlock::n];
    for (std::size_t j = 0; j < GeometryBlock::n; ++j)
      distance_m[j] = sun_.distance_au(b.cg[j]) * kAstronomicalUnit_m;
    // Most blocks are nowhere near a shadow edge: no cone for them.
    if (!fraction_far_from_edges(b, distance_m, setup_.constants.earth_radius_m))
      decide_sun_fraction(b, distance_m, setup_.constants.earth_radius_m);
    for (std::size_t j = 0; j < GeometryBlock::n; ++j)
      if (std::isnan(b.fraction[j]))
        b.fraction[j] = visible_sun_fraction({b.rx[j], b.ry[j], b.rz[j]},
                                             distance_m[j] * Vec3{b.sx[j], b.sy[j], b.sz[j]},
                                             setup_.constants.earth_radius_m);
  }
  block_k0_ = k0;
  block_filled_ = true;
}

template <bool kMotion>
void Flight::block_modes(GeometryBlock& b, AttitudeHistory& h, std::size_t at, std::size_t j0,
                         std::size_t j1, std::size_t& sun_first, std::size_t& sun_last) {
  const AttitudeProfile& profile = setup_.attitude;
  const Mat3 identity;
  Mat3 slewed, steered;
  for (std::size_t j = j0; j < j1; ++j) {
    const std::size_t k = block_k0_ + j, at_k = at + (j - j0);  // the flight's, the history's
    const bool eclipse = b.fraction[j] <= 0.0;
    const bool in_slew = kMotion && profile.slew && motion_.slewing_at(b.t_s[j]);
    const Guidance::Decision d =
        guidance_.decide(k, profile.imaging && b.zone[j] != 0.0, eclipse, in_slew);
    const Mat3* fixed = &identity;  // the commanded attitude; null: sun pointing, worked out below
    if (d.mode == AttitudeMode::imaging) {
      fixed = &guidance_.imaging_attitude();
    } else if (d.mode == AttitudeMode::sun_pointing) {
      fixed = nullptr;  // sun_pointing_attitudes below
      sun_first = std::min(sun_first, j);
      sun_last = j;
    }
    if (fixed && profile.yaw_steering) {  // imaging, eclipse and nadir refer to Y (model.md 19)
      steered = multiply(dcm_LY({b.yc[j], b.ys[j]}), *fixed);
      fixed = &steered;
    }
    bool slewing = false;
    if (kMotion && profile.slew) {
      const Vec3 sun_L{b.lx[j], b.ly[j], b.lz[j]};
      slewing = motion_.fly_deferred(b.t_s[j], d.mode,
                                     k > 0 && (d.drew || d.mode != motion_.flown_mode()), sun_L,
                                     fixed, slewed);
      h.slewing[at_k] = slewing ? 1 : 0;
    }
    if (kMotion && setup_.body_rate) {  // a sun-pointing step's rate is zero: no attitude needed
      const Vec3 rate_B =
          motion_.rate_B(b.t_s[j], fixed ? *fixed : identity, slewing, d.mode, b.orbit_rate[j]);
      b.wx[j] = rate_B.x, b.wy[j] = rate_B.y, b.wz[j] = rate_B.z;
    }
    b.sun_pointing[j] = fixed ? 0.0 : 1.0;
    if (fixed) store_block_matrix(b.lb, j, *fixed);
    h.eclipse[at_k] = eclipse ? 1 : 0;
    h.sun_can_blind[at_k] = (!eclipse || setup_.sun_blinding_in_eclipse) ? 1 : 0;
    h.mode[at_k] = d.mode;
  }
}

std::size_t Flight::fly_block_into(AttitudeHistory& h, std::size_t at, std::size_t end) {
  if (!block_filled_ || k_ - block_k0_ >= GeometryBlock::n) fill_block(k_);
  GeometryBlock& b = *block_;
  const std::size_t j0 = k_ - block_k0_;
  const std::size_t j1 = std::min(GeometryBlock::n, j0 + (end - at));
  imaging_zone(b, j0, j1, guidance_.sin_min_elevation());
  // The sequential part: the mode, the draws, the slews, and dcm_LB where it is not sun
  // pointing (or where a slew flies instead); without slews or the body rate, the code it
  // was before they joined the fast form.
  std::size_t sun_first = j1, sun_last = j0;  // the span of the sun-pointing steps
  if (setup_.body_rate) orbit_rates(b, j0, j1);
  if (setup_.attitude.yaw_steering) yaw_angles(b, j0, j1, setup_.attitude.earth_rotation_rad_s);
  if (setup_.attitude.slew || setup_.body_rate)
    block_modes<true>(b, h, at, j0, j1, sun_first, sun_last);
  else
    block_modes<false>(b, h, at, j0, j1, sun_first, sun_last);
  if (setup_.body_rate) record_rates(b, j0, j1, h.rate_rad_s.data() + at);
  if (sun_first < j1) sun_pointing_attitudes(b, sun_first, sun_last + 1, guidance_.body_triad());
  const bool moon = setup_.moon.enabled;
  if (moon) moon_->at_many(b.t_s + j0, j1 - j0, b.mx + j0, b.my + j0, b.mz + j0, b.mk + j0);
  const HistoryColumns columns{h.sun_x.data() + at,
                               h.sun_y.data() + at,
                               h.sun_z.data() + at,
                               h.nadir_x.data() + at,
                               h.nadir_y.data() + at,
                               h.nadir_z.data() + at,
                               h.inv_radius_per_m.data() + at,
                               moon ? h.moon_x.data() + at : nullptr,
                               moon ? h.moon_y.data() + at : nullptr,
                               moon ? h.moon_z.data() + at : nullptr,
                               moon ? h.moon_illumination.data() + at : nullptr};
  record_block(b, j0, j1, columns);
  // The parts' drives (docs/model.md 20), step after step: each holds its angle in eclipse;
  // then the devices' rays to the Sun (relays fly the step form).
  if (!drives_.empty() || !setup_.rays.empty()) {
    std::vector<double> phi(drives_.size());
    for (std::size_t j = j0; j < j1; ++j) {
      const std::size_t k = at + (j - j0);
      const Vec3 sun_B = apply_transpose(block_matrix(b.lb, j), {b.lx[j], b.ly[j], b.lz[j]});
      for (std::size_t p = 0; p < drives_.size(); ++p) {
        phi[p] = drives_[p].next(sun_B, b.fraction[j] <= 0.0);
        h.part_index[p * h.part_stride + k] = setup_.parts[p].table_index(phi[p]);
        h.part_angle_rad[p * h.part_stride + k] = static_cast<float>(phi[p]);
      }
      for (std::size_t r = 0; r < setup_.rays.size(); ++r)
        h.ray_blocked[r * h.part_stride + k] = setup_.rays[r].test->blocked(sun_B, phi) ? 1 : 0;
    }
  }
  if (setup_.star_attitude)  // docs/model.md 21: the attitude in J2000 axes
    for (std::size_t j = j0; j < j1; ++j)
      store_star_dcm(h, at + (j - j0),
                     star_attitude(j2000_from_I_, block_matrix(b.m, j), block_matrix(b.lb, j)));
  if (moon)
    record_moon(b, j0, j1, columns, setup_.constants.earth_radius_m, setup_.moon.min_illumination);
  k_ += j1 - j0;
  return j1 - j0;
}

}  // namespace stplace
