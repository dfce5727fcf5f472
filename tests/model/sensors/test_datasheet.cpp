// The datasheet model (docs/model.md sections 11-13) in the tracker test: the Moon cone, the
// lit and the dark Earth limb, the conical shadow; each against a hand-computed case,
// and every SIMD path against the scalar one on a flown history with all of them on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "flight_fixture.hpp"
#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/rng.hpp"
#include "stplace/model/sensors/tracker.hpp"

using namespace stplace;
using namespace stplace::testing;

namespace {

const double R = 6378137.0, r = R + 500e3;

// One step with chosen body-frame Sun, nadir and Moon (zero: the Moon cannot blind).
AttitudeHistory one_step(Vec3 sun_B, Vec3 nadir_B, Vec3 moon_B = {}, float illumination = 1) {
  AttitudeHistory h = allocate_history(1, true);
  h.sun_x[0] = float(sun_B.x), h.sun_y[0] = float(sun_B.y), h.sun_z[0] = float(sun_B.z);
  h.nadir_x[0] = float(nadir_B.x), h.nadir_y[0] = float(nadir_B.y), h.nadir_z[0] = float(nadir_B.z);
  h.moon_x[0] = float(moon_B.x), h.moon_y[0] = float(moon_B.y), h.moon_z[0] = float(moon_B.z);
  h.moon_illumination[0] = illumination;
  h.inv_radius_per_m[0] = float(1.0 / r);
  h.sun_can_blind[0] = 1;
  return h;
}

Vec3 in_xz(double angle_from_z_rad) {  // a unit vector in the x-z plane, from +z towards +x
  return {std::sin(angle_from_z_rad), 0, std::cos(angle_from_z_rad)};
}

Tracker datasheet_tracker() {
  Tracker t{"T", {1, 0, 0}, 30 * kDeg, 20 * kDeg, 0};
  t.moon_exclusion_rad = 25 * kDeg;
  t.earth_dark_exclusion_rad = 5 * kDeg;
  return t;
}

}  // namespace

// The Moon 24.9 deg off the boresight blinds, 25.1 deg does not; a zero Moon (hidden,
// or dimmer than the history's least illumination) never does; the tracker's own
// least illumination gates it. Causes carry 4 for the Moon.
TEST(Datasheet, MoonConeOnBothSides) {
  Tracker t = datasheet_tracker();
  const Vec3 sun{0, 0, -1}, nadir{-1, 0, 0};  // Sun and Earth far from the boresight +x
  auto moon_at = [](double deg) { return Vec3{std::cos(deg * kDeg), std::sin(deg * kDeg), 0}; };
  EXPECT_EQ(evaluate_tracker(one_step(sun, nadir, moon_at(24.9)), t, R, nullptr).moon, 1u);
  EXPECT_EQ(evaluate_tracker(one_step(sun, nadir, moon_at(25.1)), t, R, nullptr).moon, 0u);
  EXPECT_EQ(evaluate_tracker(one_step(sun, nadir, {}), t, R, nullptr).moon, 0u);
  std::uint8_t sky = 9, cause = 9;
  const TrackerCounts c = evaluate_tracker(one_step(sun, nadir, moon_at(3)), t, R, &sky, &cause);
  EXPECT_EQ(c.sky, 0u);
  EXPECT_EQ(sky, 0);
  EXPECT_EQ(cause, 4);
  t.moon_min_illumination = 0.5;  // a half Moon and brighter blinds; a crescent does not
  EXPECT_EQ(evaluate_tracker(one_step(sun, nadir, moon_at(3), 0.6f), t, R, nullptr).moon, 1u);
  EXPECT_EQ(evaluate_tracker(one_step(sun, nadir, moon_at(3), 0.4f), t, R, nullptr).moon, 0u);
  t.moon_exclusion_rad.reset();  // no Moon test at all
  EXPECT_EQ(evaluate_tracker(one_step(sun, nadir, moon_at(3)), t, R, nullptr).moon, 0u);
}

// The lit and the dark limb (docs/model.md 12). Nadir along +z of the body, the boresight in
// the x-z plane 78.02 deg from nadir (10 deg beyond the limb, rho_E = 68.02 deg at 500 km):
// the limb point nearest it is at u = +x. Sun along +x: that limb is lit (P . S = d > 0),
// the lit extra (20 deg) applies and the tracker is blocked; Sun along -x: dark, the dark
// extra (5 deg) applies and it sees sky; Sun at the zenith (-z): P . S = R_a > 0, lit.
TEST(Datasheet, LitAndDarkLimb) {
  const Tracker t = [] {
    Tracker x = datasheet_tracker();
    x.boresight_B = in_xz(std::asin(R / r) + 10 * kDeg);
    x.sun_exclusion_rad = 1 * kDeg;  // the Sun never blinds here
    return x;
  }();
  const Vec3 nadir{0, 0, 1};
  EXPECT_EQ(evaluate_tracker(one_step({1, 0, 0}, nadir), t, R, nullptr).earth, 1u);
  EXPECT_EQ(evaluate_tracker(one_step({-1, 0, 0}, nadir), t, R, nullptr).earth, 0u);
  EXPECT_EQ(evaluate_tracker(one_step({0, 0, -1}, nadir), t, R, nullptr).earth, 1u);
  // The Sun above the limb point but behind the Earth's centre seen from there: along
  // P itself the limb is lit, against it dark, whatever n . S.
  const double rho = std::asin(R / r), d = std::sqrt(r * r - R * R);
  const Vec3 P{d, 0, -R};  // -R_a n + d u with u = +x, n = +z
  const Vec3 p = normalized(P);
  EXPECT_EQ(evaluate_tracker(one_step(p, nadir), t, R, nullptr).earth, 1u);
  EXPECT_EQ(evaluate_tracker(one_step(-1.0 * p, nadir), t, R, nullptr).earth, 0u);
  // Between the extras: 12 deg beyond the limb, blocked by neither once dark, by the lit one.
  Tracker between = t;
  between.boresight_B = in_xz(rho + 12 * kDeg);
  EXPECT_EQ(evaluate_tracker(one_step({1, 0, 0}, nadir), between, R, nullptr).earth, 1u);
  EXPECT_EQ(evaluate_tracker(one_step({-1, 0, 0}, nadir), between, R, nullptr).earth, 0u);
  // Without a dark extra both limbs take the lit one.
  Tracker lit_only = t;
  lit_only.earth_dark_exclusion_rad.reset();
  EXPECT_EQ(evaluate_tracker(one_step({-1, 0, 0}, nadir), lit_only, R, nullptr).earth, 1u);
}

// The visible solar disc against a numerical overlap of the two discs (a 2000 x 2000
// grid over the Sun's disc in the tangent plane): umbra 0, full Sun 1, and partial
// phases in between; at the cylinder's edge (the Sun's centre on the Earth's limb) about
// half the disc shows.
TEST(Datasheet, ConicalShadowMatchesTheDiscOverlap) {
  const double sun_distance = 1.0 * kAstronomicalUnit_m, sun_radius = 696000e3;
  const Vec3 sun_dir{1, 0, 0};
  const double b = std::asin(R / r);
  // Satellite in the orbit plane at angle phi beyond the terminator: r = r (cos phi', sin phi').
  for (double c_deg : {b / kDeg - 0.5, b / kDeg - 0.2, b / kDeg, b / kDeg + 0.2, b / kDeg + 0.5}) {
    // Place the satellite so that the angle between -r and the Sun seen from it is c.
    // With the Sun at infinity, c is the angle between -r_hat and +x: r_hat = -(cos c, sin c).
    const double c = c_deg * kDeg;
    const Vec3 pos = r * Vec3{-std::cos(c), -std::sin(c), 0};
    const double nu = visible_sun_fraction(pos, sun_distance * sun_dir, R, sun_radius);
    // The numeric overlap in the small-angle plane: Sun disc radius a at the origin,
    // Earth disc radius b at distance c' (the exact separation from the satellite).
    const Vec3 to_sun = sun_distance * sun_dir - pos;
    const double a = std::asin(sun_radius / norm(to_sun));
    const double cc = angle_between(-1.0 * pos, to_sun);
    const int n = 2000;
    long inside_sun = 0, hidden = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double x = a * (2.0 * (i + 0.5) / n - 1), y = a * (2.0 * (j + 0.5) / n - 1);
        if (x * x + y * y > a * a) continue;
        ++inside_sun;
        hidden += (x - cc) * (x - cc) + y * y < b * b;
      }
    const double numeric = 1.0 - double(hidden) / double(inside_sun);
    EXPECT_NEAR(nu, numeric, 2e-3) << "c = " << c_deg << " deg";
  }
  EXPECT_EQ(visible_sun_fraction(r * Vec3{-1, 0, 0}, sun_distance * sun_dir, R), 0.0);  // umbra
  EXPECT_EQ(visible_sun_fraction(r * Vec3{1, 0, 0}, sun_distance * sun_dir, R), 1.0);
  const Vec3 edge = r * Vec3{-std::cos(b), -std::sin(b), 0};
  EXPECT_NEAR(visible_sun_fraction(edge, sun_distance * sun_dir, R), 0.5, 0.01);
}

// Over the first orbit (check's figures): the umbra is a little shorter than the
// cylinder's shadow and the penumbra lies around its edges, about 9 s at each at 500 km;
// the cylinder's edge is the penumbra's middle: umbra + penumbra / 2 = cylinder.
TEST(Datasheet, UmbraAndPenumbraAroundTheCylinder) {
  FlightSetup f = circular_setup(500, 97.4, 0);
  const OrbitSummary cylinder = summarize_orbit(f);
  f.eclipse = EclipseModel::conical;
  const OrbitSummary cone = summarize_orbit(f);
  EXPECT_GT(cone.penumbra_fraction, 0.0);
  EXPECT_LT(cone.umbra_fraction, cylinder.eclipse_fraction);
  const double penumbra_s = cone.penumbra_fraction * cone.keplerian_period_s;
  EXPECT_GT(penumbra_s, 2 * 6.0);
  EXPECT_LT(penumbra_s, 2 * 14.0);
  EXPECT_NEAR(cone.umbra_fraction + cone.penumbra_fraction / 2, cylinder.eclipse_fraction, 0.0006);
  EXPECT_EQ(cylinder.penumbra_fraction, 0.0);
}

// The history build's no-cone test (far_from_shadow_edges) against the cones themselves:
// wherever it decides, visible_sun_fraction says the same, over points from 200 km to
// 36 000 km up, half of them drawn within 100 km of the shadow cylinder's surface, and the
// Sun from 0.983 to 1.017 au. It decides most points, and none inside the penumbra.
TEST(Datasheet, TheNoConeTestDecidesAsTheCones) {
  const double R_E = Constants{}.earth_radius_m;
  RandomStream random(7, 0);
  const Vec3 sun{0.6, 0.0, 0.8};  // unit
  std::size_t decided = 0, penumbra = 0;
  const std::size_t n = 200000;
  for (std::size_t i = 0; i < n; ++i) {
    const double radius = R_E + random.uniform(200e3, 36000e3);
    double behind = random.uniform(-1.0, 1.0) * radius;  // along -S
    double across = std::sqrt(std::max(0.0, radius * radius - behind * behind));
    if (i % 2 == 0 && radius > R_E + 100e3)  // near the cylinder's surface
      across = R_E + random.uniform(-100e3, 100e3),
      behind = -std::sqrt(radius * radius - across * across);
    const double turn = random.uniform(0.0, 2.0 * kPi);
    const Vec3 side1{0.0, 1.0, 0.0}, side2 = cross(sun, side1);
    const Vec3 r_m =
        (-behind) * sun + (across * std::cos(turn)) * side1 + (across * std::sin(turn)) * side2;
    const double distance_m = random.uniform(0.983, 1.017) * kAstronomicalUnit_m;
    const double quick = far_from_shadow_edges(r_m, sun, distance_m, R_E);
    const double exact = visible_sun_fraction(r_m, distance_m * sun, R_E);
    if (exact > 0.0 && exact < 1.0) {
      ++penumbra;
      ASSERT_TRUE(std::isnan(quick)) << i;
    }
    if (std::isnan(quick)) continue;
    ++decided;
    ASSERT_EQ(quick, exact) << i << " at r = " << r_m.x << ", " << r_m.y << ", " << r_m.z;
  }
  EXPECT_GT(decided, n * 3 / 4);
  EXPECT_GT(penumbra, 100u);
}

// Every SIMD path decides every step as the scalar one does, with the Moon, the dark
// limb and a least illumination on, on a history flown through a month (every phase).
TEST(Datasheet, EverySimdPathAgreesWithTheMoonAndTheDarkLimb) {
  FlightSetup f = circular_setup(500, 97.4, 30);
  f.duration_s = 30 * 86400;
  f.step_s = 61;
  f.moon.enabled = true;
  f.eclipse = EclipseModel::conical;
  const AttitudeHistory h = build_history(f, 0);
  std::vector<Tracker> trackers;
  for (int i = 0; i < 5; ++i) {
    Tracker t = datasheet_tracker();
    t.name = std::string("t") + std::to_string(i);
    t.boresight_B = boresight_from_az_el((-150 + 70 * i) * kDeg, (40 - 25 * i) * kDeg);
    if (i == 1) t.moon_min_illumination = 0.5;
    if (i == 2) t.earth_dark_exclusion_rad.reset();
    if (i == 3) t.moon_exclusion_rad.reset();
    trackers.push_back(t);
  }
  const SimdPath best = simd_path();
  std::vector<std::vector<std::uint8_t>> reference;
  std::vector<TrackerCounts> reference_fused;
  for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
    if (set_simd_path(path) != path) continue;
    SCOPED_TRACE(std::string(simd_path_name(path)));
    std::vector<std::vector<std::uint8_t>> causes(trackers.size(),
                                                  std::vector<std::uint8_t>(h.steps));
    std::vector<std::uint8_t> sky(h.steps);
    std::uint64_t moon_steps = 0;
    for (std::size_t t = 0; t < trackers.size(); ++t)
      moon_steps += evaluate_tracker(h, trackers[t], R, sky.data(), causes[t].data()).moon;
    EXPECT_GT(moon_steps, 10u);  // the Moon does blind
    if (reference.empty()) reference = causes;
    EXPECT_EQ(causes, reference);
    const PlacementTests placement(trackers, R);
    EXPECT_TRUE(placement.moon && placement.moon_phase && placement.dark_limb);
    std::vector<TrackerCounts> counts(trackers.size());
    std::vector<std::uint8_t> coverage(kTileSteps);
    for (std::size_t begin = 0; begin < h.steps; begin += kTileSteps)
      evaluate_trackers(h, begin, std::min(h.steps, begin + kTileSteps), placement, coverage.data(),
                        counts.data());
    for (std::size_t t = 0; t < trackers.size(); ++t) {
      std::uint64_t sky_n = 0, moon_n = 0;
      for (std::uint8_t c : causes[t]) sky_n += c == 0, moon_n += (c & 4) != 0;
      EXPECT_EQ(counts[t].sky, sky_n) << t;
      EXPECT_EQ(counts[t].moon, moon_n) << t;
    }
    // The map kernel with the first tracker's exclusions at the five boresights.
    std::vector<float> dx, dy, dz;
    for (const Tracker& t : trackers) {
      dx.push_back(float(t.boresight_B.x)), dy.push_back(float(t.boresight_B.y));
      dz.push_back(float(t.boresight_B.z));
    }
    const std::size_t D = trackers.size();
    std::vector<std::uint32_t> msky(D), msun(D), mearth(D), mmasked(D), mmoon(D);
    evaluate_directions(h, trackers[0], R, {dx, dy, dz}, nullptr,
                        {msky.data(), msun.data(), mearth.data(), mmasked.data(), mmoon.data()});
    for (std::size_t d = 0; d < D; ++d) {
      Tracker probe = trackers[0];
      probe.boresight_B = trackers[d].boresight_B;
      const TrackerCounts alone = evaluate_tracker(h, probe, R, nullptr);
      EXPECT_EQ(msky[d], alone.sky) << d;
      EXPECT_EQ(mmoon[d], alone.moon) << d;
      EXPECT_EQ(mearth[d], alone.earth) << d;
    }
  }
  set_simd_path(best);
  // A Moon test on a history flown without the Moon is refused, not read out of bounds.
  FlightSetup no_moon = circular_setup(500, 97.4, 30);
  no_moon.duration_s = 600;
  EXPECT_THROW(evaluate_tracker(build_history(no_moon, 0), trackers[0], R, nullptr),
               std::invalid_argument);
}
