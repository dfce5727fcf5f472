#pragma once
// One replication's flight, step by step (docs/model.md sections 2, 6 and 9):
// orbit, Sun, the attitude mode and the attitude at every step. Nothing here
// depends on where trackers are mounted; the AttitudeHistory built from it
// is what every placement is then evaluated on.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/dynamics/attitude_motion.hpp"
#include "stplace/model/dynamics/drive.hpp"
#include "stplace/model/dynamics/ephemeris.hpp"
#include "stplace/model/dynamics/guidance.hpp"
#include "stplace/model/dynamics/history.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/dynamics/phase.hpp"
#include "stplace/model/environment/moon.hpp"
#include "stplace/model/environment/relay.hpp"
#include "stplace/model/environment/sun.hpp"
#include "stplace/model/environment/time.hpp"
#include "stplace/model/rng.hpp"

namespace stplace {

/// The Earth's shadow: the cylinder of docs/model.md section 6, or the cones of section 13
/// (umbra and penumbra, the visible fraction of the solar disc).
enum class EclipseModel { cylindrical, conical };

/// The visible fraction of the solar disc from r by `model` (cylindrical: 1 or 0);
/// r in m, the Sun's unit direction and distance (au) in the same axes. Eclipse, the
/// attitude mode and the Sun-blinding exemption, is a fraction of 0: the umbra.
double sun_fraction(EclipseModel model, Vec3 r_I_m, Vec3 sun_I, double sun_distance_au,
                    double earth_radius_m);

/// The Moon in the history (docs/model.md section 11), on when a tracker has a Moon exclusion.
struct MoonSetup {
  bool enabled = false;
  /// The least moon_min_illumination of the trackers with a Moon exclusion: steps with a
  /// dimmer Moon store no Moon direction (it can blind none of them).
  double min_illumination = 0;
};

/// Everything needed to fly every replication of a problem: the physics (epoch, Earth,
/// orbit, Sun, Moon, relays, eclipse rule, attitude law, tables), the time grid, and the
/// Monte Carlo draws (replications, seed, epoch spread), which choose each replication's
/// random stream and start. What an evaluation measures of the flight is not here:
/// SimulationSetup (stplace/simulation/simulation.hpp) adds it.
struct FlightSetup {
  Epoch epoch;
  Constants constants;
  OrbitElements elements;
  J2Switches j2;
  SunModel sun_model = SunModel::almanac;
  EclipseModel eclipse = EclipseModel::cylindrical;  ///< models.eclipse
  MoonSetup moon;
  /// The data relays of the relay antennas (docs/model.md 17): the history holds the unit
  /// direction to each, in body axes, zero where the Earth hides it. Empty: none.
  std::vector<RelaySite> relays;
  /// The body rate in the history (`rate_rad_s`): on when a tracker has a rate limit.
  bool body_rate = false;
  bool sun_blinding_in_eclipse = false;  ///< the `paper` preset counts Sun blinding in eclipse
  AttitudeProfile attitude;
  /// orbit.oem_file (docs/model.md 18): the state at every step from this table instead of
  /// the elements (which then hold the first record's osculating elements, for summaries).
  std::shared_ptr<const OrbitEphemeris> orbit_table;
  /// attitude.aem_file: the attitude at every step from this plan; the modes are still
  /// decided (they label the steps) but no longer choose the attitude.
  std::shared_ptr<const AttitudeEphemeris> attitude_table;
  /// The parts on drives (docs/model.md 20): the history holds each one's angle at every
  /// step, as the index of its nearest tabulated angle (PartDrive::table_index).
  std::vector<PartDrive> parts;
  /// The devices' rays through the structure (docs/model.md 20): the history holds each
  /// one's verdict at every step (1: the ray meets the structure).
  std::vector<RayWatch> rays;
  /// Some tracker has the star test (docs/model.md 21): the history keeps the attitude in
  /// J2000 axes (AttitudeHistory::star_dcm).
  bool star_attitude = false;
  double duration_s = 86400;
  double step_s = 10;
  std::size_t replications = 16;
  std::uint64_t seed = 1;
  double epoch_spread_days = 0;  ///< replication r starts r * D / R days after the epoch

  std::size_t steps() const { return step_count(duration_s, step_s); }
  /// t0_r: where replication r starts, s after the epoch.
  double replication_start_s(std::size_t replication) const {
    return static_cast<double>(replication) * epoch_spread_days * kSecondsPerDay /
           static_cast<double>(replications);
  }
};

/// C_JB = j2000_from_I C_IL C_LB, rad-free direction cosines (docs/model.md 21): one
/// function for both forms of the flight, so that both give the same bits.
Mat3 star_attitude(const Mat3& j2000_from_I, const Mat3& dcm_IL, const Mat3& dcm_LB);

/// The state of one step.
struct FlightStep {
  double t_s = 0;  ///< seconds after the epoch
  StateVector state_I;
  double inv_r_per_m = 0;  ///< 1 / |state_I.r_m|, 1/m
  Vec3 sun_I;
  AttitudeMode mode = AttitudeMode::nadir;
  bool eclipse = false;                ///< physical shadow (the umbra), whatever the mode
  double sun_fraction = 1;             ///< visible fraction of the solar disc (penumbra: 0 < . < 1)
  double pitch_rad = 0, roll_rad = 0;  ///< the current imaging target (imaging steps)
  /// The yaw-steered frame's angle psi from x_L about nadir (attitude.yaw_steering only;
  /// every step, whatever the mode: imaging, eclipse and nadir follow it), rad.
  double yaw_rad = 0;
  /// Each part's drive angle (FlightSetup::parts; docs/model.md 20), rad.
  std::vector<double> part_angle_rad;
  /// Each ray of FlightSetup::rays: 1 where it meets the structure (0 towards a hidden relay).
  std::vector<std::uint8_t> ray_blocked;
  Mat3 dcm_LB;
  /// The attitude in J2000 axes, C_JB = P^T C_IL C_LB (FlightSetup::star_attitude only;
  /// docs/model.md 21): P the precession at the replication's start.
  Mat3 dcm_JB;
  Vec3 sun_B;    ///< unit Sun direction in body axes
  Vec3 nadir_B;  ///< unit nadir direction in body axes
  // The Moon (setup.moon.enabled only):
  Vec3 moon_I;  ///< geocentric position in I, m
  Vec3 moon_B;  ///< unit direction from the satellite, body axes (parallax); zero where
                ///< it cannot blind (hidden, or below setup.moon.min_illumination)
  bool moon_hidden = false;      ///< behind the solid Earth: angle(m, nadir) < asin(R_E / |r|)
  double moon_illumination = 0;  ///< illuminated fraction, 0 new .. 1 full
  /// The relays (setup.relays): unit direction from the satellite in body axes, zero
  /// where the line of sight does not clear R_E + graze.
  std::vector<Vec3> relay_B;
  // Slews (attitude.slew only; otherwise false and zero):
  bool slewing = false;  ///< inside a slew: t - t_k0 < T - 1e-9 s
  Vec3 rate_B;           ///< inertial body rate, body axes, rad/s (sun pointing's hold: 0;
                         ///< 0 throughout unless FlightSetup::body_rate)
};

struct GeometryBlock;  // flight_block.hpp

/// Flies one replication; call next() K times, in order. Each step is the environment
/// (time, orbit, Sun, shadow, the LVLH axes: environment_step), the attitude law's
/// command (Guidance: the mode and the imaging draws), the body's motion towards it
/// (AttitudeMotion: slews, the body rate; or the attitude plan of attitude.aem_file), and
/// the Sun, nadir, Moon and relays in body axes.
class Flight {
 public:
  /// `direct_trigonometry`: evaluate every angle's sine and cosine directly
  /// at every step (the plain form the reference evaluation uses) instead of
  /// stepping them (phase.hpp); the two agree to rounding (tests/model/dynamics/test_phase.cpp).
  /// `in_blocks` (the default): the attitude-independent geometry of a circular orbit's
  /// steps computed kAnchorEvery steps at a time in a vector loop (flight_block.cpp); false,
  /// one at a time. The two give the same bits (tests/model/dynamics/test_phase.cpp); only
  /// tests ask for false.
  Flight(const FlightSetup& setup, std::size_t replication, bool direct_trigonometry = false,
         bool in_blocks = true);
  ~Flight();
  Flight(const Flight&) = delete;
  Flight& operator=(const Flight&) = delete;

  FlightStep next();
  /// The same into `s`, overwriting every field (the fast form for long loops).
  void next(FlightStep& s);
  std::size_t step_index() const { return k_; }

 private:
  const FlightSetup& setup_;
  // The environment: the orbit, the Sun, and the angles linear in time, stepped without
  // per-step trigonometry (phase.hpp).
  Orbit orbit_;
  SunEphemeris sun_;
  PhaseStepper raan_, latitude_or_perigee_, sun_longitude_, sun_anomaly_;
  PhaseStepper gmst_;                  ///< the Earth's rotation, for the relays (setup.relays)
  std::vector<double> relay_cos_sin_;  ///< cos and sin of each relay's longitude
  std::optional<MoonTrack> moon_;      ///< the replication's window, when the Moon is on
  bool direct_trigonometry_;
  double t0_s_;
  std::size_t k_ = 0;
  Guidance guidance_;               ///< the attitude law: the mode and the commanded attitude
  AttitudeMotion motion_;           ///< slews towards the command, the body rate
  std::vector<DriveState> drives_;  ///< the parts' drive angles (setup.parts)
  Mat3 j2000_from_I_;               ///< P^T at the replication's start (star_attitude)

  /// What the environment gives a step besides FlightStep's fields: days since J2000,
  /// dcm_IL (the LVLH axes in I) and the Sun's unit direction in L.
  struct Frame {
    double days = 0;
    Mat3 dcm_il;
    Vec3 sun_L;
  };
  /// Step k's time, state, Sun and shadow into s (t_s, state_I, inv_r_per_m, sun_I,
  /// sun_fraction, eclipse), from the block when there is one.
  Frame environment_step(std::size_t k, FlightStep& s);
  /// The Moon of step s; r_hat and inv_r: the satellite's unit position and 1/|r|, 1/m.
  void moon_step(FlightStep& s, Vec3 r_hat, double inv_r, const Mat3& dcm_il, double days) const;
  /// The relays of step s (FlightSetup::relays): where each is, whether the Earth hides it.
  void relay_step(FlightStep& s, const Mat3& dcm_il, double days);

  // The block form (flight_block.cpp).
  /// What the steps block_k0_ .. block_k0_ + PhaseStepper::kAnchorEvery - 1 have whatever
  /// the attitude (time, orbit, Sun, shadow, LVLH axes), computed together in a loop over
  /// independent steps that the compiler vectorises. Null where the steps are flown one at
  /// a time: the plain form, an orbit table, an elliptical orbit.
  std::unique_ptr<GeometryBlock> block_;
  std::size_t block_k0_ = 0;
  bool block_filled_ = false;
  void fill_block(std::size_t k0);
  /// The history build's fast form, for flights whose attitude is a function of the step,
  /// the imaging draws and the slews (no attitude plan or relays): a block's steps flown in
  /// passes, vector ones (the imaging test; after the sequential mode logic, draws and
  /// slews, the sun-pointing attitude; the Moon; the history's columns of the Sun, nadir
  /// and the Moon in body axes), without a FlightStep per step. The same bits as next()
  /// and record_step (tests/model/dynamics/test_phase.cpp; docs/performance.md).
  bool fast_ = false;
  /// Flies steps k_ .. into h's steps [at, end), at most to the end of k_'s block;
  /// returns how many it flew.
  std::size_t fly_block_into(AttitudeHistory& h, std::size_t at, std::size_t end);
  /// fly_block_into's sequential pass over block steps [j0, j1) (history steps from at):
  /// the modes, the draws, the slews and the body rate (kMotion: either is on), and the
  /// attitude where it is fixed; widens [sun_first, sun_last] over the sun-pointing steps.
  template <bool kMotion>
  void block_modes(GeometryBlock& b, AttitudeHistory& h, std::size_t at, std::size_t j0,
                   std::size_t j1, std::size_t& sun_first, std::size_t& sun_last);
  /// False while fly_into flies: moon_B is left unnormalised (its single-precision
  /// components), and fly_into normalises a whole tile in one vector pass instead.
  bool unit_moon_ = true;
  friend void fly_into(Flight& flight, const FlightSetup& setup, AttitudeHistory& h,
                       std::size_t begin, std::size_t end);
};

/// The same with the arrays `setup` asks for.
AttitudeHistory allocate_history(std::size_t steps, const FlightSetup& setup);
/// Stores step s as step k of h (single precision; the eclipse rule of `setup`).
void record_step(AttitudeHistory& h, std::size_t k, const FlightStep& s, const FlightSetup& setup);

/// Flies the next end - begin steps of `flight` into steps [begin, end) of h
/// (the streaming form: h can be one tile, refilled as the flight goes on).
void fly_into(Flight& flight, const FlightSetup& setup, AttitudeHistory& h, std::size_t begin,
              std::size_t end);

/// Flies replication r of `setup` one tile of at most `tile_steps` steps at a
/// time and hands each tile (its `steps` set to the tile's length) to `each`,
/// in order: the streaming form, whose memory does not grow with the duration.
void fly_in_tiles(const FlightSetup& setup, std::size_t replication, std::size_t tile_steps,
                  const std::function<void(const AttitudeHistory& tile)>& each);

/// Flies replication r of `setup` and keeps its history.
AttitudeHistory build_history(const FlightSetup& setup, std::size_t replication);
/// The same into an existing history, reusing its memory (no allocation, no
/// page faults when it already has the size: the way to fly many replications).
void build_history_into(const FlightSetup& setup, std::size_t replication, AttitudeHistory& h);

}  // namespace stplace
