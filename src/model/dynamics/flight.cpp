#include "stplace/model/dynamics/flight.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "model/vector_clones.hpp"

namespace stplace {
namespace {
constexpr double kSlewTolerance_s =
    1e-9;  ///< docs/model.md 14: slewing while t - t_k0 < T - 1e-9 s
}  // namespace

double sun_fraction(EclipseModel model, Vec3 r_I_m, Vec3 sun_I, double sun_distance_au,
                    double earth_radius_m) {
  switch (model) {
    case EclipseModel::cylindrical:
      return cylindrical_sun_fraction(r_I_m, sun_I, earth_radius_m);
    case EclipseModel::conical:
      return visible_sun_fraction(r_I_m, (sun_distance_au * kAstronomicalUnit_m) * sun_I,
                                  earth_radius_m);
  }
  return 1.0;
}

// The attitude-independent part of kAnchorEvery consecutive steps, structure of arrays.
struct GeometryBlock {
  static constexpr std::size_t n = PhaseStepper::kAnchorEvery;
  // In: the stepped angles' cosines and sines (PhaseStepper::block).
  alignas(64) double cL[n], sL[n], cg[n], sg[n], cO[n], sO[n], cu[n], su[n];
  // Out: t (s after the epoch), days since J2000, r and v in I (m, m/s), the unit Sun in I,
  // 1/|r| (1/m), the visible fraction of the Sun, dcm_IL by columns (m[3 c + i]: column c,
  // component i) and the unit Sun in L.
  alignas(64) double t_s[n], days[n], rx[n], ry[n], rz[n], vx[n], vy[n], vz[n];
  alignas(64) double sx[n], sy[n], sz[n], inv_r[n], fraction[n];
  alignas(64) double m[9][n];
  alignas(64) double lx[n], ly[n], lz[n];
  // The fast form's attitude (Flight::fly_block_into): 1 where the imaging test passes,
  // 1 where the step points the Sun, dcm_LB by columns (as m), the Moon's geocentric position in I
  // (m) and illuminated fraction.
  alignas(64) double zone[n], sun_pointing[n];
  alignas(64) double lb[9][n];
  alignas(64) double mx[n], my[n], mz[n], mk[n];
  // With the body rate: the orbit rate |r x v| / |r|^2 (rad/s) and the body rate in B.
  alignas(64) double orbit_rate[n], wx[n], wy[n], wz[n];
};

namespace {

// Column j of a block's 3x3 matrices (m or lb), and the store of one.
[[gnu::always_inline]] inline Mat3 block_matrix(const double (&m)[9][GeometryBlock::n],
                                                std::size_t j) {
  Mat3 a;
  for (int col = 0; col < 3; ++col)
    a.col[col] = {m[3 * col][j], m[3 * col + 1][j], m[3 * col + 2][j]};
  return a;
}
[[gnu::always_inline]] inline void store_block_matrix(double (&m)[9][GeometryBlock::n],
                                                      std::size_t j, const Mat3& a) {
  for (int col = 0; col < 3; ++col) {
    m[3 * col][j] = a.col[col].x;
    m[3 * col + 1][j] = a.col[col].y;
    m[3 * col + 2][j] = a.col[col].z;
  }
}

// The Moon behind the solid Earth (no atmosphere): angle(d, nadir) < rho, sin rho = R_E / |r|:
// cos(angle) > cos rho, squared for angles under 90 deg, without a root. d: from the
// satellite to the Moon (m), r_hat: the satellite's unit position. & and |, not && and ||,
// so that the block's vector loop has no branch (the same values).
[[gnu::always_inline]] inline bool moon_behind_earth(Vec3 d, Vec3 r_hat, double sin_rho) {
  const double to_nadir = -dot(d, r_hat);
  return (sin_rho >= 1.0) |
         ((to_nadir > 0.0) & (to_nadir * to_nadir > (1.0 - sin_rho * sin_rho) * dot(d, d)));
}

// The orbit rate |r x v| / |r|^2 (rad/s): how fast L turns; r in m, v in m/s, inv_r 1/m.
[[gnu::always_inline]] inline double orbit_rate_rad_s(Vec3 r, Vec3 v, double inv_r) {
  return norm(cross(r, v)) * inv_r * inv_r;
}

// 1 / |(x, y, z)| in single precision: the kernels read the Moon in floats, so its root and
// division are taken in floats too (the per-step form, the tile pass and the block pass).
[[gnu::always_inline]] inline float inverse_norm(float x, float y, float z) {
  return 1.0f / std::sqrt(x * x + y * y + z * z);
}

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

Flight::Flight(const FlightSetup& setup, std::size_t replication, bool direct_trigonometry,
               bool in_blocks)
    : setup_(setup),
      orbit_(setup.elements, setup.constants, setup.j2),
      sun_(setup.sun_model, setup.epoch),
      body_triad_(
          sun_pointing_body_triad(setup.attitude.panel_normal_B, setup.attitude.secondary_B)),
      direct_trigonometry_(direct_trigonometry),
      random_(setup.seed, replication),
      t0_s_(setup.replication_start_s(replication)),
      sin_min_elevation_(std::sin(setup.attitude.min_sun_elevation_rad)),
      tan2_max_off_nadir_(std::tan(setup.attitude.max_off_nadir_rad) *
                          std::tan(setup.attitude.max_off_nadir_rad)) {
  // The Moon between exact positions 600 s apart (docs/model.md 11); the plain form (the
  // reference evaluation) takes the exact series at every step instead.
  if (setup.moon.enabled && !direct_trigonometry)
    moon_.emplace(setup.epoch.days_since_j2000, t0_s_,
                  t0_s_ + static_cast<double>(setup.steps() + 1) * setup.step_s, sun_);
  // Step k is at t_k = t0 + k dt; every angle below is linear in t (docs/model.md 3, 4).
  const double dt = setup.step_s;
  const OrbitElements& el = orbit_.elements();
  const SecularRates& rate = orbit_.rates();
  raan_ = PhaseStepper(el.raan_rad + rate.raan_rad_s * t0_s_, rate.raan_rad_s * dt);
  if (orbit_.circular()) {
    const double u_rate = rate.arg_perigee_rad_s + rate.mean_anomaly_rad_s;
    latitude_or_perigee_ =
        PhaseStepper(el.arg_perigee_rad + el.mean_anomaly_rad + u_rate * t0_s_, u_rate * dt);
  } else {
    latitude_or_perigee_ = PhaseStepper(el.arg_perigee_rad + rate.arg_perigee_rad_s * t0_s_,
                                        rate.arg_perigee_rad_s * dt);
  }
  const SunEphemeris::LinearAngles sun =
      sun_.linear_angles(setup.epoch.days_since_j2000 + t0_s_ / kSecondsPerDay);
  const double dt_days = dt / kSecondsPerDay;
  sun_longitude_ = PhaseStepper(sun.L_rad, sun.L_rate_rad_per_day * dt_days);
  sun_anomaly_ = PhaseStepper(sun.g_rad, sun.g_rate_rad_per_day * dt_days);
  for (const RelaySite& site : setup.relays) {  // constant: once, not at every step
    relay_cos_sin_.push_back(std::cos(site.longitude_rad));
    relay_cos_sin_.push_back(std::sin(site.longitude_rad));
  }
  if (in_blocks && !direct_trigonometry && !setup.orbit_table && orbit_.circular())
    block_ = std::make_unique<GeometryBlock>();
  fast_ = block_ && !setup.attitude_table && setup.relays.empty();
  if (!setup.relays.empty())
    gmst_ = PhaseStepper(gmst_rad(setup.epoch.days_since_j2000 + t0_s_ / kSecondsPerDay),
                         360.98564736629 * kDeg * dt_days);
}

Flight::~Flight() = default;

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

void Flight::draw_target() {
  // The source's rule: pitch and roll uniform on [-rho, rho], redrawn until
  // tan^2 pitch + tan^2 roll < tan^2 rho (rho in (0, 90 deg): acceptance >= pi/4).
  const double rho = setup_.attitude.max_off_nadir_rad;
  if (rho <= 0.0) {
    pitch_ = roll_ = 0.0;
  } else {
    const double limit = tan2_max_off_nadir_;
    do {
      pitch_ = random_.uniform(-rho, rho);
      roll_ = random_.uniform(-rho, rho);
    } while (std::tan(pitch_) * std::tan(pitch_) + std::tan(roll_) * std::tan(roll_) >= limit);
  }
  dcm_imaging_ = dcm_LB_imaging(pitch_, roll_);
}

FlightStep Flight::next() {
  FlightStep s;
  next(s);
  return s;
}

void Flight::next(FlightStep& s) {
  const AttitudeProfile& profile = setup_.attitude;
  const std::size_t k = k_++;
  double days = 0;
  Mat3 dcm_il;
  Vec3 sun_L;
  if (block_) {  // the vector form: the same numbers as the per-step one below
    if (!block_filled_ || k - block_k0_ >= GeometryBlock::n) fill_block(k);
    const GeometryBlock& b = *block_;
    const std::size_t j = k - block_k0_;
    s.t_s = b.t_s[j];
    days = b.days[j];
    s.sun_I = {b.sx[j], b.sy[j], b.sz[j]};
    s.state_I = {{b.rx[j], b.ry[j], b.rz[j]}, {b.vx[j], b.vy[j], b.vz[j]}};
    s.inv_r_per_m = b.inv_r[j];
    s.sun_fraction = b.fraction[j];
    dcm_il = block_matrix(b.m, j);
    sun_L = {b.lx[j], b.ly[j], b.lz[j]};
  } else {
    s.t_s = t0_s_ + static_cast<double>(k) * setup_.step_s;
    days = setup_.epoch.days_since_j2000 + s.t_s / kSecondsPerDay;
    double cos_g = 1;  // the Sun's mean anomaly, for its distance (conical shadow)
    if (direct_trigonometry_) {
      s.sun_I = sun_.direction_I(days);
      cos_g = std::cos(sun_.linear_angles(days).g_rad);
      s.state_I = setup_.orbit_table ? setup_.orbit_table->state_I(s.t_s) : orbit_.state_I(s.t_s);
    } else {
      double cL, sL, cg = 1, sg = 0;
      sun_longitude_.at(k, cL, sL);
      if (sun_.model() == SunModel::almanac) sun_anomaly_.at(k, cg, sg);
      s.sun_I = sun_.direction_I(days, cL, sL, cg, sg);
      cos_g = cg;
      OrbitAngles angles;
      raan_.at(k, angles.cos_raan, angles.sin_raan);
      if (orbit_.circular()) {
        latitude_or_perigee_.at(k, angles.cos_u, angles.sin_u);
      } else {
        latitude_or_perigee_.at(k, angles.cos_argp, angles.sin_argp);
        angles.mean_anomaly_rad =
            orbit_.elements().mean_anomaly_rad + orbit_.rates().mean_anomaly_rad_s * s.t_s;
      }
      s.state_I = setup_.orbit_table ? setup_.orbit_table->state_I(s.t_s) : orbit_.state_I(angles);
    }
    s.inv_r_per_m = 1.0 / norm(s.state_I.r_m);
    s.sun_fraction = sun_fraction(setup_.eclipse, s.state_I.r_m, s.sun_I, sun_.distance_au(cos_g),
                                  setup_.constants.earth_radius_m);
    dcm_il = dcm_IL(s.state_I);
    sun_L = apply_transpose(dcm_il, s.sun_I);
  }
  const double inv_r = s.inv_r_per_m;
  const Vec3 r_hat = inv_r * s.state_I.r_m;  // normalized(r), with 1/|r| kept for the Moon
  s.eclipse = s.sun_fraction <= 0.0;

  const bool in_slew = slew_under_way(s.t_s);
  bool drew = false;
  if (profile.imaging && dot(r_hat, s.sun_I) >= sin_min_elevation_) {
    s.mode = AttitudeMode::imaging;
    drew = imaging_step(k, in_slew);
    s.dcm_LB = dcm_imaging_;
    s.pitch_rad = pitch_;
    s.roll_rad = roll_;
  } else {
    was_imaging_ = false;
    s.pitch_rad = s.roll_rad = 0.0;
    s.dcm_LB = Mat3{};
    if (s.eclipse) {
      s.mode = AttitudeMode::eclipse;
    } else if (profile.sun_pointing) {
      s.mode = AttitudeMode::sun_pointing;
      s.dcm_LB = dcm_LB_sun_pointing(sun_L, body_triad_);
    } else {
      s.mode = AttitudeMode::nadir;
    }
  }
  s.slewing = false;
  s.rate_B = {};
  if (profile.slew) s.slewing = fly_slew(s, k > 0 && (drew || s.mode != flown_mode_));
  // The body rate only where a tracker has a rate limit (FlightSetup::body_rate).
  if (setup_.body_rate)
    s.rate_B = flown_rate_B(s.t_s, s.dcm_LB, s.slewing, s.mode,
                            orbit_rate_rad_s(s.state_I.r_m, s.state_I.v_m_s, inv_r));
  if (setup_.attitude_table) {
    // The mission's plan: dcm_LB = dcm_IL^T dcm_IB; its rate is the slerp interval's.
    Vec3 rate_B;
    const Mat3 dcm_ib = setup_.attitude_table->dcm_IB(s.t_s, &rate_B);
    s.dcm_LB = multiply(transpose(dcm_il), dcm_ib);
    s.pitch_rad = s.roll_rad = 0.0;
    if (setup_.body_rate) s.rate_B = rate_B;
  }
  s.sun_B = apply_transpose(s.dcm_LB, sun_L);
  s.nadir_B = {s.dcm_LB.col[0].z, s.dcm_LB.col[1].z, s.dcm_LB.col[2].z};  // dcm_LB^T (0, 0, 1)
  if (setup_.moon.enabled) moon_step(s, r_hat, inv_r, dcm_il, days);
  if (!setup_.relays.empty()) relay_step(s, dcm_il, days);
}

bool Flight::imaging_step(std::size_t k, bool in_slew) {
  const AttitudeProfile& profile = setup_.attitude;
  bool drew = false;
  if (!was_imaging_) {
    entry_s_ = static_cast<double>(k);  // kept as a step index: elapsed time is exact
    next_draw_ = 1;
    draw_target();  // the entry draw is made even inside a slew
    drew = true;
  } else if (profile.retarget_interval_s > 0.0) {
    const double elapsed_s = (static_cast<double>(k) - entry_s_) * setup_.step_s;
    const double due_s = static_cast<double>(next_draw_) * profile.retarget_interval_s;
    if (elapsed_s >= due_s - 1e-6) {
      // At most one draw a step: skip every due time already passed. A draw that falls
      // inside a slew is skipped too, and takes no random numbers (docs/model.md 14).
      if (!in_slew) {
        draw_target();
        drew = true;
      }
      next_draw_ =
          static_cast<std::uint64_t>(std::floor((elapsed_s + 1e-6) / profile.retarget_interval_s)) +
          1;
    }
  }
  was_imaging_ = true;
  return drew;
}

template <bool kMotion>
void Flight::block_modes(GeometryBlock& b, AttitudeHistory& h, std::size_t at, std::size_t j0,
                         std::size_t j1, std::size_t& sun_first, std::size_t& sun_last) {
  const AttitudeProfile& profile = setup_.attitude;
  const Mat3 identity;
  Mat3 slewed;
  for (std::size_t j = j0; j < j1; ++j) {
    const std::size_t k = block_k0_ + j, at_k = at + (j - j0);  // the flight's, the history's
    const bool eclipse = b.fraction[j] <= 0.0;
    const bool in_slew = kMotion && profile.slew && slew_under_way(b.t_s[j]);
    AttitudeMode mode = AttitudeMode::sun_pointing;
    const Mat3* fixed = &identity;
    bool drew = false;
    if (profile.imaging && b.zone[j] != 0.0) {
      mode = AttitudeMode::imaging;
      drew = imaging_step(k, in_slew);
      fixed = &dcm_imaging_;
    } else {
      was_imaging_ = false;
      if (eclipse) {
        mode = AttitudeMode::eclipse;
      } else if (profile.sun_pointing) {
        fixed = nullptr;  // sun_pointing_attitudes below
        sun_first = std::min(sun_first, j);
        sun_last = j;
      } else {
        mode = AttitudeMode::nadir;
      }
    }
    bool slewing = false;
    if (kMotion && profile.slew) {  // fly_slew's rules; a sun-pointing command worked out here
      const Vec3 sun_L{b.lx[j], b.ly[j], b.lz[j]};
      if (k > 0 && (drew || mode != flown_mode_))
        start_slew(b.t_s[j], fixed ? *fixed : dcm_LB_sun_pointing(sun_L, body_triad_));
      slewing = slew_under_way(b.t_s[j]);
      if (slewing) {
        slewed = slew_attitude(b.t_s[j]);
        fixed = &slewed;
      } else {
        slew_active_ = false;
      }
      // The attitude flown, for the next slew's start: the pass below works out a sun-
      // pointing one, so until a slew needs it only its Sun direction is kept.
      flown_sun_pointing_ = fixed == nullptr;
      if (fixed) flown_LB_ = *fixed;
      flown_sun_L_ = sun_L;
      flown_mode_ = mode;
      h.slewing[at_k] = slewing ? 1 : 0;
    }
    if (kMotion && setup_.body_rate) {  // a sun-pointing step's rate is zero: no attitude needed
      const Vec3 rate_B =
          flown_rate_B(b.t_s[j], fixed ? *fixed : identity, slewing, mode, b.orbit_rate[j]);
      b.wx[j] = rate_B.x, b.wy[j] = rate_B.y, b.wz[j] = rate_B.z;
    }
    b.sun_pointing[j] = fixed ? 0.0 : 1.0;
    if (fixed) store_block_matrix(b.lb, j, *fixed);
    h.eclipse[at_k] = eclipse ? 1 : 0;
    h.sun_can_blind[at_k] = (!eclipse || setup_.sun_blinding_in_eclipse) ? 1 : 0;
    h.mode[at_k] = mode;
  }
}

std::size_t Flight::fly_block_into(AttitudeHistory& h, std::size_t at, std::size_t end) {
  if (!block_filled_ || k_ - block_k0_ >= GeometryBlock::n) fill_block(k_);
  GeometryBlock& b = *block_;
  const std::size_t j0 = k_ - block_k0_;
  const std::size_t j1 = std::min(GeometryBlock::n, j0 + (end - at));
  imaging_zone(b, j0, j1, sin_min_elevation_);
  // The sequential part: the mode, the draws, the slews, and dcm_LB where it is not sun
  // pointing (or where a slew flies instead); without slews or the body rate, the code it
  // was before they joined the fast form.
  std::size_t sun_first = j1, sun_last = j0;  // the span of the sun-pointing steps
  if (setup_.body_rate) orbit_rates(b, j0, j1);
  if (setup_.attitude.slew || setup_.body_rate)
    block_modes<true>(b, h, at, j0, j1, sun_first, sun_last);
  else
    block_modes<false>(b, h, at, j0, j1, sun_first, sun_last);
  if (setup_.body_rate) record_rates(b, j0, j1, h.rate_rad_s.data() + at);
  if (sun_first < j1) sun_pointing_attitudes(b, sun_first, sun_last + 1, body_triad_);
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
  if (moon)
    record_moon(b, j0, j1, columns, setup_.constants.earth_radius_m, setup_.moon.min_illumination);
  k_ += j1 - j0;
  return j1 - j0;
}

void Flight::relay_step(FlightStep& s, const Mat3& dcm_il, double days) {
  double cos_g, sin_g;
  if (direct_trigonometry_) {
    const double g = gmst_rad(days);
    cos_g = std::cos(g), sin_g = std::sin(g);
  } else {
    gmst_.at(k_ - 1, cos_g, sin_g);
  }
  s.relay_B.resize(setup_.relays.size());
  const double R_E = setup_.constants.earth_radius_m;
  for (std::size_t j = 0; j < setup_.relays.size(); ++j) {
    const RelaySite& site = setup_.relays[j];
    // R3(-GMST) (cos lon, sin lon, 0): the angle sum, with GMST's cosine and sine stepped.
    const double c = relay_cos_sin_[2 * j], sn = relay_cos_sin_[2 * j + 1];
    const Vec3 relay_I{kGeostationaryRadius_m * (c * cos_g - sn * sin_g),
                       kGeostationaryRadius_m * (c * sin_g + sn * cos_g), 0.0};
    if (!segment_clears_sphere(s.state_I.r_m, relay_I, R_E + site.graze_m)) {
      s.relay_B[j] = {};
      continue;
    }
    const Vec3 d_B = apply_transpose(s.dcm_LB, apply_transpose(dcm_il, relay_I - s.state_I.r_m));
    s.relay_B[j] = normalized(d_B);
  }
}

bool Flight::slew_under_way(double t_s) const {
  return slew_active_ && t_s - slew_t0_s_ < slew_profile_.duration_s() - kSlewTolerance_s;
}

void Flight::start_slew(double t_s, const Mat3& command_LB) {
  // From rest, from the attitude flown at the step before.
  if (flown_sun_pointing_) flown_LB_ = dcm_LB_sun_pointing(flown_sun_L_, body_triad_);
  flown_sun_pointing_ = false;
  const BodyRotation turn = rotation_between(flown_LB_, command_LB);
  slew_path_ = EigenAxisSlew(flown_LB_, turn.axis_B);
  slew_profile_ = SlewProfile(turn.angle_rad, *setup_.attitude.slew);
  slew_t0_s_ = t_s;
  slew_active_ = slew_profile_.duration_s() > 0.0;
}

Mat3 Flight::slew_attitude(double t_s) const {
  return slew_path_.at(slew_profile_.angle_at(t_s - slew_t0_s_));
}

bool Flight::fly_slew(FlightStep& s, bool command_changed) {
  if (command_changed) start_slew(s.t_s, s.dcm_LB);
  const bool slewing = slew_under_way(s.t_s);
  if (slewing)
    s.dcm_LB = slew_attitude(s.t_s);
  else
    slew_active_ = false;
  flown_LB_ = s.dcm_LB;
  flown_sun_pointing_ = false;
  flown_mode_ = s.mode;
  return slewing;
}

Vec3 Flight::flown_rate_B(double t_s, const Mat3& dcm_LB, bool slewing, AttitudeMode mode,
                          double orbit_rate_rad_s) const {
  if (slewing)
    return body_rate_B(dcm_LB, slew_path_.axis_B(), slew_profile_.rate_at(t_s - slew_t0_s_),
                       orbit_rate_rad_s);
  // Holding, the body turns with L; sun pointing's hold counts as zero (docs/model.md 14).
  if (mode == AttitudeMode::sun_pointing) return {};
  return body_rate_B(dcm_LB, {1, 0, 0}, 0.0, orbit_rate_rad_s);
}

void Flight::moon_step(FlightStep& s, Vec3 r_hat, double inv_r, const Mat3& dcm_il,
                       double days) const {
  if (moon_) {
    moon_->at(s.t_s, s.moon_I, s.moon_illumination);
  } else {
    s.moon_I = moon_state_I(days).r_m;
    s.moon_illumination = moon_illumination(s.moon_I, s.sun_I);
  }
  const Vec3 d = s.moon_I - s.state_I.r_m;  // from the satellite: parallax
  s.moon_hidden = moon_behind_earth(d, r_hat, setup_.constants.earth_radius_m * inv_r);
  if (s.moon_hidden || s.moon_illumination < setup_.moon.min_illumination) {
    s.moon_B = {};  // it cannot blind: the history holds zero (record_step)
    return;
  }
  // Turned into body axes before it is normalised: the kernels read it in single
  // precision, so the root and the division are taken in single precision too.
  const Vec3 d_B = apply_transpose(s.dcm_LB, apply_transpose(dcm_il, d));
  const auto x = static_cast<float>(d_B.x), y = static_cast<float>(d_B.y),
             z = static_cast<float>(d_B.z);
  if (!unit_moon_) {  // fly_into normalises the tile (normalise_moon: the same operations)
    s.moon_B = {x, y, z};
    return;
  }
  const float inv = inverse_norm(x, y, z);
  s.moon_B = {x * inv, y * inv, z * inv};
}

AttitudeHistory allocate_history(std::size_t steps, const FlightSetup& setup) {
  return allocate_history(steps, setup.moon.enabled, setup.body_rate,
                          setup.attitude.slew.has_value(), setup.relays.size());
}

namespace {
// record_step's body, inlined into the history build's loop.
[[gnu::always_inline]] inline void record(AttitudeHistory& h, std::size_t k, const FlightStep& s,
                                          const FlightSetup& setup) {
  h.sun_x[k] = static_cast<float>(s.sun_B.x);
  h.sun_y[k] = static_cast<float>(s.sun_B.y);
  h.sun_z[k] = static_cast<float>(s.sun_B.z);
  h.nadir_x[k] = static_cast<float>(s.nadir_B.x);
  h.nadir_y[k] = static_cast<float>(s.nadir_B.y);
  h.nadir_z[k] = static_cast<float>(s.nadir_B.z);
  h.inv_radius_per_m[k] = static_cast<float>(s.inv_r_per_m);
  h.eclipse[k] = s.eclipse ? 1 : 0;
  h.sun_can_blind[k] = (!s.eclipse || setup.sun_blinding_in_eclipse) ? 1 : 0;
  h.mode[k] = s.mode;
  if (setup.body_rate) h.rate_rad_s[k] = static_cast<float>(norm(s.rate_B));
  if (setup.attitude.slew) h.slewing[k] = s.slewing ? 1 : 0;
  if (setup.moon.enabled) {  // moon_B is zero where the Moon cannot blind (moon_step)
    h.moon_x[k] = static_cast<float>(s.moon_B.x);
    h.moon_y[k] = static_cast<float>(s.moon_B.y);
    h.moon_z[k] = static_cast<float>(s.moon_B.z);
    h.moon_illumination[k] = static_cast<float>(s.moon_illumination);
  }
  for (std::size_t j = 0; j < setup.relays.size(); ++j) {
    const std::size_t at = j * h.relay_stride + k;
    h.relay_x[at] = static_cast<float>(s.relay_B[j].x);
    h.relay_y[at] = static_cast<float>(s.relay_B[j].y);
    h.relay_z[at] = static_cast<float>(s.relay_B[j].z);
  }
}
}  // namespace

void record_step(AttitudeHistory& h, std::size_t k, const FlightStep& s, const FlightSetup& setup) {
  record(h, k, s, setup);
}

namespace {
// Flight::moon_step's normalisation of the Moon's body direction, over a tile: the same
// single-precision operations (so the same bits), zero left zero (where it cannot blind),
// in a loop the compiler vectorises.
STPLACE_AVX2_CLONES
void normalise_moon(float* x, float* y, float* z, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const float n2 = x[i] * x[i] + y[i] * y[i] + z[i] * z[i];
    const float inv = n2 > 0.0f ? 1.0f / std::sqrt(n2) : 0.0f;
    x[i] *= inv;
    y[i] *= inv;
    z[i] *= inv;
  }
}
}  // namespace

void fly_into(Flight& flight, const FlightSetup& setup, AttitudeHistory& h, std::size_t begin,
              std::size_t end) {
  if (flight.fast_) {  // the Moon comes normalised (record_moon)
    for (std::size_t k = begin; k < end;) k += flight.fly_block_into(h, k, end);
    return;
  }
  FlightStep s;
  flight.unit_moon_ = false;
  for (std::size_t k = begin; k < end; ++k) {
    flight.next(s);
    record(h, k, s, setup);
  }
  flight.unit_moon_ = true;
  if (setup.moon.enabled)
    normalise_moon(h.moon_x.data() + begin, h.moon_y.data() + begin, h.moon_z.data() + begin,
                   end - begin);
}

void fly_in_tiles(const FlightSetup& setup, std::size_t replication, std::size_t tile_steps,
                  const std::function<void(const AttitudeHistory& tile)>& each) {
  AttitudeHistory tile = allocate_history(tile_steps, setup);
  Flight flight(setup, replication);
  const std::size_t K = setup.steps();
  for (std::size_t begin = 0; begin < K; begin += tile_steps) {
    tile.steps = std::min(K - begin, tile_steps);
    fly_into(flight, setup, tile, 0, tile.steps);
    each(tile);
  }
}

void build_history_into(const FlightSetup& setup, std::size_t replication, AttitudeHistory& h) {
  if (h.steps != setup.steps() || h.mode.size() != setup.steps() ||
      h.moon_x.size() != (setup.moon.enabled ? setup.steps() : 0) ||
      h.rate_rad_s.size() != (setup.body_rate ? setup.steps() : 0) ||
      h.slewing.size() != (setup.attitude.slew ? setup.steps() : 0) ||
      h.relay_x.size() != setup.relays.size() * setup.steps())
    h = allocate_history(setup.steps(), setup);
  Flight flight(setup, replication);
  fly_into(flight, setup, h, 0, h.steps);
}

AttitudeHistory build_history(const FlightSetup& setup, std::size_t replication) {
  AttitudeHistory h;
  build_history_into(setup, replication, h);
  return h;
}

}  // namespace stplace
