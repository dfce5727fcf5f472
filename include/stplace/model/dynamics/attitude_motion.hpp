#pragma once
// Attitude motion: how the body flies towards the attitude guidance commands (docs/model.md
// section 14). Without slews it flies the command at once; with them, a change of command
// starts a rest-to-rest eigen-axis slew from the attitude flown at the step before, and the
// body flies the slew until it ends. It also gives the inertial body rate a step is flown
// at (for the trackers' rate limits).
#include <optional>

#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/dynamics/slew.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

class AttitudeMotion {
 public:
  /// `limits`: attitude.slew (absent: no slews); `body_triad`: the sun-pointing TRIAD's
  /// body half (guidance.hpp), for a sun-pointing attitude the vector form left unset.
  AttitudeMotion(std::optional<SlewLimits> limits, const Mat3& body_triad)
      : limits_(limits), body_triad_(body_triad) {}

  /// Whether the slew last started still turns at t_s (s after the epoch): t - t_0 < T - 1e-9 s.
  bool slewing_at(double t_s) const {
    return active_ && t_s - t0_s_ < profile_.duration_s() - kTolerance_s;
  }
  /// The mode flown at the step before.
  AttitudeMode flown_mode() const { return flown_mode_; }

  /// One step at t_s of mode `mode` whose command is dcm_LB: starts a slew when the
  /// command changed, and replaces dcm_LB by the slew's attitude while one turns. Returns
  /// whether the step slews.
  bool fly(double t_s, AttitudeMode mode, bool command_changed, Mat3& dcm_LB);
  /// The same where a sun-pointing command is not worked out yet (the vector form):
  /// `command` null means sun pointing at sun_L (computed here only if a slew starts from or
  /// to it). On return `command` points at the attitude flown (`slewed` inside a slew), or is
  /// still null for a sun-pointing step left to the vector pass.
  bool fly_deferred(double t_s, AttitudeMode mode, bool command_changed, Vec3 sun_L,
                    const Mat3*& command, Mat3& slewed);

  /// The inertial body rate in B (rad/s) of a step at t_s flown at dcm_LB: the slew's when
  /// slewing, the orbit rate's while holding, zero for sun pointing's hold;
  /// orbit_rate_rad_s: |r x v| / |r|^2.
  Vec3 rate_B(double t_s, const Mat3& dcm_LB, bool slewing, AttitudeMode mode,
              double orbit_rate_rad_s) const;

 private:
  static constexpr double kTolerance_s = 1e-9;  ///< docs/model.md 14
  /// Starts the slew at t_s from the attitude flown at the step before to command_LB.
  void start(double t_s, const Mat3& command_LB);
  Mat3 attitude_at(double t_s) const { return path_.at(profile_.angle_at(t_s - t0_s_)); }

  std::optional<SlewLimits> limits_;
  Mat3 body_triad_;
  Mat3 flown_LB_;  ///< the attitude flown at the step before
  /// fly_deferred leaves a sun-pointing flown_LB_ to the vector pass: then flown_LB_ is
  /// stale, and the attitude flown is sun pointing at flown_sun_L_ (start works it out).
  bool flown_sun_pointing_ = false;
  Vec3 flown_sun_L_;
  AttitudeMode flown_mode_ = AttitudeMode::nadir;
  bool active_ = false;
  double t0_s_ = 0;
  EigenAxisSlew path_;
  SlewProfile profile_;
};

}  // namespace stplace
