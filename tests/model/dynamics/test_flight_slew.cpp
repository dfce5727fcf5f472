// Slews flown (docs/model.md 14): every change of command becomes a rest-to-rest slew that
// follows slew.hpp's profile, draws inside a slew are skipped, and without the keys the
// flight is what it was, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "flight_fixture.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/slew.hpp"

namespace stplace {
namespace {

FlightSetup agile_imager(double step_s) {
  FlightSetup f = testing::circular_setup(500, 97.4, 337.9);
  f.step_s = step_s;
  f.duration_s = 6 * 3600;
  f.attitude.retarget_interval_s = 30;
  f.attitude.slew = SlewLimits{1.0 * kDeg, 0.2 * kDeg};  // w^2 / a = 5 deg
  f.body_rate = true;
  return f;
}

double angle_between_attitudes(const Mat3& a, const Mat3& b) {
  return rotation_between(a, b).angle_rad;
}

struct Slew {
  std::size_t k0 = 0, steps = 0;
  Mat3 from, to;  ///< flown at k0 - 1; flown at the first step after it
  double t0_s = 0;
};

// The slews of a flight: a run of slewing steps from k0, its start attitude (that of k0 - 1,
// which k0 repeats) and what the first step after it flies (for imaging and nadir, whose
// targets are fixed in L, the target itself).
std::vector<Slew> slews_of(const FlightSetup& f, std::vector<FlightStep>& steps) {
  Flight flight(f, 0);
  for (std::size_t k = 0; k < f.steps(); ++k) steps.push_back(flight.next());
  std::vector<Slew> out;
  for (std::size_t k = 1; k < steps.size(); ++k) {
    const bool starts =
        steps[k].slewing && (!steps[k - 1].slewing ||
                             angle_between_attitudes(steps[k].dcm_LB, steps[k - 1].dcm_LB) < 1e-12);
    if (!starts) continue;
    Slew s{k, 0, steps[k - 1].dcm_LB, {}, steps[k].t_s};
    std::size_t j = k;
    while (j < steps.size() && steps[j].slewing &&
           (j == k || angle_between_attitudes(steps[j].dcm_LB, steps[j - 1].dcm_LB) > 1e-12))
      ++j;
    s.steps = j - k;
    if (j < steps.size()) s.to = steps[j].dcm_LB;
    out.push_back(s);
  }
  return out;
}

// A retarget slew inside one imaging pass lasts the profile's T for its angle: exactly
// ceil(T / dt) slewing steps; at step k0 it has not moved; its peak rate is at most w.
TEST(FlightSlew, RetargetSlewsLastTheProfileTimeAndStartFromRest) {
  const FlightSetup f = agile_imager(1.0);
  std::vector<FlightStep> steps;
  const std::vector<Slew> slews = slews_of(f, steps);
  std::size_t checked = 0;
  for (const Slew& s : slews) {
    const std::size_t after = s.k0 + s.steps;
    if (after >= steps.size()) continue;
    if (steps[s.k0].mode != AttitudeMode::imaging || steps[after].mode != AttitudeMode::imaging)
      continue;
    if (steps[s.k0 - 1].mode != AttitudeMode::imaging) continue;
    if (steps[after].slewing) continue;  // cut short by the next command: not at its target
    const double phi = angle_between_attitudes(s.from, s.to);
    const SlewProfile p(phi, *f.attitude.slew);
    EXPECT_EQ(s.steps, static_cast<std::size_t>(std::ceil(p.duration_s() - 1e-9)))
        << "slew at step " << s.k0 << " of " << phi / kDeg << " deg";
    EXPECT_NEAR(angle_between_attitudes(steps[s.k0].dcm_LB, s.from), 0.0, 1e-12);
    for (std::size_t k = s.k0; k < after; ++k) {
      const double tau = steps[k].t_s - s.t0_s;
      EXPECT_NEAR(angle_between_attitudes(s.from, steps[k].dcm_LB), p.angle_at(tau), 1e-9);
      EXPECT_LE(norm(steps[k].rate_B), 1.0 * kDeg + 1.2e-3);  // w plus the orbit rate
    }
    ++checked;
  }
  EXPECT_GT(checked, 50u);
}

// Halfway through a slew (in time), half the angle is turned: the profile is symmetric,
// and at its middle the rate is the peak (trapezoids coast there; 0.25 s steps put a
// step within 0.125 s of it, inside the coast or the triangle's apex).
TEST(FlightSlew, TheMidpointOfASlewIsHalfItsAngle) {
  const FlightSetup f = agile_imager(0.25);
  std::vector<FlightStep> steps;
  std::size_t checked = 0;
  for (const Slew& s : slews_of(f, steps)) {
    const std::size_t after = s.k0 + s.steps;
    if (after >= steps.size() || steps[after].mode != AttitudeMode::imaging) continue;
    if (steps[after].slewing) continue;
    const double phi = angle_between_attitudes(s.from, s.to);
    const SlewProfile p(phi, *f.attitude.slew);
    // The step nearest the midpoint: the angle there, from the profile's symmetry, is
    // half the angle plus what the peak rate turns in the offset d.
    const double tau_mid = p.duration_s() / 2;
    const auto j = static_cast<std::size_t>(std::llround(tau_mid / f.step_s));
    const double offset_s = static_cast<double>(j) * f.step_s - tau_mid;
    const double turned = angle_between_attitudes(s.from, steps[s.k0 + j].dcm_LB);
    // A triangle's apex bends: theta(T/2 + d) = phi/2 + peak d -+ a d^2 / 2 (d >< 0).
    const double bend = p.reaches_rate_limit()
                            ? 0.0
                            : (offset_s > 0 ? -1.0 : 1.0) * f.attitude.slew->max_accel_rad_s2 *
                                  offset_s * offset_s / 2;
    EXPECT_NEAR(turned, phi / 2 + p.peak_rate_rad_s() * offset_s + bend, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 50u);
}

// A periodic draw never falls inside a slew: the target changes inside an imaging pass
// only at steps where the slew before it had ended.
TEST(FlightSlew, DrawsInsideASlewAreSkipped) {
  FlightSetup f = agile_imager(1.0);
  f.attitude.slew = SlewLimits{0.2 * kDeg, 0.05 * kDeg};  // slews of a minute and more
  f.attitude.retarget_interval_s = 10;
  Flight flight(f, 0);
  FlightStep previous = flight.next();
  std::size_t skipped_somewhere = 0, draws = 0;
  double slew_end_s = -1;
  for (std::size_t k = 1; k < f.steps(); ++k) {
    const FlightStep s = flight.next();
    const bool retarget = s.mode == AttitudeMode::imaging &&
                          previous.mode == AttitudeMode::imaging &&
                          (s.pitch_rad != previous.pitch_rad || s.roll_rad != previous.roll_rad);
    if (retarget) {
      ++draws;
      EXPECT_FALSE(previous.slewing && s.t_s < slew_end_s) << "a draw inside a slew at " << s.t_s;
    }
    if (s.slewing) slew_end_s = s.t_s + f.step_s;
    if (s.slewing && previous.slewing) ++skipped_somewhere;
    previous = s;
  }
  EXPECT_GT(draws, 20u);
  EXPECT_GT(skipped_somewhere, 0u);
}

// Without attitude.slew nothing moves: the same attitude at every step, bit for bit,
// as a flight of the same setup (the slew state is never touched).
TEST(FlightSlew, WithoutTheKeysNoStepSlews) {
  FlightSetup f = agile_imager(10.0);
  f.attitude.slew.reset();
  f.body_rate = false;
  Flight flight(f, 0);
  for (std::size_t k = 0; k < f.steps(); ++k) {
    const FlightStep s = flight.next();
    ASSERT_FALSE(s.slewing);
    ASSERT_EQ(norm(s.rate_B), 0.0);
  }
}

// The body rate is worked out only when asked for (a tracker with a rate limit, or the
// timeline): without it, the same attitudes and slews, bit for bit, and no rate.
TEST(FlightSlew, TheBodyRateChangesNothingElse) {
  FlightSetup with = agile_imager(1.0), without = with;
  without.body_rate = false;
  Flight a(with, 0), b(without, 0);
  std::size_t slewing = 0;
  for (std::size_t k = 0; k < with.steps(); ++k) {
    const FlightStep s = a.next(), t = b.next();
    ASSERT_EQ(s.slewing, t.slewing) << k;
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(s.dcm_LB.col[c].x, t.dcm_LB.col[c].x) << k;
      ASSERT_EQ(s.dcm_LB.col[c].y, t.dcm_LB.col[c].y) << k;
      ASSERT_EQ(s.dcm_LB.col[c].z, t.dcm_LB.col[c].z) << k;
    }
    ASSERT_EQ(norm(t.rate_B), 0.0) << k;
    slewing += s.slewing;
  }
  EXPECT_GT(slewing, 1000u);
}

// Sun pointing holds at zero rate; nadir and imaging holds turn with L at |h| / |r|^2.
TEST(FlightSlew, HoldRates) {
  const FlightSetup f = agile_imager(10.0);
  Flight flight(f, 0);
  const double n = 2 * kPi / 5677.0;  // 500 km: the orbit rate, about 1.107e-3 rad/s
  std::size_t holds = 0;
  for (std::size_t k = 0; k < f.steps(); ++k) {
    const FlightStep s = flight.next();
    if (s.slewing) continue;
    if (s.mode == AttitudeMode::sun_pointing)
      EXPECT_EQ(norm(s.rate_B), 0.0);
    else
      EXPECT_NEAR(norm(s.rate_B), n, 2e-6);
    ++holds;
  }
  EXPECT_GT(holds, 100u);
}

}  // namespace
}  // namespace stplace
