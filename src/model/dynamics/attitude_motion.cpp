#include "stplace/model/dynamics/attitude_motion.hpp"

namespace stplace {

void AttitudeMotion::start(double t_s, const Mat3& command_LB) {
  // From rest, from the attitude flown at the step before.
  if (flown_sun_pointing_) flown_LB_ = dcm_LB_sun_pointing(flown_sun_L_, body_triad_);
  flown_sun_pointing_ = false;
  const BodyRotation turn = rotation_between(flown_LB_, command_LB);
  path_ = EigenAxisSlew(flown_LB_, turn.axis_B);
  profile_ = SlewProfile(turn.angle_rad, *limits_);
  t0_s_ = t_s;
  active_ = profile_.duration_s() > 0.0;
}

bool AttitudeMotion::fly(double t_s, AttitudeMode mode, bool command_changed, Mat3& dcm_LB) {
  if (command_changed) start(t_s, dcm_LB);
  const bool slewing = slewing_at(t_s);
  if (slewing)
    dcm_LB = attitude_at(t_s);
  else
    active_ = false;
  flown_LB_ = dcm_LB;
  flown_sun_pointing_ = false;
  flown_mode_ = mode;
  return slewing;
}

bool AttitudeMotion::fly_deferred(double t_s, AttitudeMode mode, bool command_changed, Vec3 sun_L,
                                  const Mat3*& command, Mat3& slewed) {
  if (command_changed) start(t_s, command ? *command : dcm_LB_sun_pointing(sun_L, body_triad_));
  const bool slewing = slewing_at(t_s);
  if (slewing) {
    slewed = attitude_at(t_s);
    command = &slewed;
  } else {
    active_ = false;
  }
  // The attitude flown, for the next slew's start: the vector pass works out a sun-pointing
  // one, so until a slew needs it only its Sun direction is kept.
  flown_sun_pointing_ = command == nullptr;
  if (command) flown_LB_ = *command;
  flown_sun_L_ = sun_L;
  flown_mode_ = mode;
  return slewing;
}

Vec3 AttitudeMotion::rate_B(double t_s, const Mat3& dcm_LB, bool slewing, AttitudeMode mode,
                            double orbit_rate_rad_s) const {
  if (slewing)
    return body_rate_B(dcm_LB, path_.axis_B(), profile_.rate_at(t_s - t0_s_), orbit_rate_rad_s);
  // Holding, the body turns with L; sun pointing's hold counts as zero (docs/model.md 14).
  if (mode == AttitudeMode::sun_pointing) return {};
  return body_rate_B(dcm_LB, {1, 0, 0}, 0.0, orbit_rate_rad_s);
}

}  // namespace stplace
