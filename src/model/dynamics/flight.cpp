#include "stplace/model/dynamics/flight.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "model/dynamics/flight_block.hpp"
#include "model/vector_clones.hpp"

namespace stplace {

using namespace detail;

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

Flight::Flight(const FlightSetup& setup, std::size_t replication, bool direct_trigonometry,
               bool in_blocks)
    : setup_(setup),
      orbit_(setup.elements, setup.constants, setup.j2),
      sun_(setup.sun_model, setup.epoch),
      direct_trigonometry_(direct_trigonometry),
      t0_s_(setup.replication_start_s(replication)),
      guidance_(setup.attitude, setup.step_s, RandomStream(setup.seed, replication)),
      motion_(setup.attitude.slew, guidance_.body_triad()) {
  for (const PartDrive& d : setup.parts) drives_.emplace_back(d);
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
  if (setup.star_attitude)  // docs/model.md 21: eraPmat06 at the replication's start
    j2000_from_I_ = transpose(gcrf_to_I(setup.epoch.days_since_j2000 + t0_s_ / kSecondsPerDay));
  if (!setup.relays.empty())
    gmst_ = PhaseStepper(gmst_rad(setup.epoch.days_since_j2000 + t0_s_ / kSecondsPerDay),
                         360.98564736629 * kDeg * dt_days);
}

Flight::~Flight() = default;

// Never inlined: the block form (another file, vector clones) calls the same code.
[[gnu::noinline]] Mat3 star_attitude(const Mat3& j2000_from_I, const Mat3& dcm_IL,
                                     const Mat3& dcm_LB) {
  return multiply(j2000_from_I, multiply(dcm_IL, dcm_LB));
}

FlightStep Flight::next() {
  FlightStep s;
  next(s);
  return s;
}

Flight::Frame Flight::environment_step(std::size_t k, FlightStep& s) {
  Frame f;
  if (block_) {  // the vector form: the same numbers as the per-step one below
    if (!block_filled_ || k - block_k0_ >= GeometryBlock::n) fill_block(k);
    const GeometryBlock& b = *block_;
    const std::size_t j = k - block_k0_;
    s.t_s = b.t_s[j];
    f.days = b.days[j];
    s.sun_I = {b.sx[j], b.sy[j], b.sz[j]};
    s.state_I = {{b.rx[j], b.ry[j], b.rz[j]}, {b.vx[j], b.vy[j], b.vz[j]}};
    s.inv_r_per_m = b.inv_r[j];
    s.sun_fraction = b.fraction[j];
    f.dcm_il = block_matrix(b.m, j);
    f.sun_L = {b.lx[j], b.ly[j], b.lz[j]};
  } else {
    s.t_s = t0_s_ + static_cast<double>(k) * setup_.step_s;
    f.days = setup_.epoch.days_since_j2000 + s.t_s / kSecondsPerDay;
    double cos_g = 1;  // the Sun's mean anomaly, for its distance (conical shadow)
    if (direct_trigonometry_) {
      s.sun_I = sun_.direction_I(f.days);
      cos_g = std::cos(sun_.linear_angles(f.days).g_rad);
      s.state_I = setup_.orbit_table ? setup_.orbit_table->state_I(s.t_s) : orbit_.state_I(s.t_s);
    } else {
      double cL, sL, cg = 1, sg = 0;
      sun_longitude_.at(k, cL, sL);
      if (sun_.model() == SunModel::almanac) sun_anomaly_.at(k, cg, sg);
      s.sun_I = sun_.direction_I(f.days, cL, sL, cg, sg);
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
    f.dcm_il = dcm_IL(s.state_I);
    f.sun_L = apply_transpose(f.dcm_il, s.sun_I);
  }
  s.eclipse = s.sun_fraction <= 0.0;
  return f;
}

void Flight::next(FlightStep& s) {
  const AttitudeProfile& profile = setup_.attitude;
  const std::size_t k = k_++;
  const Frame f = environment_step(k, s);
  const double inv_r = s.inv_r_per_m;
  const Vec3 r_hat = inv_r * s.state_I.r_m;  // normalized(r), with 1/|r| kept for the Moon

  // Guidance: the mode and the attitude it commands.
  const Guidance::Decision d = guidance_.decide(k, guidance_.in_imaging_zone(r_hat, s.sun_I),
                                                s.eclipse, motion_.slewing_at(s.t_s));
  s.mode = d.mode;
  s.pitch_rad = s.roll_rad = 0.0;
  s.dcm_LB = Mat3{};
  if (d.mode == AttitudeMode::imaging) {
    s.dcm_LB = guidance_.imaging_attitude();
    s.pitch_rad = guidance_.pitch_rad();
    s.roll_rad = guidance_.roll_rad();
  } else if (d.mode == AttitudeMode::sun_pointing) {
    s.dcm_LB = guidance_.sun_pointing_attitude(f.sun_L);
  }
  if (profile.yaw_steering) {  // docs/model.md 19: imaging, eclipse and nadir refer to Y
    const std::array<double, 2> cs =
        yaw_steering_cs(s.state_I, f.dcm_il, profile.earth_rotation_rad_s);
    s.yaw_rad = std::atan2(cs[1], cs[0]);
    if (d.mode != AttitudeMode::sun_pointing) s.dcm_LB = multiply(dcm_LY(cs), s.dcm_LB);
  }

  // The motion: the slew towards a changed command, the body rate (only where a tracker
  // has a rate limit: FlightSetup::body_rate), or the mission's attitude plan instead.
  s.slewing = false;
  s.rate_B = {};
  if (profile.slew)
    s.slewing =
        motion_.fly(s.t_s, s.mode, k > 0 && (d.drew || s.mode != motion_.flown_mode()), s.dcm_LB);
  if (setup_.body_rate)
    s.rate_B = motion_.rate_B(s.t_s, s.dcm_LB, s.slewing, s.mode,
                              orbit_rate_rad_s(s.state_I.r_m, s.state_I.v_m_s, inv_r));
  if (setup_.attitude_table) {
    // The mission's plan: dcm_LB = dcm_IL^T dcm_IB; its rate is the slerp interval's.
    Vec3 rate_B;
    const Mat3 dcm_ib = setup_.attitude_table->dcm_IB(s.t_s, &rate_B);
    s.dcm_LB = multiply(transpose(f.dcm_il), dcm_ib);
    s.pitch_rad = s.roll_rad = 0.0;
    if (setup_.body_rate) s.rate_B = rate_B;
  }

  // The directions the trackers' tests read, in body axes.
  if (setup_.star_attitude) s.dcm_JB = star_attitude(j2000_from_I_, f.dcm_il, s.dcm_LB);
  s.sun_B = apply_transpose(s.dcm_LB, f.sun_L);
  s.nadir_B = {s.dcm_LB.col[0].z, s.dcm_LB.col[1].z, s.dcm_LB.col[2].z};  // dcm_LB^T (0, 0, 1)
  if (setup_.moon.enabled) moon_step(s, r_hat, inv_r, f.dcm_il, f.days);
  if (!setup_.relays.empty()) relay_step(s, f.dcm_il, f.days);
  s.part_angle_rad.resize(drives_.size());
  for (std::size_t p = 0; p < drives_.size(); ++p)  // docs/model.md 20
    s.part_angle_rad[p] = drives_[p].next(s.sun_B, s.eclipse);
  s.ray_blocked.resize(setup_.rays.size());
  for (std::size_t r = 0; r < setup_.rays.size(); ++r) {  // the devices' rays
    const RayWatch& w = setup_.rays[r];
    const Vec3 d = w.relay < 0 ? s.sun_B : s.relay_B[static_cast<std::size_t>(w.relay)];
    s.ray_blocked[r] = norm(d) > 0.5 && w.test->blocked(d, s.part_angle_rad) ? 1 : 0;
  }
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
                          setup.attitude.slew.has_value(), setup.relays.size(), setup.parts.size(),
                          setup.rays.size(), setup.star_attitude);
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
  for (std::size_t p = 0; p < setup.parts.size(); ++p) {
    h.part_index[p * h.part_stride + k] = setup.parts[p].table_index(s.part_angle_rad[p]);
    h.part_angle_rad[p * h.part_stride + k] = static_cast<float>(s.part_angle_rad[p]);
  }
  for (std::size_t r = 0; r < setup.rays.size(); ++r)
    h.ray_blocked[r * h.part_stride + k] = s.ray_blocked[r];
  if (setup.star_attitude) store_star_dcm(h, k, s.dcm_JB);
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
      h.relay_x.size() != setup.relays.size() * setup.steps() ||
      h.part_index.size() != setup.parts.size() * setup.steps() ||
      h.ray_blocked.size() != setup.rays.size() * setup.steps() ||
      h.star_dcm.size() != (setup.star_attitude ? 9 * setup.steps() : 0))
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
