// The devices of a problem file (docs/problem-files.md, "Devices"): bad input names its key,
// the resolved form loads back, and a joint search of trackers and devices keeps every
// constraint, a device's requirement included.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"
#include "stplace/problem/overrides.hpp"
#include "stplace/problem/problem.hpp"
#include "stplace/search/placement.hpp"
#include "stplace/search/study.hpp"
#include "stplace/simulation/simulation.hpp"

using namespace stplace;
using nlohmann::json;

namespace {

json with_devices() {
  return json::parse(R"({
    "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
    "simulation": {"duration_s": 43200, "step_s": 30, "replications": 4, "seed": 3},
    "attitude": {"imaging": {"max_off_nadir_deg": 45, "retarget_interval_s": 30}},
    "trackers": [
      {"name": "A", "az_deg": -90, "el_deg": 40, "sun_exclusion_deg": 40, "earth_exclusion_deg": 25,
       "region": {"outer": [[-170, 0], [-10, 0], [-10, 75], [-170, 75]]}},
      {"name": "B", "az_deg": -40, "el_deg": 45, "sun_exclusion_deg": 40, "earth_exclusion_deg": 25,
       "region": {"outer": [[-170, 0], [-10, 0], [-10, 75], [-170, 75]]}}
    ],
    "devices": [
      {"name": "RAD1", "type": "radiator", "az_deg": -90, "el_deg": 0, "sun_margin_deg": 5,
       "min_tracker_separation_deg": 30,
       "region": {"outer": [[-130, -40], [-50, -40], [-50, 40], [-130, 40]]}},
      {"name": "ANT1", "type": "relay_antenna", "az_deg": 0, "el_deg": 80,
       "relay_longitudes_deg": [9.0, 31.0], "cone_half_angle_deg": 65},
      {"type": "solar_panel", "normal_body": [0, 0, -1], "fixed": true}
    ],
    "constraints": {"min_separation_deg": 40, "min_device_tracker_separation_deg": 20,
                    "device_min": {"RAD1.sun_free": 0.9}},
    "objective": {"mean_t_rel": 1, "at_least_2": 1, "RAD1.earth_view_factor": -1, "ANT1.linked": 1},
    "optimizer": {"max_evals": 300, "starts": 3}
  })");
}

std::string error_after(std::initializer_list<const char*> assignments) {
  json doc = with_devices();
  try {
    for (const char* a : assignments) apply_override(doc, a);
    load_problem(doc);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DeviceInput, LoadsWithDefaultsAndRelayColumns) {
  const Problem p = load_problem(with_devices());
  ASSERT_EQ(p.devices.size(), 3u);
  EXPECT_EQ(p.devices[2].device.name, "SA1");  // numbered within its type
  EXPECT_EQ(p.devices[1].graze_m, 100e3);
  ASSERT_EQ(p.flight.relays.size(), 2u);
  EXPECT_NEAR(p.flight.relays[1].longitude_rad, 31 * kDeg, 1e-15);
  EXPECT_EQ(p.devices[1].device.relays, (std::vector<std::size_t>{0, 1}));
  EXPECT_NEAR(p.devices[0].min_tracker_separation_rad, 30 * kDeg, 1e-15);  // its own key wins
  EXPECT_NEAR(p.devices[1].min_tracker_separation_rad, 20 * kDeg, 1e-15);  // the constraints'
  ASSERT_EQ(p.requirements.size(), 1u);
  EXPECT_EQ(p.requirements[0].key(), "constraints.device_min.RAD1.sun_free");
  EXPECT_EQ(p.objective[1].key(), "RAD1.earth_view_factor");  // the keys in JSON's order
  // The resolved form loads back to the same devices.
  const Problem again = load_problem(resolved_json(p));
  ASSERT_EQ(again.devices.size(), 3u);
  for (std::size_t d = 0; d < 3; ++d) {
    EXPECT_LT(norm(again.devices[d].device.axis_B - p.devices[d].device.axis_B), 1e-12);
    EXPECT_EQ(again.devices[d].device.relays, p.devices[d].device.relays);
    EXPECT_EQ(again.devices[d].fixed, p.devices[d].fixed);
  }
  EXPECT_EQ(again.flight.relays, p.flight.relays);
  EXPECT_EQ(again.requirements[0].key(), p.requirements[0].key());
}

TEST(DeviceInput, BadInputsNameTheirKeyPath) {
  const std::vector<std::pair<std::vector<const char*>, const char*>> cases = {
      {{"devices.0.type=\"cooler\""}, "devices.0.type: expected \"radiator\", \"relay_antenna\""},
      {{"devices.1.relay_longitudes_deg=[]"},
       "devices.1.relay_longitudes_deg: expected a non-empty"},
      {{"devices.1.relay_longitudes_deg=[400]"}, "devices.1.relay_longitudes_deg.0: must be in"},
      {{"devices.1.cone_half_angle_deg=0"}, "devices.1.cone_half_angle_deg: must be in (0, 180]"},
      {{"devices.1.graze_km=-1"}, "devices.1.graze_km: must be in [0, 35786) km"},
      {{"devices.0.cone_half_angle_deg=10"},
       "devices.0.cone_half_angle_deg: applies to a relay_antenna only"},
      {{"devices.1.sun_margin_deg=5"}, "devices.1.sun_margin_deg: applies to a radiator only"},
      {{"devices.0.sun_margin_deg=90"}, "devices.0.sun_margin_deg: must be in [0, 90) deg"},
      {{"devices.0.name=\"A\""}, "devices.0.name: duplicate name \"A\""},
      {{"devices.0.name=\"RAD.1\""}, "devices.0.name: must not contain '.'"},
      {{"devices.0.normal_body=[0, 1, 0]"},
       "devices.0.normal_body: give either normal_body or az_deg/el_deg"},
      {{"devices.2.normal_body=[0, 0, 0]"}, "devices.2.normal_body: vector must be non-zero"},
      {{"devices.0.colour=1"}, "devices.0.colour: unknown key"},
      {{"objective.RAD2.sun_free=1"},
       "objective.RAD2.sun_free: no device named \"RAD2\"; did you mean RAD1?"},
      {{"objective.ANT1.sun_free=1"},
       "objective.ANT1.sun_free: a relay_antenna has no field \"sun_free\"; expected linked, "
       "contacts_per_orbit, longest_gap_s"},
      {{"constraints.device_min.RAD1.sun_free=1.5"},
       "constraints.device_min.RAD1.sun_free: must be in [0, 1]"},
      {{"constraints.device_max.ANT1.longest_gap_s=-1"},
       "constraints.device_max.ANT1.longest_gap_s: must be at least 0 s"},
      {{"constraints.device_min.sun_free=1"},
       "constraints.device_min.sun_free: the key is \"<device name>.<field>\""},
      {{"devices.0.min_tracker_separation_deg=200"},
       "devices.0.min_tracker_separation_deg: must be in [0, 180] deg"},
      {{"devices=3"}, "devices: expected a list of devices"},
  };
  for (const auto& [set, start] : cases) {
    const std::string message = error_after({});  // the base loads
    ASSERT_EQ(message, "");
    std::string got;
    {
      json doc = with_devices();
      try {
        for (const char* a : set) apply_override(doc, a);
        load_problem(doc);
      } catch (const InputError& e) {
        got = e.what();
      }
    }
    EXPECT_EQ(got.rfind(start, 0), 0u) << "got: " << got << "\nexpected to start: " << start;
  }
  // A fixed device needs a mounting direction; a free one starts deep in its region.
  json doc = with_devices();
  doc["devices"][0].erase("az_deg");
  doc["devices"][0].erase("el_deg");
  const Problem p = load_problem(doc);
  EXPECT_TRUE(p.devices[0].axis_defaulted);
  ASSERT_FALSE(p.notes.empty());
  doc["devices"][0]["fixed"] = true;
  EXPECT_THROW(load_problem(doc), InputError);
}

TEST(DeviceSearch, DecisionVectorAndConstraintsByHand) {
  const Problem problem = load_problem(with_devices());
  const PlacementProblem p(problem, 1);
  ASSERT_EQ(p.dimension(), 8u);  // A, B, RAD1, ANT1 (SA1 fixed)
  EXPECT_EQ(p.variable_names()[4], "RAD1_az_deg");
  EXPECT_EQ(p.variable_names()[7], "ANT1_el_deg");
  const std::vector<double> x = p.initial_x();
  EXPECT_NEAR(x[4], -90, 1e-9);
  EXPECT_NEAR(x[7], 80, 1e-9);
  const std::vector<double> c = p.constraints(x);
  const auto& names = p.constraint_names();
  ASSERT_EQ(c.size(), names.size());
  // RAD1 at (-90, 0) is 40 deg from A at (-90, 40): the 30 deg separation holds by 10 deg.
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == "RAD1-A min separation") {
      EXPECT_NEAR(c[i], 30 - 40, 1e-9);
    }
  // The devices move with x: the evaluation's radiator is where x puts it.
  std::vector<double> moved = x;
  moved[5] = -30;
  const std::vector<Device> devices = p.devices_at(moved);
  double az, el;
  az_el_from_boresight(devices[0].axis_B, az, el);
  EXPECT_NEAR(el / kDeg, -30, 1e-9);
  EXPECT_NE(p.objective(moved), p.objective(x));
  EXPECT_EQ(p.objective(x), p.evaluate(x).objective);
  EXPECT_EQ(p.objectives({&x, 1})[0], p.objective(x));
}

TEST(DeviceSearch, JointPlacementKeepsEveryConstraint) {
  const Problem problem = load_problem(with_devices());
  const StudyResult r = optimize_placement(problem, 2);
  EXPECT_LE(max_violation(r.constraint_values_deg), 0.0);
  ASSERT_EQ(r.best.devices.size(), 3u);
  EXPECT_GE(r.best.devices[0].sun_free.mean, 0.9);  // the requirement, on the search's streams
  for (std::size_t d = 0; d < 2; ++d) {
    const DeviceEntry& e = r.best_problem.devices[d];
    double az, el;
    az_el_from_boresight(e.device.axis_B, az, el);
    if (e.region) {
      EXPECT_LE(e.region->signed_distance_deg(az / kDeg, el / kDeg), 1e-9);
    }
    for (const TrackerEntry& t : r.best_problem.trackers)
      EXPECT_GE(angle_between(e.device.axis_B, t.tracker.boresight_B) + 1e-9,
                e.min_tracker_separation_rad);
  }
  // The fixed panel stays where it was.
  EXPECT_LT(norm(r.best_problem.devices[2].device.axis_B - Vec3{0, 0, -1}), 1e-12);
  // The validation evaluates the devices too.
  EXPECT_EQ(r.validation.devices.size(), 3u);
  EXPECT_GT(r.best.objective,
            PlacementProblem(problem, 1).objective(PlacementProblem(problem, 1).initial_x()));
}
