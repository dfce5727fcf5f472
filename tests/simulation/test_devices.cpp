// The devices (docs/model.md 17) over whole flights, against closed forms: a relay seen from
// a polar orbit, a radiator and a panel of a nadir-pointing sun-synchronous flight, a panel
// that the sun-pointing mode turns to the Sun; and the fast path against the reference path,
// over threads and packed for other processes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "flight_fixture.hpp"
#include "stplace/model/dynamics/orbit_summary.hpp"
#include "stplace/model/sensors/device.hpp"
#include "stplace/simulation/simulation.hpp"

using namespace stplace;
using stplace::testing::circular_setup;
using stplace::testing::nadir_only;

namespace {

const std::vector<ObjectiveTerm> kMeanTrel = {{ObjectiveTerm::Kind::mean_t_rel, 0, 1.0}};

std::vector<Tracker> one_tracker() {
  return {{"A", boresight_from_az_el(90 * kDeg, 30 * kDeg), 35 * kDeg, 20 * kDeg, 0}};
}

// 500 km sun-synchronous, LTAN 10:30 at the 2026 equinox (beta about -22.3 deg).
SimulationSetup sso_nadir() {
  SimulationSetup f(circular_setup(500, 97.4018, 337.856));
  nadir_only(f);
  f.replications = 2;
  return f;
}

Device device(const char* name, DeviceType type, Vec3 axis) {
  Device d;
  d.name = name;
  d.type = type;
  d.axis_B = normalized(axis);
  return d;
}

// Fraction of time a polar circular orbit of radius r sees a relay at D in the equatorial
// plane, the two uncorrelated (the relay turns with the Earth, the orbit plane is fixed):
// p = cos u a + sin u z, q = cos l a + sin l b, so cos(angle) = cos u cos l; visible when
// the angle is below g = acos(rho / r) + acos(rho / D). With u and l uniform,
// P = (1 / 2 pi) int P_u(cos u cos l > cos g) dl, where for cos l > 0 the fraction of u is
// acos(x) / pi and for cos l < 0 it is 1 - acos(x) / pi, x = cos g / cos l clamped to [-1, 1].
double polar_relay_fraction(double r, double D, double rho) {
  const double c = std::cos(std::acos(rho / r) + std::acos(rho / D));
  const int n = 200000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double cl = std::cos((i + 0.5) * 2 * kPi / n);
    const double a = std::acos(std::clamp(c / cl, -1.0, 1.0)) / kPi;
    sum += cl > 0 ? a : 1.0 - a;
  }
  return sum / n;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

TEST(Devices, PolarOrbitSeesAnEquatorialRelayAsTheClosedFormSays) {
  SimulationSetup f(circular_setup(600, 90.0));
  nadir_only(f);
  f.duration_s = 20 * 86400.0;  // the orbit and the Earth's turn decorrelate over days
  f.step_s = 30;
  f.replications = 1;
  f.relays = {{0.0, 100e3}};
  Device ant = device("ANT", DeviceType::relay_antenna, {0, 0, -1});
  ant.relays = {0};
  ant.cone_half_angle_rad = kPi;  // no cone limit
  const Evaluation ev = evaluate_placement(f, one_tracker(), kMeanTrel, 1, {ant});
  const double R = f.constants.earth_radius_m;
  const double expected = polar_relay_fraction(R + 600e3, kGeostationaryRadius_m, R + 100e3);
  EXPECT_NEAR(ev.devices[0].linked.mean, expected, 0.005) << "closed form " << expected;
  EXPECT_GT(expected, 0.3);
  // Linked runs: about two a relative turn of the orbit; each an orbit at most.
  EXPECT_GT(ev.devices[0].contacts_per_orbit.mean, 0.5);
  EXPECT_LE(ev.devices[0].contacts_per_orbit.mean, 1.5);
}

TEST(Devices, NadirFlightRadiatorAndPanelMatchTheGeometry) {
  SimulationSetup f(sso_nadir());
  // One orbit at 1 s: the window of check's eclipse fraction.
  f.step_s = 1;
  f.duration_s = std::floor(summarize_orbit(f).keplerian_period_s);
  const OrbitSummary summary = summarize_orbit(f);
  const double H = (f.constants.earth_radius_m + 500e3) / f.constants.earth_radius_m;
  // Nadir attitude: +z_B at nadir, -y_B along the orbit normal h = r x v (y_L = -h).
  std::vector<Device> devices = {
      device("NADIR", DeviceType::radiator, {0, 0, 1}),      // faces the Earth: F = 1/H^2
      device("ZENITH", DeviceType::radiator, {0, 0, -1}),    // faces away: F = 0
      device("SIDE", DeviceType::radiator, {1, 0, 0}),       // phi = 90 deg
      device("HSIDE", DeviceType::radiator, {0, -1, 0}),     // the Sun 90 - beta away
      device("ANTIH", DeviceType::radiator, {0, 1, 0}),      // the Sun 90 + beta away
      device("PANEL", DeviceType::solar_panel, {0, 1, 0})};  // power sin(-beta) when lit
  for (Device& d : devices) d.sun_margin_rad = 5 * kDeg;
  const Evaluation ev = evaluate_placement(f, one_tracker(), kMeanTrel, 1, devices);
  EXPECT_NEAR(ev.devices[0].earth_view_factor.mean, 1.0 / (H * H), 2e-6);
  EXPECT_NEAR(ev.devices[1].earth_view_factor.mean, 0.0, 1e-12);
  EXPECT_NEAR(ev.devices[2].earth_view_factor.mean, plate_to_sphere_view_factor(0.0, H), 2e-6);
  // beta is -22.3 deg: the h side is 112 deg from the Sun (Sun-free beyond 95), the other
  // side 68 deg (Sun-free only in eclipse).
  ASSERT_LT(summary.beta_rad, -10 * kDeg);
  EXPECT_EQ(ev.devices[3].sun_free.mean, 1.0);
  EXPECT_NEAR(ev.devices[4].sun_free.mean, summary.eclipse_fraction, 0.0005);
  EXPECT_NEAR(ev.devices[5].power_factor_sunlit, std::sin(-summary.beta_rad), 2e-3);
  EXPECT_NEAR(ev.devices[5].power_factor.mean,
              std::sin(-summary.beta_rad) * (1 - summary.eclipse_fraction), 3e-3);
}

TEST(Devices, SunPointingTurnsThePanelNormalToTheSun) {
  SimulationSetup f(circular_setup(500, 97.4018, 337.856));
  f.replications = 2;
  const Device panel = device("SA", DeviceType::solar_panel, f.attitude.panel_normal_B);
  const Evaluation ev = evaluate_placement(f, one_tracker(), kMeanTrel, 1, {panel});
  const auto sun_pointing = static_cast<std::size_t>(AttitudeMode::sun_pointing);
  const auto eclipse = static_cast<std::size_t>(AttitudeMode::eclipse);
  EXPECT_NEAR(ev.devices[0].power_factor_by_mode[sun_pointing], 1.0, 1e-6);
  EXPECT_EQ(ev.devices[0].power_factor_by_mode[eclipse], 0.0);
}

TEST(Devices, FastPathAgreesWithTheReferencePath) {
  SimulationSetup f(circular_setup(500, 97.4018, 337.856));
  f.replications = 3;
  f.relays = {{9 * kDeg, 100e3}, {31 * kDeg, 100e3}};
  Device ant = device("ANT", DeviceType::relay_antenna, boresight_from_az_el(0, 60 * kDeg));
  ant.relays = {0, 1};
  ant.cone_half_angle_rad = 65 * kDeg;
  Device rad = device("RAD", DeviceType::radiator, boresight_from_az_el(-90 * kDeg, -20 * kDeg));
  rad.sun_margin_rad = 5 * kDeg;
  const Device sa =
      device("SA", DeviceType::solar_panel, boresight_from_az_el(30 * kDeg, 50 * kDeg));
  const std::vector<Device> devices = {rad, ant, sa};
  const Evaluation fast = evaluate_placement(f, one_tracker(), kMeanTrel, 2, devices);
  const Evaluation ref = evaluate_placement_reference(f, one_tracker(), kMeanTrel, 2, devices);
  ASSERT_EQ(fast.devices.size(), 3u);
  // Single-precision histories against double-precision angles: a step on a threshold may
  // go the other way; the view factor from the table.
  EXPECT_NEAR(fast.devices[0].sun_free.mean, ref.devices[0].sun_free.mean, 1e-3);
  EXPECT_NEAR(fast.devices[0].earth_view_factor.mean, ref.devices[0].earth_view_factor.mean, 2e-6);
  EXPECT_NEAR(fast.devices[1].linked.mean, ref.devices[1].linked.mean, 1e-3);
  EXPECT_NEAR(fast.devices[1].longest_gap_s, ref.devices[1].longest_gap_s, 2 * f.step_s);
  EXPECT_NEAR(fast.devices[2].power_factor.mean, ref.devices[2].power_factor.mean, 1e-6);
  EXPECT_GT(fast.devices[1].linked.mean, 0.05);
  EXPECT_LT(fast.devices[1].linked.mean, 0.95);
}

TEST(Devices, BitIdenticalOverThreadsCachesAndProcesses) {
  SimulationSetup f(circular_setup(500, 97.4018, 337.856));
  f.replications = 5;
  f.relays = {{9 * kDeg, 100e3}};
  Device ant = device("ANT", DeviceType::relay_antenna, boresight_from_az_el(0, 60 * kDeg));
  ant.relays = {0};
  ant.cone_half_angle_rad = 65 * kDeg;
  const Device rad = device("RAD", DeviceType::radiator, {0, 1, 0});
  const std::vector<Device> devices = {rad, ant};
  std::vector<ObjectiveTerm> objective = kMeanTrel;
  ObjectiveTerm term{ObjectiveTerm::Kind::device, 0, -2.0};
  term.device = 0, term.field = DeviceField::earth_view_factor, term.device_name = "RAD";
  objective.push_back(term);
  term.device = 1, term.field = DeviceField::linked, term.device_name = "ANT", term.weight = 1;
  objective.push_back(term);
  const Evaluation one = evaluate_placement(f, one_tracker(), objective, 1, devices);
  const Evaluation two = evaluate_placement(f, one_tracker(), objective, 2, devices);
  const HistoryCache cache(
      f, ExecutionContext(2).with_cache_bytes(2 * f.steps() *
                                              history_bytes_per_step(f)));  // 2 cached, 3 streamed
  const Evaluation cached = cache.evaluate(one_tracker(), objective, true, devices);
  std::vector<std::uint64_t> packed =
      count_replications(f, one_tracker(), objective, 0, 2, 1, devices);
  const std::vector<std::uint64_t> rest =
      count_replications(f, one_tracker(), objective, 2, 5, 1, devices);
  packed.insert(packed.end(), rest.begin(), rest.end());
  const Evaluation gathered = evaluation_from_counts(packed, f, one_tracker(), objective);
  for (const Evaluation* other : {&two, &cached, &gathered}) {
    ASSERT_EQ(other->devices.size(), 2u);
    EXPECT_TRUE(same_bits(one.objective, other->objective));
    EXPECT_TRUE(same_bits(one.objective_se, other->objective_se));
    for (std::size_t d = 0; d < 2; ++d) {
      EXPECT_TRUE(same_bits(one.devices[d].earth_view_factor.mean,
                            other->devices[d].earth_view_factor.mean));
      EXPECT_TRUE(same_bits(one.devices[d].linked.se, other->devices[d].linked.se));
      EXPECT_EQ(one.devices[d].longest_gap_s, other->devices[d].longest_gap_s);
    }
  }
  // The objective is the weighted sum of the device fields with the tracker term.
  EXPECT_NEAR(one.objective,
              one.trackers[0].t_rel.mean - 2 * one.devices[0].earth_view_factor.mean +
                  one.devices[1].linked.mean,
              1e-12);
  EXPECT_TRUE(std::isfinite(one.objective_se));
  EXPECT_TRUE(same_bits(cache.objective(one_tracker(), objective, devices), one.objective));
}
