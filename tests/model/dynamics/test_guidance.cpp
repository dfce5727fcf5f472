// Guidance (the attitude law) and AttitudeMotion (slews towards its command), each alone:
// the mode rules of docs/model.md 6, the imaging draws' schedule and their bound (6.1, 14),
// and a slew's attitudes and body rate against the closed-form profile (14).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/dynamics/attitude_motion.hpp"
#include "stplace/model/dynamics/guidance.hpp"
#include "stplace/model/dynamics/slew.hpp"
#include "stplace/model/rng.hpp"

namespace stplace {
namespace {

constexpr double kStep_s = 10;

Guidance guidance(const AttitudeProfile& profile, std::uint64_t seed = 7) {
  return Guidance(profile, kStep_s, RandomStream(seed, 0));
}

TEST(Guidance, TheModeRules) {
  AttitudeProfile p;
  Guidance g = guidance(p);
  EXPECT_EQ(g.decide(0, true, false, false).mode, AttitudeMode::imaging);
  EXPECT_EQ(g.decide(1, false, true, false).mode, AttitudeMode::eclipse);
  EXPECT_EQ(g.decide(2, false, false, false).mode, AttitudeMode::sun_pointing);
  p.sun_pointing = false;
  Guidance nadir = guidance(p);
  EXPECT_EQ(nadir.decide(0, false, false, false).mode, AttitudeMode::nadir);
  // The zone wins over the shadow: a lit ground below is imaged whatever the satellite's shadow.
  EXPECT_EQ(nadir.decide(1, true, true, false).mode, AttitudeMode::imaging);
}

TEST(Guidance, TheImagingZoneIsTheSunElevationBelow) {
  AttitudeProfile p;
  p.min_sun_elevation_rad = 10 * kDeg;
  const Guidance g = guidance(p);
  const Vec3 up{1, 0, 0};
  const auto sun_at = [](double elevation_deg) {
    return Vec3{std::sin(elevation_deg * kDeg), std::cos(elevation_deg * kDeg), 0};
  };
  EXPECT_TRUE(g.in_imaging_zone(up, sun_at(10.001)));
  EXPECT_FALSE(g.in_imaging_zone(up, sun_at(9.999)));
  p.imaging = false;
  EXPECT_FALSE(guidance(p).in_imaging_zone(up, sun_at(90)));
}

// 60 s retargets at 10 s steps: a draw on entry and every sixth step after it; leaving the
// zone and coming back draws on the new entry; a draw due inside a slew is skipped and takes
// no random numbers, so the next draw is the one the skipped one would have been.
TEST(Guidance, DrawsOnEntryAndEveryRetargetIntervalOutsideSlews) {
  AttitudeProfile p;
  p.retarget_interval_s = 60;
  Guidance g = guidance(p);
  std::vector<std::size_t> drawn;
  std::vector<double> pitches;
  for (std::size_t k = 0; k < 20; ++k)
    if (g.decide(k, true, false, false).drew) {
      drawn.push_back(k);
      pitches.push_back(g.pitch_rad());
    }
  EXPECT_EQ(drawn, (std::vector<std::size_t>{0, 6, 12, 18}));
  EXPECT_FALSE(g.decide(20, false, false, false).drew);
  EXPECT_TRUE(g.decide(21, true, false, false).drew);  // a new pass

  Guidance skipping = guidance(p);
  std::vector<std::size_t> drawn_skipping;
  for (std::size_t k = 0; k < 20; ++k)
    if (skipping.decide(k, true, false, /*in_slew=*/k == 6).drew) {
      drawn_skipping.push_back(k);
      if (k == 12) EXPECT_EQ(skipping.pitch_rad(), pitches[1]);  // the stream did not move
    }
  EXPECT_EQ(drawn_skipping, (std::vector<std::size_t>{0, 12, 18}));
}

TEST(Guidance, TargetsStayInsideTheOffNadirCone) {
  AttitudeProfile p;
  p.max_off_nadir_rad = 30 * kDeg;
  p.retarget_interval_s = kStep_s;  // a draw every step
  Guidance g = guidance(p, 11);
  const double bound = std::tan(p.max_off_nadir_rad) * std::tan(p.max_off_nadir_rad);
  double largest = 0;
  for (std::size_t k = 0; k < 5000; ++k) {
    ASSERT_TRUE(g.decide(k, true, false, false).drew);
    const double tp = std::tan(g.pitch_rad()), tr = std::tan(g.roll_rad());
    ASSERT_LT(tp * tp + tr * tr, bound);
    largest = std::max(largest, tp * tp + tr * tr);
    const Mat3 expected = dcm_LB_imaging(g.pitch_rad(), g.roll_rad());
    for (int c = 0; c < 3; ++c) ASSERT_EQ(g.imaging_attitude().col[c].x, expected.col[c].x);
  }
  EXPECT_GT(largest, 0.95 * bound);  // the draws fill the cone
  p.max_off_nadir_rad = 0;
  Guidance nadir = guidance(p);
  nadir.decide(0, true, false, false);
  EXPECT_EQ(nadir.pitch_rad(), 0.0);
  EXPECT_EQ(nadir.roll_rad(), 0.0);
}

const SlewLimits kLimits{2.0 * kDeg, 0.5 * kDeg};  // T = angle / w + w / a past 8 deg

// A 60 deg change of command about body x: slewing for T = 34 s, half way at T / 2, the
// command reached after it; the body rate is the profile's (no orbit rate), and the hold's
// is the orbit rate for a held attitude, zero for sun pointing's.
TEST(AttitudeMotion, ASlewFliesTheRestToRestProfile) {
  const AttitudeProfile p;
  AttitudeMotion m(kLimits, sun_pointing_body_triad(p.panel_normal_B, p.secondary_B));
  Mat3 nadir;
  EXPECT_FALSE(m.fly(0, AttitudeMode::nadir, false, nadir));
  const Mat3 command = rotated_about_body_axis(Mat3{}, {1, 0, 0}, 60 * kDeg);
  Mat3 flown = command;
  ASSERT_TRUE(m.fly(10, AttitudeMode::imaging, true, flown));
  EXPECT_NEAR(rotation_between(Mat3{}, flown).angle_rad, 0.0, 1e-12);  // starts at rest
  flown = command;
  ASSERT_TRUE(m.fly(10 + 17, AttitudeMode::imaging, false, flown));
  EXPECT_NEAR(rotation_between(Mat3{}, flown).angle_rad / kDeg, 30.0, 1e-9);
  EXPECT_NEAR(norm(m.rate_B(27, flown, true, AttitudeMode::imaging, 0.0)) / kDeg, 2.0, 1e-12);
  EXPECT_TRUE(m.slewing_at(10 + 34 - 1e-6));
  EXPECT_FALSE(m.slewing_at(10 + 34));
  flown = command;
  EXPECT_FALSE(m.fly(10 + 40, AttitudeMode::imaging, false, flown));
  EXPECT_NEAR(rotation_between(command, flown).angle_rad, 0.0, 1e-12);
  const double orbit_rate = 0.0011;  // rad/s
  EXPECT_NEAR(norm(m.rate_B(50, flown, false, AttitudeMode::imaging, orbit_rate)), orbit_rate,
              1e-15);
  EXPECT_EQ(norm(m.rate_B(50, flown, false, AttitudeMode::sun_pointing, orbit_rate)), 0.0);
}

// The vector form's deferred sun pointing flies the same slews as the plain form.
TEST(AttitudeMotion, TheDeferredFormFliesTheSameAttitudes) {
  const AttitudeProfile p;
  const Mat3 triad = sun_pointing_body_triad(p.panel_normal_B, p.secondary_B);
  AttitudeMotion plain(kLimits, triad), deferred(kLimits, triad);
  const Vec3 sun_L = normalized(Vec3{0.3, -0.5, -0.8});
  const Mat3 imaging = dcm_LB_imaging(20 * kDeg, -10 * kDeg);
  for (int k = 0; k < 40; ++k) {
    const bool sun = (k / 10) % 2 == 0;  // ten steps sun pointing, ten imaging, ...
    const AttitudeMode mode = sun ? AttitudeMode::sun_pointing : AttitudeMode::imaging;
    const double t = kStep_s * k;
    Mat3 a = sun ? dcm_LB_sun_pointing(sun_L, triad) : imaging;
    const bool changed = k > 0 && mode != plain.flown_mode();
    const bool slewing_a = plain.fly(t, mode, changed, a);
    const Mat3* command = sun ? nullptr : &imaging;
    Mat3 slewed;
    const bool slewing_b = deferred.fly_deferred(t, mode, changed, sun_L, command, slewed);
    ASSERT_EQ(slewing_a, slewing_b) << k;
    const Mat3 b = command ? *command : dcm_LB_sun_pointing(sun_L, triad);
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(a.col[c].x, b.col[c].x) << k;
      ASSERT_EQ(a.col[c].y, b.col[c].y) << k;
      ASSERT_EQ(a.col[c].z, b.col[c].z) << k;
    }
  }
}

}  // namespace
}  // namespace stplace
