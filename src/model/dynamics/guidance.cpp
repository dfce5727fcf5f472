#include "stplace/model/dynamics/guidance.hpp"

#include <cmath>
#include <utility>

namespace stplace {

Guidance::Guidance(const AttitudeProfile& profile, double step_s, RandomStream random)
    : profile_(profile),
      step_s_(step_s),
      random_(std::move(random)),
      body_triad_(sun_pointing_body_triad(profile.panel_normal_B, profile.secondary_B)),
      sin_min_elevation_(std::sin(profile.min_sun_elevation_rad)),
      tan2_max_off_nadir_(std::tan(profile.max_off_nadir_rad) *
                          std::tan(profile.max_off_nadir_rad)) {}

bool Guidance::imaging_step(std::size_t k, bool in_slew) {
  bool drew = false;
  if (!was_imaging_) {
    entry_k_ = static_cast<double>(k);  // a step index: elapsed time is exact
    next_draw_ = 1;
    draw_target();  // the entry draw is made even inside a slew
    drew = true;
  } else if (profile_.retarget_interval_s > 0.0) {
    const double elapsed_s = (static_cast<double>(k) - entry_k_) * step_s_;
    const double due_s = static_cast<double>(next_draw_) * profile_.retarget_interval_s;
    if (elapsed_s >= due_s - 1e-6) {
      // At most one draw a step: skip every due time already passed. A draw that falls
      // inside a slew is skipped too, and takes no random numbers (docs/model.md 14).
      if (!in_slew) {
        draw_target();
        drew = true;
      }
      next_draw_ = static_cast<std::uint64_t>(
                       std::floor((elapsed_s + 1e-6) / profile_.retarget_interval_s)) +
                   1;
    }
  }
  was_imaging_ = true;
  return drew;
}

void Guidance::draw_target() {
  // The source's rule: pitch and roll uniform on [-rho, rho], redrawn until
  // tan^2 pitch + tan^2 roll < tan^2 rho (rho in (0, 90 deg): acceptance >= pi/4).
  const double rho = profile_.max_off_nadir_rad;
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

}  // namespace stplace
