#pragma once
// A star tracker: where it points, what blinds it, when it delivers (docs/model.md
// sections 7, 11, 12 and 14). Its blinding tests run in the kernels: evaluate_tracker
// and evaluate_trackers (stplace/model/kernels/kernels.hpp), written once in
// src/model/kernels/kernel_loops.hpp.
//
// Boresight e in body axes B; azimuth from +X_B towards +Y_B, elevation
// positive towards the zenith side -Z_B: e = (cos el cos az, cos el sin az, -sin el).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/history.hpp"
#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

/// e(az, el) in B, unit; angles rad.
Vec3 boresight_from_az_el(double az_rad, double el_rad);
/// Azimuth in (-pi, pi] and elevation in [-pi/2, pi/2] of a unit body vector, rad.
void az_el_from_boresight(Vec3 boresight_B, double& az_rad, double& el_rad);

class StarField;  // stplace/model/environment/stars.hpp

/// The star test of a head (docs/model.md 21): it delivers only where at least min_stars
/// stars of its field (the catalogue to its magnitude limit, its full cone fov) are in view.
struct StarTest {
  int min_stars = 1;
  double magnitude_limit = 6;              ///< V
  std::shared_ptr<const StarField> field;  ///< the catalogue seen through this head's cone
};

/// Where one moving part obstructs a head (docs/model.md 20), by tabulated drive angle
/// (PartDrive::table_angle_rad).
struct PartBlocking {
  /// 1 where the part at tabulated angle i is in the head's clearance cone, else 0.
  std::vector<std::uint8_t> at_angle;
  /// The same as runs of angle indices [first, first + count), none wrapping past the last
  /// angle: a step's verdict is then a few compares of its angle index, which vectorise
  /// where a table look-up does not (clear_of_parts). The runs of the obstructed angles,
  /// or, when `clear_spans`, of the clear ones (whichever are fewer: an obstruction
  /// across angle 0 is two runs, its complement one). No runs: never obstructed.
  std::vector<std::array<std::uint16_t, 2>> spans;
  bool clear_spans = false;
  bool ever() const { return clear_spans || !spans.empty(); }
};
/// A PartBlocking from its per-angle verdicts.
PartBlocking part_blocking(std::vector<std::uint8_t> at_angle);

struct Tracker {
  std::string name;
  Vec3 boresight_B{1, 0, 0};  ///< unit
  /// Each exclusion is named after its problem-file key (trackers[i].sun_exclusion_deg, ...).
  double sun_exclusion_rad = 35 * kDeg;    ///< s: blinded when angle(e, S_B) <= s
  double earth_exclusion_rad = 20 * kDeg;  ///< blocked when angle(e, N_B) < rho_E + this (lit limb)
  double atmosphere_m = 0;                 ///< h_a added to R_E in the Earth test only
  /// The dark limb's exclusion (docs/model.md section 12); absent: earth_exclusion_rad.
  std::optional<double> earth_dark_exclusion_rad;
  /// Moon-blinded when angle(e, m_B) <= this, the Moon above the limb and at least
  /// moon_min_illumination lit (docs/model.md section 11); absent: no Moon test.
  std::optional<double> moon_exclusion_rad;
  double moon_min_illumination = 0;
  /// The rate limit (docs/model.md 14): no measurement at a step whose inertial body rate
  /// exceeds it, rad/s; absent: none.
  std::optional<double> max_rate_rad_s;
  /// After any step without a measurement, the next ceil(T_a / step) clear steps still
  /// deliver none (re-acquisition), s; 0: none.
  double reacquisition_s = 0;
  /// The noise of its attitude measurement (docs/model.md 15, accuracy.hpp); absent: none.
  std::optional<TrackerNoise> noise;

  /// Its field of view is not clear of the spacecraft's structure (docs/model.md 16): it
  /// delivers at no step, whatever the sky.
  bool obstructed = false;
  /// The moving parts in its clearance cone (docs/model.md 20), one PartBlocking per part.
  /// Null when no part obstructs it at any angle (or there are none).
  std::shared_ptr<const std::vector<PartBlocking>> part_blocked;

  /// The star test (docs/model.md 21); absent: none.
  std::optional<StarTest> stars;

  /// Whether the delivering steps differ from the clear ones (docs/model.md 14, 16, 20, 21).
  bool has_delivery_rule() const {
    return max_rate_rad_s.has_value() || reacquisition_s > 0 || obstructed || part_blocked ||
           stars.has_value();
  }
  double dark_exclusion_rad() const {
    return earth_dark_exclusion_rad.value_or(earth_exclusion_rad);
  }
};

/// Counts of one tracker over one replication.
struct TrackerCounts {
  std::uint64_t sky = 0;    ///< steps it sees sky (neither blinded, blocked nor Moon-blinded)
  std::uint64_t sun = 0;    ///< steps Sun-blinded
  std::uint64_t earth = 0;  ///< steps Earth-blocked (a step can count in several)
  std::uint64_t moon = 0;   ///< steps Moon-blinded
  std::uint64_t rate = 0;   ///< steps over the rate limit, whatever the sky (docs/model.md 14)
  /// Steps the structure obstructs: every step of a head the fixed mesh obstructs, else
  /// those a moving part does (docs/model.md 16, 20), whatever the sky.
  std::uint64_t structure = 0;
  /// The star test (docs/model.md 21): steps with fewer than min_stars stars in the field,
  /// whatever the sky; and where the counts were asked for (star_verdicts' exact), their
  /// sum and their least.
  std::uint64_t star_poor = 0;
  std::uint64_t star_sum = 0;
  std::uint32_t star_min = UINT32_MAX;
};

/// 1 where no moving part obstructs the tracker at steps [begin, end) of h (clear[0 ..
/// end - begin)), 0 where one does (docs/model.md 20): a table look-up a step. Returns the
/// obstructed steps. All 1 (and 0) without Tracker::part_blocked.
std::uint64_t parts_clear(const Tracker& tracker, const AttitudeHistory& h, std::size_t begin,
                          std::size_t end, std::uint8_t* clear);

/// docs/model.md 14's delivery rule on steps [0, n) of one tracker: sky[k] (1 clear,
/// in) becomes 1 only where the tracker delivers: clear and its body rate
/// rate_rad_s[k] within max_rate_rad_s (null: no rate limit) at step k and at the
/// c = ceil(T_a / step_s) steps before it (T_a = reacquisition_s). `run` carries the
/// count of such good steps across tiles: start a replication with
/// first_delivery_run(tracker, step_s) (the steps before the first count as clear).
/// Adds the steps over the limit to `over_limit`; with `causes`, sets its bit 16 where the
/// structure obstructs the step (the fixed mesh at every step, a moving part where `clear`,
/// from parts_clear, is 0; null: no part), bit 32 where `rich` (star_verdicts; null: no
/// star test) is 0, and bit 8 where another clear step does not deliver. Returns the
/// delivering steps. Branch-free per step.
std::uint64_t apply_delivery_rule(const Tracker& tracker, double step_s, const float* rate_rad_s,
                                  std::uint8_t* sky, std::size_t n, std::uint64_t& run,
                                  std::uint64_t& over_limit, std::uint8_t* causes = nullptr,
                                  const std::uint8_t* clear = nullptr,
                                  const std::uint8_t* rich = nullptr);
/// c = ceil(T_a / step_s) (1e-9 tolerance): the clear steps lost after each outage.
std::uint64_t reacquisition_steps(const Tracker& tracker, double step_s);
inline std::uint64_t first_delivery_run(const Tracker& tracker, double step_s) {
  return reacquisition_steps(tracker, step_s);
}

}  // namespace stplace
