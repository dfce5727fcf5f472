#pragma once
// Guidance: the attitude law (docs/model.md section 6). At every step it decides the
// attitude mode (imaging while the ground below is lit, eclipse, sun pointing, nadir)
// and the attitude it commands, dcm_LB; in the imaging mode, the targets drawn from the
// replication's random stream (the entry draw and the retargets, docs/model.md 6.1 and
// 14). What the body then flies towards that command (slews, the body rate) is
// AttitudeMotion's (attitude_motion.hpp). A new attitude law is a change here.
#include <cstddef>
#include <cstdint>

#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/rng.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

class Guidance {
 public:
  /// step_s: the flight's step, s; `random`: the replication's stream (every draw of the
  /// flight comes from it, in step order).
  Guidance(const AttitudeProfile& profile, double step_s, RandomStream random);

  /// Whether the imaging mode may fly where the satellite's unit position is r_hat_I and
  /// the Sun's unit direction sun_I (both in I): imaging on, and r_hat . S >= sin h_min.
  bool in_imaging_zone(Vec3 r_hat_I, Vec3 sun_I) const {
    return profile_.imaging && dot(r_hat_I, sun_I) >= sin_min_elevation_;
  }
  /// sin h_min (the vector form's own imaging-zone pass tests against it).
  double sin_min_elevation() const { return sin_min_elevation_; }

  /// The mode of step k (steps in increasing order), and whether it drew a new imaging
  /// target: `imaging_zone` from in_imaging_zone, `eclipse` the umbra, `in_slew` a slew
  /// still turning at the step (a retarget due inside one is skipped, no draw taken).
  struct Decision {
    AttitudeMode mode = AttitudeMode::nadir;
    bool drew = false;
  };
  Decision decide(std::size_t k, bool imaging_zone, bool eclipse, bool in_slew) {
    if (imaging_zone) return {AttitudeMode::imaging, imaging_step(k, in_slew)};
    was_imaging_ = false;
    if (eclipse) return {AttitudeMode::eclipse, false};
    if (profile_.sun_pointing) return {AttitudeMode::sun_pointing, false};
    return {AttitudeMode::nadir, false};
  }

  /// The imaging mode's commanded attitude, dcm_LB = Ry(pitch) Rx(roll), of the current
  /// target, and its angles, rad.
  const Mat3& imaging_attitude() const { return dcm_imaging_; }
  double pitch_rad() const { return pitch_; }
  double roll_rad() const { return roll_; }
  /// The sun-pointing mode's commanded attitude for the Sun's unit direction in L.
  Mat3 sun_pointing_attitude(Vec3 sun_L) const { return dcm_LB_sun_pointing(sun_L, body_triad_); }
  /// The TRIAD's body half (attitude.hpp), for the vector form's sun-pointing pass.
  const Mat3& body_triad() const { return body_triad_; }

 private:
  /// The imaging mode's targets at step k: the entry draw, the retargets due; returns
  /// whether it drew.
  bool imaging_step(std::size_t k, bool in_slew);
  void draw_target();

  AttitudeProfile profile_;
  double step_s_;
  RandomStream random_;
  Mat3 body_triad_;
  double sin_min_elevation_;
  double tan2_max_off_nadir_;  ///< tan^2 rho_max, draw_target's bound
  bool was_imaging_ = false;
  double entry_k_ = 0;           ///< the step the current imaging pass began at
  std::uint64_t next_draw_ = 0;  ///< j of the next draw at entry + j * interval
  double pitch_ = 0, roll_ = 0;
  Mat3 dcm_imaging_;
};

}  // namespace stplace
