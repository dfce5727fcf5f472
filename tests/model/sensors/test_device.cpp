// The devices of docs/model.md 17: the plate-to-sphere view factor against its closed-form
// limits and an independent quadrature, GMST against Meeus, the relay's line of sight
// against the horizon-angle criterion, and the counters on hand-made histories.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stplace/model/constants.hpp"
#include "stplace/model/environment/time.hpp"
#include "stplace/model/kernels/devices.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/device.hpp"
#include "stplace/model/sensors/tracker.hpp"

using namespace stplace;

namespace {

// The view factor as the integral it is, done independently of the closed form: a
// direction at polar angle theta from the normal (azimuth psi) hits the sphere when its
// angle to the centre is below alpha (sin alpha = 1/H), i.e. cos psi >= q(theta) =
// (cos alpha - cos theta cos phi) / (sin theta sin phi); so
// F = (1/pi) int_0^{pi/2} cos theta sin theta 2 acos(clamp(q)) dtheta (Simpson's rule on
// an integrand that is continuous, with kinks only).
double view_factor_by_quadrature(double phi, double H) {
  const double cos_alpha = std::sqrt(1.0 - 1.0 / (H * H));
  const auto width = [&](double theta) {
    const double s = std::sin(theta) * std::sin(phi);
    const double num = cos_alpha - std::cos(theta) * std::cos(phi);
    if (std::abs(s) < 1e-15) return num <= 0 ? 2.0 * kPi : 0.0;
    return 2.0 * std::acos(std::clamp(num / s, -1.0, 1.0));
  };
  const int n = 200000;  // even
  const double h = 0.5 * kPi / n;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double t = i * h;
    const double f = std::cos(t) * std::sin(t) * width(t);
    sum += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  return sum * h / 3.0 / kPi;
}

AttitudeHistory one_step_history() {
  AttitudeHistory h = allocate_history(1, false, false, false, 1);
  h.sun_x[0] = 1, h.sun_y[0] = 0, h.sun_z[0] = 0;
  h.nadir_x[0] = 0, h.nadir_y[0] = 0, h.nadir_z[0] = 1;
  h.inv_radius_per_m[0] = static_cast<float>(1.0 / 6878137.0);
  h.eclipse[0] = 0;
  h.sun_can_blind[0] = 1;
  h.mode[0] = AttitudeMode::nadir;
  return h;
}

}  // namespace

TEST(ViewFactor, WholeDiscInViewIsCosPhiOverHSquared) {
  for (double H : {1.08, 1.5, 3.0})
    for (double phi_deg : {0.0, 10.0, 20.0}) {
      const double alpha = std::asin(1.0 / H);
      if (phi_deg * kDeg > 0.5 * kPi - alpha) continue;
      EXPECT_DOUBLE_EQ(plate_to_sphere_view_factor(std::cos(phi_deg * kDeg), H),
                       std::cos(phi_deg * kDeg) / (H * H));
    }
  // Facing the centre from 1000 km: 1 / H^2.
  const double H = (6378.137 + 1000) / 6378.137;
  EXPECT_DOUBLE_EQ(plate_to_sphere_view_factor(1.0, H), 1.0 / (H * H));
}

TEST(ViewFactor, NoDiscInViewIsZero) {
  for (double H : {1.08, 1.5, 3.0}) {
    const double edge = 0.5 * kPi + std::asin(1.0 / H);
    EXPECT_EQ(plate_to_sphere_view_factor(std::cos(edge + 1e-9), H), 0.0);
    EXPECT_EQ(plate_to_sphere_view_factor(-1.0, H), 0.0);  // facing away
  }
}

TEST(ViewFactor, PartialViewIsContinuousWithBothLimits) {
  for (double H : {1.08, 1.5, 3.0}) {
    const double alpha = std::asin(1.0 / H);
    for (double edge : {0.5 * kPi - alpha, 0.5 * kPi + alpha}) {
      const double inside = plate_to_sphere_view_factor(std::cos(edge - 1e-7), H);
      const double outside = plate_to_sphere_view_factor(std::cos(edge + 1e-7), H);
      EXPECT_NEAR(inside, outside, 1e-6) << "H " << H << ", edge " << edge / kDeg << " deg";
    }
  }
}

TEST(ViewFactor, MatchesAnIndependentQuadrature) {
  for (double H : {1.08, 1.5, 3.0})
    for (double phi_deg = 10; phi_deg <= 120; phi_deg += 10) {  // 0: the closed form above
      const double phi = phi_deg * kDeg;
      EXPECT_NEAR(plate_to_sphere_view_factor(std::cos(phi), H), view_factor_by_quadrature(phi, H),
                  1e-6)
          << "H " << H << ", phi " << phi_deg << " deg";
    }
}

TEST(ViewFactor, OnTheSurfaceTheEarthIsAHalfSpace) {
  for (double phi_deg : {30.0, 90.0, 150.0})
    EXPECT_NEAR(plate_to_sphere_view_factor(std::cos(phi_deg * kDeg), 1.0 + 1e-10),
                0.5 * (1.0 + std::cos(phi_deg * kDeg)), 1e-4);
}

TEST(ViewFactor, TheTableIsWithinItsStatedError) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> u(0.1, 0.99), c(-1.0, 1.0);
  ViewFactorLookup table;
  double worst = 0, total = 0;
  const int n = 50000;
  for (int i = 0; i < n; ++i) {
    const double inv_H = u(random), cos_phi = c(random);
    const double error =
        std::abs(table(cos_phi, inv_H) - plate_to_sphere_view_factor(cos_phi, 1.0 / inv_H));
    worst = std::max(worst, error);
    total += error;
  }
  EXPECT_LT(worst, 2e-6);
  EXPECT_LT(total / n, 1e-7);
}

// Meeus, Astronomical Algorithms (2nd ed.), examples 12.a and 12.b: 1987 April 10 at 0h UT,
// GMST 13h10m46.3668s; at 19h21m00s UT, 8h34m57.0896s. The model drops Meeus' T^2 and T^3
// terms (6e-6 deg in 1987).
TEST(Gmst, MeeusExamples12aAnd12b) {
  const double a = days_since_j2000(1987, 4, 10, 0, 0, 0.0);
  EXPECT_NEAR(gmst_rad(a) / kDeg, (13 + 10 / 60.0 + 46.3668 / 3600.0) * 15.0, 1e-4);
  const double b = days_since_j2000(1987, 4, 10, 19, 21, 0.0);
  EXPECT_NEAR(gmst_rad(b) / kDeg, (8 + 34 / 60.0 + 57.0896 / 3600.0) * 15.0, 1e-4);
  EXPECT_NEAR(gmst_rad(0.0) / kDeg, 280.46061837, 1e-9);  // J2000.0 itself
}

TEST(Relay, PositionTurnsWithTheEarth) {
  const Vec3 a = relay_position_I(0.0, 0.0);
  EXPECT_NEAR(a.x, kGeostationaryRadius_m, 1e-6);
  EXPECT_NEAR(a.y, 0.0, 1e-6);
  // 9 deg east when Greenwich is at 81 deg right ascension: at 90 deg, on +y.
  const Vec3 b = relay_position_I(9 * kDeg, 81 * kDeg);
  EXPECT_NEAR(b.x, 0.0, 1e-3);
  EXPECT_NEAR(b.y, kGeostationaryRadius_m, 1e-6);
  EXPECT_EQ(b.z, 0.0);
}

// Two points outside a sphere see each other when the angle between them is under
// acos(rho/|a|) + acos(rho/|b|), the sum of their horizon angles.
TEST(Relay, LineOfSightAgreesWithTheHorizonAngles) {
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  const double rho = 6478137.0, a_m = 6878137.0, b_m = kGeostationaryRadius_m;
  const double limit = std::acos(rho / a_m) + std::acos(rho / b_m);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const double g = angle(random);
    if (std::abs(g - limit) < 1e-9) continue;
    const Vec3 a{a_m, 0, 0}, b{b_m * std::cos(g), b_m * std::sin(g), 0};
    EXPECT_EQ(segment_clears_sphere(a, b, rho), g < limit) << g / kDeg;
    ++checked;
  }
  EXPECT_GT(checked, 19000);
  // The satellite itself below the grazing height: never clear.
  EXPECT_FALSE(segment_clears_sphere({6400e3, 0, 0}, {b_m, 0, 0}, 6478137.0));
}

TEST(DeviceCounter, RadiatorSunFreeBeyondNinetyPlusItsMargin) {
  AttitudeHistory h = one_step_history();
  Device rad{"RAD", DeviceType::radiator};
  rad.sun_margin_rad = 10 * kDeg;
  // The Sun on +x; a normal 101 deg from it is Sun-free, one at 99 deg is not.
  for (double deg : {99.0, 101.0}) {
    rad.axis_B = boresight_from_az_el(deg * kDeg, 0.0);
    EXPECT_EQ(device_step(h, 0, rad, 6378137.0).good, deg > 100.0) << deg;
  }
  h.eclipse[0] = 1;  // in the umbra it is Sun-free wherever it points
  rad.axis_B = {1, 0, 0};
  EXPECT_TRUE(device_step(h, 0, rad, 6378137.0).good);
}

TEST(DeviceCounter, RelayConeLimitAtItsEdge) {
  AttitudeHistory h = one_step_history();
  h.relay_x[0] = 0, h.relay_y[0] = 0, h.relay_z[0] = -1;  // the relay at the zenith, -z_B
  Device ant{"ANT", DeviceType::relay_antenna};
  ant.relays = {0};
  ant.cone_half_angle_rad = 60 * kDeg;
  for (double off : {-1e-6, 1e-6}) {
    // The axis (60 + off) deg from the zenith, towards +x: linked just inside.
    const double a = (60 * kDeg + off * kDeg);
    ant.axis_B = {std::sin(a), 0, -std::cos(a)};
    EXPECT_EQ(device_step(h, 0, ant, 6378137.0).good, off < 0) << off;
  }
  // Hidden by the Earth (stored as zero): not linked, even with a cone of 180 deg.
  h.relay_x[0] = h.relay_y[0] = h.relay_z[0] = 0;
  ant.cone_half_angle_rad = kPi;
  EXPECT_FALSE(device_step(h, 0, ant, 6378137.0).good);
}

namespace {

// Every step's Sun and nadir (body axes) random unit vectors.
void random_sun_and_nadir(AttitudeHistory& h, std::mt19937_64& random) {
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t k = 0; k < h.steps; ++k) {
    const Vec3 s = normalized({u(random), u(random), u(random)});
    const Vec3 r = normalized({u(random), u(random), u(random)});
    h.sun_x[k] = float(s.x), h.sun_y[k] = float(s.y), h.sun_z[k] = float(s.z);
    h.nadir_x[k] = float(r.x), h.nadir_y[k] = float(r.y), h.nadir_z[k] = float(r.z);
  }
}

}  // namespace

TEST(DeviceCounter, RunsAndSumsDoNotDependOnTheTiles) {
  const std::size_t n = 1000;
  AttitudeHistory h = allocate_history(n, false, false, false, 1);
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> u(-1, 1);
  random_sun_and_nadir(h, random);
  for (std::size_t k = 0; k < n; ++k) {
    h.inv_radius_per_m[k] = static_cast<float>(1.0 / 6878137.0);
    h.eclipse[k] = u(random) > 0.3;
    h.mode[k] = static_cast<AttitudeMode>(k % 4);
    const bool hidden = (k / 37) % 3 == 0;  // runs of hidden steps: gaps, contacts
    h.relay_x[k] = hidden ? 0.0f : h.sun_x[k];
    h.relay_y[k] = hidden ? 0.0f : h.sun_y[k];
    h.relay_z[k] = hidden ? 0.0f : h.sun_z[k];
  }
  Device rad{"RAD", DeviceType::radiator, {0, 1, 0}, 5 * kDeg};
  Device ant{"ANT", DeviceType::relay_antenna, {0, 0, -1}, 0, {0}, 120 * kDeg};
  Device sa{"SA", DeviceType::solar_panel, {0, 0, -1}};
  for (const Device& d : {rad, ant, sa}) {
    DeviceCounter whole(d, 6378137.0), tiled(d, 6378137.0), stepped(d, 6378137.0);
    whole.add(h, 0, n);
    for (std::size_t b = 0; b < n; b += 64) tiled.add(h, b, std::min(n, b + 64));
    for (std::size_t k = 0; k < n; ++k)
      stepped.add_step(device_step(h, k, d, 6378137.0), h.mode[k]);
    for (const DeviceCounter* other : {&tiled, &stepped}) {
      const DeviceCounts a = whole.result(), b = other->result();
      EXPECT_EQ(a.steps, b.steps);
      EXPECT_EQ(a.good, b.good) << d.name;
      EXPECT_EQ(a.contacts, b.contacts) << d.name;
      EXPECT_EQ(a.longest_gap, b.longest_gap) << d.name;
      EXPECT_EQ(a.sum, b.sum) << d.name;  // exact sums: the same bits
      EXPECT_EQ(a.sunlit, b.sunlit);
      for (int m = 0; m < 4; ++m) EXPECT_EQ(a.mode_sum[m], b.mode_sum[m]);
    }
  }
  // The relay: the counts by hand.
  DeviceCounter c(ant, 6378137.0);
  c.add(h, 0, n);
  std::uint64_t linked = 0, contacts = 0, gap = 0, longest = 0;
  bool was = false;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 v{h.relay_x[k], h.relay_y[k], h.relay_z[k]};
    const bool l = norm(v) > 0.5 && angle_between(ant.axis_B, v) <= ant.cone_half_angle_rad;
    linked += l, contacts += l && !was, gap = l ? 0 : gap + 1, longest = std::max(longest, gap);
    was = l;
  }
  EXPECT_EQ(c.result().good, linked);
  EXPECT_EQ(c.result().contacts, contacts);
  EXPECT_EQ(c.result().longest_gap, longest);
  EXPECT_GT(contacts, 5u);
}

// The device kernels on every instruction set this CPU has, against the step-by-step form
// (device_step and add_step): a history whose radius jumps about (the radiator's table rows
// change inside a vector), rays that shade and cut, two relays with a cone under 90 deg and
// one over it (and every seventh step a relay on the narrow cone's edge, where the float test
// hands over to the double one), tiles of awkward lengths. Every count and every sum the
// same bits.
TEST(DeviceKernels, EveryPathCountsAsTheStepByStepForm) {
  const std::size_t n = 3000;
  AttitudeHistory h = allocate_history(n, false, false, false, 2, 0, 3);
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> u(-1, 1);
  random_sun_and_nadir(h, random);
  for (std::size_t k = 0; k < n; ++k) {
    h.inv_radius_per_m[k] = static_cast<float>(1.0 / (6.9e6 + 3e3 * u(random)));  // rows apart
    h.eclipse[k] = u(random) > 0.4;
    h.mode[k] = static_cast<AttitudeMode>((k / 5) % 4);
    for (std::size_t j = 0; j < 2; ++j) {
      const Vec3 q = normalized({u(random), u(random), u(random)});
      const bool hidden = ((k + 11 * j) / 29) % 3 == 0;
      h.relay_x[j * h.relay_stride + k] = hidden ? 0.0f : float(q.x);
      h.relay_y[j * h.relay_stride + k] = hidden ? 0.0f : float(q.y);
      h.relay_z[j * h.relay_stride + k] = hidden ? 0.0f : float(q.z);
    }
    for (std::size_t ray = 0; ray < 3; ++ray)
      h.ray_blocked[ray * h.part_stride + k] = u(random) > 0.7;
    if (k % 7 == 0) {  // relay 0 on the narrow cone's edge, within 1e-9 to 1e-5 rad of it
      const double off = (k % 2 ? 1 : -1) * std::pow(10.0, -5.0 - double(k / 7 % 5));
      const double theta = 70 * kDeg + off;
      const Vec3 q{0.6 * std::cos(theta), std::sin(theta), 0.8 * std::cos(theta)};
      h.relay_x[k] = float(q.x), h.relay_y[k] = float(q.y), h.relay_z[k] = float(q.z);
    }
  }
  Device rad{"RAD", DeviceType::radiator, {0, 0.6, -0.8}, 5 * kDeg};
  Device shaded = rad;
  shaded.sun_ray = 0;
  Device narrow{"ANT", DeviceType::relay_antenna, {0.6, 0, 0.8}, 0, {0, 1}, 70 * kDeg};
  narrow.relay_rays = {1, -1};
  Device wide = narrow;
  wide.cone_half_angle_rad = 110 * kDeg, wide.relay_rays = {};
  Device sa{"SA", DeviceType::solar_panel, {0, 0, -1}};
  Device shaded_sa = sa;
  shaded_sa.sun_ray = 2;
  const SimdPath best = simd_path();
  for (const Device& d : {rad, shaded, narrow, wide, sa, shaded_sa}) {
    DeviceCounter stepped(d, 6378137.0);
    for (std::size_t k = 0; k < n; ++k)
      stepped.add_step(device_step(h, k, d, 6378137.0), h.mode[k]);
    const DeviceCounts want = stepped.result();
    EXPECT_GT(want.sum + double(want.good), 0.0) << d.name;
    for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
      if (set_simd_path(path) != path) continue;  // this CPU lacks it
      DeviceCounter tiled(d, 6378137.0);
      for (std::size_t b = 0, len = 1; b < n; b += len, len = len * 3 % 1021 + 1)
        tiled.add(h, b, std::min(n, b + len));
      const DeviceCounts got = tiled.result();
      const std::string at = d.name + " on " + std::string(simd_path_name(path));
      EXPECT_EQ(got.steps, want.steps) << at;
      EXPECT_EQ(got.good, want.good) << at;
      EXPECT_EQ(got.contacts, want.contacts) << at;
      EXPECT_EQ(got.longest_gap, want.longest_gap) << at;
      EXPECT_EQ(got.sum, want.sum) << at;
      EXPECT_EQ(got.sunlit, want.sunlit) << at;
      for (int m = 0; m < 4; ++m) {
        EXPECT_EQ(got.mode_sum[m], want.mode_sum[m]) << at;
        EXPECT_EQ(got.mode_steps[m], want.mode_steps[m]) << at;
      }
    }
    set_simd_path(best);
  }
}

// LinkRuns::steps (a word of steps at once) against step (one at a time) on random words
// with long and short runs, carried across words of every length.
TEST(DeviceKernels, LinkRunsByWordsAsStepByStep) {
  std::mt19937_64 random(3);
  for (int trial = 0; trial < 2000; ++trial) {
    LinkRuns words, steps;
    const int density = trial % 5;  // 0: all clear ... 4: mostly linked
    for (int w = 0; w < 6; ++w) {
      std::uint64_t bits = random();
      if (density == 0) bits = 0;
      if (density == 1) bits &= random() & random();
      if (density == 3) bits |= random() | random();
      if (density == 4) bits = ~std::uint64_t{0} ^ (std::uint64_t{1} << (random() % 64));
      const unsigned len = 1 + static_cast<unsigned>(random() % 64);
      words.steps(bits, len);
      for (unsigned i = 0; i < len; ++i) steps.step((bits >> i) & 1u);
      ASSERT_EQ(words.good, steps.good) << trial;
      ASSERT_EQ(words.contacts, steps.contacts) << trial;
      ASSERT_EQ(words.longest_gap, steps.longest_gap) << trial << " word " << w;
      ASSERT_EQ(words.open_gap, steps.open_gap) << trial;
      ASSERT_EQ(words.was_linked, steps.was_linked) << trial;
    }
  }
}

TEST(DeviceNames, TypesAndFieldsRoundTrip) {
  for (DeviceType t : {DeviceType::radiator, DeviceType::relay_antenna, DeviceType::solar_panel}) {
    EXPECT_EQ(parse_device_type(device_type_name(t)), t);
    for (DeviceField f : device_fields(t))
      EXPECT_EQ(parse_device_field(t, device_field_name(f)), f);
  }
  EXPECT_FALSE(parse_device_field(DeviceType::radiator, "linked"));
  EXPECT_FALSE(parse_device_type("antenna"));
}
