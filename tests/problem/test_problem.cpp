#include "stplace/problem/problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "stplace/core/error.hpp"
#include "stplace/problem/json_reader.hpp"
#include "stplace/problem/overrides.hpp"

using namespace stplace;
using nlohmann::json;

namespace {

// The example problem of docs/problem-files.md.
json example() {
  return json::parse(R"({
  "name": "SSO 500 km, LTAN 10:30, three trackers",
  "epoch": "2026-03-21T00:00:00Z",
  "preset": "default",
  "orbit": {"perigee_altitude_km": 500, "apogee_altitude_km": 500, "inclination_deg": "sso",
            "ltan_h": 10.5, "arg_perigee_deg": 0, "mean_anomaly_deg": 0},
  "models": {"sun": "almanac", "j2": true, "j2_mean_motion": true, "eclipse": "cylindrical",
             "sun_blinding_in_eclipse": false},
  "simulation": {"duration_s": 86400, "step_s": 10, "replications": 16, "seed": 1,
                 "epoch_spread_days": 0},
  "attitude": {"imaging": {"min_sun_elevation_deg": 10, "max_off_nadir_deg": 30,
                           "retarget_interval_s": 60},
               "sun_pointing": {"enabled": true, "panel_normal_body": [0, 0, -1],
                                "secondary_body": [1, 0, 0]}},
  "trackers": [
    {"name": "ST1", "az_deg": 90, "el_deg": 30, "fov_deg": 20, "sun_margin_deg": 50,
     "earth_margin_deg": 20,
     "region": {"outer": [[0, 0], [180, 0], [180, 80], [0, 80]],
                "holes": [[[80, 10], [100, 10], [100, 30], [80, 30]]]}},
    {"az_deg": -90, "el_deg": 30},
    {"boresight_body": [0, 0, -2], "sun_exclusion_deg": 30, "earth_exclusion_deg": 10}
  ],
  "constraints": {"min_separation_deg": 40},
  "objective": {"mean_t_rel": 1.0, "at_least_2": 1.0},
  "optimizer": {"algorithm": "LN_COBYLA", "max_evals": 2000, "starts": 8, "xtol_deg": 0.01, "seed": 1}
})");
}

// The message for loading `doc` after the assignments, or "" when it loads.
std::string error_after(std::initializer_list<const char*> assignments, json doc = example()) {
  try {
    for (const char* a : assignments) apply_override(doc, a);
    load_problem(doc);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Problem, ExampleLoadsWithItsValues) {
  const Problem p = load_problem(example());
  EXPECT_EQ(p.trackers.size(), 3u);
  EXPECT_EQ(p.trackers[1].tracker.name, "ST2");  // default names in file order
  EXPECT_EQ(p.trackers[2].tracker.name, "ST3");
  EXPECT_NEAR(p.trackers[0].tracker.sun_exclusion_rad / kDeg, 35, 1e-12);    // (20 + 50) / 2
  EXPECT_NEAR(p.trackers[0].tracker.earth_exclusion_rad / kDeg, 20, 1e-12);  // (20 + 20) / 2
  EXPECT_NEAR(p.trackers[2].tracker.sun_exclusion_rad / kDeg, 30, 1e-12);
  EXPECT_NEAR(p.trackers[2].tracker.boresight_B.z, -1, 1e-15);  // normalised
  EXPECT_TRUE(p.trackers[0].region.has_value());
  EXPECT_NEAR(p.flight.elements.inclination_rad / kDeg, 97.4018, 1e-4);
  EXPECT_NEAR(p.flight.elements.raan_rad / kDeg, 337.856,
              1e-3);  // docs/problem-files.md check example
  EXPECT_EQ(p.flight.steps(), 8640u);
  EXPECT_EQ(p.objective.size(), 2u);
}

TEST(Problem, DefaultsAndPresets) {
  const json minimal =
      json::parse(R"({"orbit": {"perigee_altitude_km": 600, "inclination_deg": 51.6},
                                       "trackers": [{"az_deg": 0, "el_deg": 45}]})");
  const Problem p = load_problem(minimal);
  EXPECT_EQ(p.flight.elements.eccentricity, 0.0);  // apogee defaults to the perigee
  EXPECT_EQ(p.flight.elements.raan_rad, 0.0);
  EXPECT_EQ(p.flight.replications, 16u);
  EXPECT_EQ(p.flight.seed, 1u);
  EXPECT_EQ(p.flight.sun_model, SunModel::almanac);
  EXPECT_TRUE(p.flight.j2.mean_motion);
  EXPECT_FALSE(p.flight.sun_blinding_in_eclipse);
  EXPECT_NEAR(p.flight.attitude.max_off_nadir_rad / kDeg, 30, 1e-12);
  ASSERT_EQ(p.objective.size(), 1u);
  EXPECT_EQ(p.objective[0].key(), "mean_t_rel");

  json paper = minimal;
  paper["preset"] = "paper";
  const Problem q = load_problem(paper);
  EXPECT_EQ(q.flight.sun_model, SunModel::paper);
  EXPECT_FALSE(q.flight.j2.mean_motion);
  EXPECT_TRUE(q.flight.j2.node);
  EXPECT_TRUE(q.flight.sun_blinding_in_eclipse);
  // Explicit keys override the preset.
  paper["models"] = {{"sun", "almanac"}, {"sun_blinding_in_eclipse", false}};
  const Problem r = load_problem(paper);
  EXPECT_EQ(r.flight.sun_model, SunModel::almanac);
  EXPECT_FALSE(r.flight.sun_blinding_in_eclipse);
  EXPECT_FALSE(r.flight.j2.mean_motion);
}

TEST(Problem, ResolvedFormLoadsBackToTheSameProblem) {
  const Problem p = load_problem(example());
  const json resolved = resolved_json(p);
  EXPECT_TRUE(resolved["orbit"]["inclination_deg"].is_number());
  EXPECT_FALSE(resolved["orbit"].contains("ltan_h"));
  const Problem q = load_problem(resolved);
  EXPECT_NEAR(q.flight.elements.raan_rad, p.flight.elements.raan_rad, 1e-12);
  EXPECT_NEAR(q.flight.elements.inclination_rad, p.flight.elements.inclination_rad, 1e-12);
  EXPECT_NEAR(q.flight.elements.semi_major_axis_m, p.flight.elements.semi_major_axis_m, 1e-6);
  for (std::size_t t = 0; t < 3; ++t) {
    EXPECT_NEAR(norm(q.trackers[t].tracker.boresight_B - p.trackers[t].tracker.boresight_B), 0,
                1e-12);
    EXPECT_NEAR(q.trackers[t].tracker.sun_exclusion_rad, p.trackers[t].tracker.sun_exclusion_rad,
                1e-12);
  }
}

// A --set value is held to the files' JSON depth: nested 60 000 deep it overflowed the
// stack (the JSON library recurses); at the limit it is read.
TEST(Problem, AnOverrideNestedTooDeeplyIsRefused) {
  json doc = example();
  const std::string deep = std::string(60000, '[') + std::string(60000, ']');
  try {
    apply_override(doc, "trackers.0.name=" + deep);
    ADD_FAILURE() << "a 60000-deep value was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key_path(), "--set trackers.0.name");
    EXPECT_NE(std::string(e.what()).find("nested deeper than 64 levels"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(apply_override(doc, "name=" + std::string(64, '[') + std::string(64, ']')));
  EXPECT_THROW(apply_override(doc, "name=" + std::string(65, '[') + std::string(65, ']')),
               InputError);
  EXPECT_NO_THROW(apply_override(doc, "name=" + std::string(65, '[') + std::string(65, ']'), 100));
}

TEST(Problem, OverridesFollowPathsAndIndices) {
  json doc = example();
  apply_override(doc, "trackers.0.az_deg=45");
  apply_override(doc, "simulation.step_s=1");
  apply_override(doc, "orbit.inclination_deg=sso");  // not JSON: taken as a string
  apply_override(doc, "models.sun=\"paper\"");
  EXPECT_EQ(doc["trackers"][0]["az_deg"], 45);
  EXPECT_EQ(doc["simulation"]["step_s"], 1);
  EXPECT_EQ(doc["orbit"]["inclination_deg"], "sso");
  EXPECT_EQ(doc["models"]["sun"], "paper");
  EXPECT_THROW(apply_override(doc, "trackers.7.az_deg=1"), InputError);
  EXPECT_THROW(apply_override(doc, "trackers.x=1"), InputError);
  EXPECT_THROW(apply_override(doc, "name.sub=1"), InputError);
  EXPECT_THROW(apply_override(doc, "novalue"), InputError);
  // null removes a key: back to its default.
  apply_override(doc, "orbit.ltan_h=null");
  EXPECT_FALSE(doc["orbit"].contains("ltan_h"));
}

// Every bad input: the message starts with the key path and says what was expected.
struct BadCase {
  std::vector<const char*> set;
  const char* message_start;
};

TEST(Problem, BadInputsNameTheirKeyPath) {
  const std::vector<BadCase> cases = {
      {{"orbit.perigee_altitude_km=-5"},
       "orbit.perigee_altitude_km: must be in [100, 1000000] km, got -5"},
      {{"orbit.perigee_altitude_km=\"500\""}, "orbit.perigee_altitude_km: expected a number"},
      {{"orbit.apogee_altitude_km=400"}, "orbit.apogee_altitude_km: must not be below the perigee"},
      {{"orbit.apogee_altitude_km=1500000"},
       "orbit.apogee_altitude_km: eccentricity must be at most 0.99"},
      {{"orbit.inclination_deg=200"}, "orbit.inclination_deg: must be in [0, 180] deg, got 200"},
      {{"orbit.inclination_deg=polar"},
       "orbit.inclination_deg: expected a number in [0, 180] deg or \"sso\""},
      {{"orbit.perigee_altitude_km=7000", "orbit.apogee_altitude_km=7000"},
       "orbit.inclination_deg: no inclination"},
      {{"orbit.raan_deg=10"}, "orbit.ltan_h: give either raan_deg or ltan_h, not both"},
      {{"orbit.ltan_h=25"}, "orbit.ltan_h: must be in [0, 24) h, got 25"},
      {{"orbit.inclination=97"}, "orbit.inclination: unknown key; did you mean inclination_deg?"},
      {{"trakers=[]"}, "trakers: unknown key; did you mean trackers?"},
      {{"models.j2=false"}, "models.j2_mean_motion: cannot be true while models.j2 is false"},
      {{"models.sun=\"de440\""},
       "models.sun: expected one of \"almanac\", \"paper\", got \"de440\""},
      {{"models.eclipse=\"conic\""},
       "models.eclipse: expected one of \"cylindrical\", \"conical\""},
      {{"trackers.0.moon_exclusion_deg=90"}, "trackers.0.moon_exclusion_deg: must be"},
      {{"trackers.0.moon_exclusion_deg=0"}, "trackers.0.moon_exclusion_deg: must be"},
      {{"trackers.0.moon_exclusion_deg=\"25\""},
       "trackers.0.moon_exclusion_deg: expected a number"},
      {{"trackers.0.moon_min_illumination=0.5"},
       "trackers.0.moon_min_illumination: needs moon_exclusion_deg"},
      {{"trackers.0.moon_exclusion_deg=20", "trackers.0.moon_min_illumination=1.5"},
       "trackers.0.moon_min_illumination: must be"},
      {{"trackers.0.earth_dark_exclusion_deg=90"}, "trackers.0.earth_dark_exclusion_deg: must be"},
      {{"trackers.0.earth_dark_exclusion_deg=-1"}, "trackers.0.earth_dark_exclusion_deg: must be"},
      {{"simulation.step_s=0"}, "simulation.step_s: must be in [0.001, 86400] s, got 0"},
      {{"simulation.step_s=100", "simulation.duration_s=50"},
       "simulation.duration_s: must be at least step_s"},
      {{"simulation.replications=0"}, "simulation.replications: must be in [1, 100000], got 0"},
      {{"simulation.replications=2.5"},
       "simulation.replications: expected a whole number, got 2.5"},
      {{"simulation.seed=-1"}, "simulation.seed: expected a whole number >= 0"},
      {{"simulation.duration_s=31557600", "simulation.step_s=0.1"},
       "simulation.duration_s: asks for"},
      {{"epoch=\"2026-02-30T00:00:00Z\""}, "epoch: day out of range"},
      {{"epoch=\"yesterday\""}, "epoch: "},
      {{"preset=\"fast\""}, "preset: expected one of \"default\", \"paper\""},
      {{"attitude.imaging.max_off_nadir_deg=90"},
       "attitude.imaging.max_off_nadir_deg: must be in [0, 90) deg, got 90"},
      {{"attitude.slew.max_rate_deg_s=2"},
       "attitude.slew.max_accel_deg_s2: missing: a slew needs both"},
      {{"attitude.slew.max_accel_deg_s2=0.5"},
       "attitude.slew.max_rate_deg_s: missing: a slew needs both"},
      {{"attitude.slew.max_rate_deg_s=0", "attitude.slew.max_accel_deg_s2=0.5"},
       "attitude.slew.max_rate_deg_s: must be above 0 deg/s"},
      {{"attitude.slew.max_rate_deg_s=2", "attitude.slew.max_accel_deg_s2=-1"},
       "attitude.slew.max_accel_deg_s2: must be above 0 deg/s^2"},
      {{"attitude.slew.max_rate=2"}, "attitude.slew.max_rate: unknown key"},
      {{"attitude.yaw_steering=1"}, "attitude.yaw_steering: expected true or false"},
      {{"attitude.yaw_steering=true", "attitude.aem_file=\"x.aem\""},
       "attitude.yaw_steering: not with aem_file"},
      {{"trackers.0.max_rate_deg_s=0"}, "trackers.0.max_rate_deg_s: must be above 0 deg/s"},
      {{"trackers.0.max_rate_deg_s=\"fast\""}, "trackers.0.max_rate_deg_s: expected a number"},
      {{"trackers.0.reacquisition_s=-1"}, "trackers.0.reacquisition_s: must be at least 0 s"},
      {{"trackers.0.noise_cross_arcsec=2"}, "trackers.0.noise_roll_arcsec: missing: a tracker's"},
      {{"trackers.0.noise_roll_arcsec=2"}, "trackers.0.noise_cross_arcsec: missing: a tracker's"},
      {{"trackers.0.noise_cross_arcsec=0", "trackers.0.noise_roll_arcsec=2"},
       "trackers.0.noise_cross_arcsec: must be above 0 arcsec"},
      {{"accuracy.requirement_arcsec=10"},
       "trackers.0.noise_cross_arcsec: missing: accuracy needs every tracker's noise"},
      {{"accuracy.sigma_multiple=3"}, "accuracy.requirement_arcsec: required key is missing"},
      {{"accuracy.requirement_arcsec=[1,2]"}, "accuracy.requirement_arcsec: expected a number"},
      {{"accuracy.requirement_arcsec=-1"}, "accuracy.requirement_arcsec: must be above 0 arcsec"},
      {{"accuracy.requirement_arcsec=[1,0,3]"},
       "accuracy.requirement_arcsec.1: must be above 0 arcsec"},
      {{"accuracy.requirement=3"}, "accuracy.requirement: unknown key"},
      {{"objective.accuracy_met=1"}, "objective.accuracy_met: needs an accuracy section"},
      {{"attitude.imaging.retarget_interval_s=-1"},
       "attitude.imaging.retarget_interval_s: must be at least 0 s"},
      {{"attitude.sun_pointing.panel_normal_body=[0,0,0]"},
       "attitude.sun_pointing.panel_normal_body: vector must be non-zero"},
      {{"attitude.sun_pointing.secondary_body=[0,0,3]"},
       "attitude.sun_pointing.secondary_body: must not be parallel"},
      {{"attitude.sun_pointing.secondary_body=[1,0]"},
       "attitude.sun_pointing.secondary_body: expected a vector [x, y, z]"},
      {{"trackers=[]"}, "trackers: expected a non-empty list"},
      {{"trackers.0.el_deg=95"}, "trackers.0.el_deg: must be in [-90, 90] deg, got 95"},
      {{"trackers.1.boresight_body=[1,0,0]"},
       "trackers.1.boresight_body: give either boresight_body or az_deg/el_deg"},
      {{"trackers.2.sun_exclusion_deg=90"},
       "trackers.2.sun_exclusion_deg: must be in (0, 90) deg, got 90"},
      {{"trackers.2.earth_exclusion_deg=-1"},
       "trackers.2.earth_exclusion_deg: must be in [0, 90) deg, got -1"},
      {{"trackers.0.sun_margin_deg=170"},
       "trackers.0: the Sun half-angle (fov_deg + sun_margin_deg)/2 must be in (0, 90) deg"},
      {{"trackers.0.fov_deg=-1"}, "trackers.0.fov_deg: must be in [0, 180) deg, got -1"},
      {{"trackers.2.sun_margin_deg=10"},
       "trackers.2.sun_exclusion_deg: give either sun_margin_deg or sun_exclusion_deg"},
      {{"trackers.1.name=\"ST1\""}, "trackers.1.name: duplicate tracker name \"ST1\""},
      {{"trackers.1.azimuth_deg=3"}, "trackers.1.azimuth_deg: unknown key"},
      {{"trackers.0.region.outer=[[0,0],[10,10],[10,0],[0,10]]"},
       "trackers.0.region.outer: polygon is not simple"},
      {{"trackers.0.region.outer=[[0,0],[10,0]]"},
       "trackers.0.region.outer: a polygon needs at least 3 vertices"},
      {{"trackers.0.region.holes.0=[[170,10],[190,10],[190,30]]"},
       "trackers.0.region.holes.0: hole must lie strictly inside"},
      {{"trackers.0.region.outer.1=[180]"},
       "trackers.0.region.outer.1: expected a vertex [az_deg, el_deg]"},
      {{"trackers.0.atmosphere_km=-3"}, "trackers.0.atmosphere_km: must be in [0, 1000] km"},
      {{"constraints.min_separation_deg=200"},
       "constraints.min_separation_deg: must be in [0, 180] deg"},
      {{"constraints.max_separation_deg=10"},
       "constraints.max_separation_deg: must not be below min_separation_deg"},
      {{"constraints.max_outage_s=60"},
       "constraints.max_outage_s: expected an object from the number of trackers m to its "
       "bound, such as {\"2\": 60}, got 60"},
      {{"constraints.max_outage_s={\"4\": 60}"},
       "constraints.max_outage_s.4: the key is m, the number of trackers, from 1 to 3"},
      {{"constraints.max_outage_s={\"02\": 60}"}, "constraints.max_outage_s.02: the key is m"},
      {{"constraints.max_outage_s={\"two\": 60}"}, "constraints.max_outage_s.two: the key is m"},
      {{"constraints.max_outage_s={\"2\": -1}"},
       "constraints.max_outage_s.2: must be at least 0 s, got -1"},
      {{"constraints.min_at_least={\"2\": 99}"}, "constraints.min_at_least.2: must be in [0, 1]"},
      {{"constraints.min_t_rel=\"0.9\""}, "constraints.min_t_rel: expected a number"},
      {{"constraints.min_accuracy_met=0.9"},
       "constraints.min_accuracy_met: needs an accuracy section"},
      {{"constraints.max_outage=60"},
       "constraints.max_outage: unknown key; did you mean max_outage_s?"},
      {{"objective.at_least_4=1"},
       "objective.at_least_4: m must be between 1 and the number of trackers (3)"},
      {{"objective.mean_trel=1"},
       "objective.mean_trel: unknown objective term; did you mean mean_t_rel?"},
      {{"objective={}"}, "objective: expected an object of weights"},
      {{"objective.min_t_rel=\"high\""}, "objective.min_t_rel: expected a number"},
      {{"optimizer.algorithm=\"LN_COBYLLA\""},
       "optimizer.algorithm: \"LN_COBYLLA\" not an NLopt algorithm name"},
      {{"optimizer.algorithm=\"LD_MMA\""}, "optimizer.algorithm: \"LD_MMA\" needs gradients"},
      {{"optimizer.local_algorithm=\"GN_ISRES\""},
       "optimizer.local_algorithm: must be a local derivative-free algorithm"},
      {{"optimizer.max_evals=0"}, "optimizer.max_evals: must be in [1, 100000000]"},
      {{"constants.earth_radius_km=-1"}, "constants.earth_radius_km: must be in (1000, 100000) km"},
      {{"orbit=null"}, "orbit: required key is missing"},  // null removes the key
      {{"orbit=[]"}, "orbit: expected an object"},
  };
  for (const BadCase& c : cases) {
    json doc = example();
    std::string message;
    try {
      for (const char* a : c.set) apply_override(doc, a);
      load_problem(doc);
    } catch (const InputError& e) {
      message = e.what();
    }
    EXPECT_EQ(message.rfind(c.message_start, 0), 0u)
        << "after --set " << c.set[0] << "\n  got:      " << message
        << "\n  expected: " << c.message_start << "...";
  }
}

TEST(Problem, MissingRequiredKeys) {
  EXPECT_EQ(error_after({}, json::parse(R"({"trackers": [{"az_deg": 0, "el_deg": 0}]})")),
            "orbit: required key is missing");
  EXPECT_EQ(
      error_after({},
                  json::parse(R"({"orbit": {"perigee_altitude_km": 500, "inclination_deg": 98}})")),
      "trackers: required key is missing");
  EXPECT_EQ(error_after({}, json::parse(R"({"orbit": {"inclination_deg": 98}, "trackers": []})")),
            "orbit.perigee_altitude_km: required key is missing");
  EXPECT_EQ(
      error_after({}, json::parse(R"({"orbit": {"perigee_altitude_km": 500, "inclination_deg": 98},
                                          "trackers": [{"az_deg": 10}]})")),
      "trackers.0.el_deg: required key is missing");
  EXPECT_EQ(error_after({}, json::parse("[1, 2]")),
            "(file): expected an object {...}, got a list [1,2]");
}

TEST(Problem, JsonTextLimits) {
  EXPECT_THROW(parse_json_text("{\"a\": ", "f.json"), InputError);
  std::string deep(100, '[');
  EXPECT_THROW(parse_json_text(deep, "f.json"), InputError);
  try {
    parse_json_text("{\"a\": 1,}", "f.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f.json: not valid JSON"), std::string::npos);
  }
}

// A key given twice: JSON keeps the second without a word, so a second inclination_deg
// further down silently won. Refused with its key path and both lines; the same key in
// two different objects, or inside a string, is not a duplicate.
TEST(Problem, AKeyGivenTwiceIsRefusedWithBothLines) {
  const std::string text =
      "{\n  \"orbit\": {\n    \"inclination_deg\": 97.4,\n    \"ltan_h\": 10.5,\n"
      "    \"inclination_deg\": \"sso\"\n  }\n}\n";
  try {
    parse_json_text(text, "f.json");
    FAIL() << "a duplicate key passed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key_path(), "orbit.inclination_deg");
    EXPECT_NE(std::string(e.what()).find("f.json: the key \"inclination_deg\" is given twice, at "
                                         "line 3 and at line 5"),
              std::string::npos)
        << e.what();
  }
  try {
    parse_json_text("{\"trackers\": [{\"name\": \"A\"}, {\"name\": \"B\", \"name\": \"C\"}]}",
                    "g.json");
    FAIL() << "a duplicate key in a list's object passed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key_path(), "trackers.1.name");
  }
  EXPECT_NO_THROW(parse_json_text(
      "{\"a\": {\"x\": 1}, \"b\": {\"x\": 2}, \"c\": \"\\\"a\\\": 1, \\\"a\\\": 2\"}", "h.json"));
}

// An epoch without a time zone (as CCSDS files write them) is read as UTC, with a note;
// another zone is still refused.
TEST(Problem, AnEpochWithoutAZoneIsUtcWithANote) {
  json doc = example();
  doc["epoch"] = "2026-03-21T00:00:00";
  const Problem p = load_problem(doc);
  EXPECT_EQ(p.flight.epoch.days_since_j2000, load_problem(example()).flight.epoch.days_since_j2000);
  ASSERT_FALSE(p.notes.empty());
  EXPECT_NE(p.notes.back().find("has no time zone: read as UTC"), std::string::npos);
  doc["epoch"] = "2026-03-21T00:00:00+01:00";
  EXPECT_NE(error_after({}, doc).find("the time zone must be Z"), std::string::npos);
}

TEST(Problem, InvalidUtf8ThroughSetIsAnInputError) {
  // Found by fuzz_set (fuzz/corpus/set/regression-invalid-utf8): a --set value with
  // invalid UTF-8 once escaped the loader as a JSON library exception.
  json doc = example();
  EXPECT_THROW(apply_override(doc, "name=ab\xb7"), InputError);
  EXPECT_THROW(apply_override(doc, "orbit.inclination_deg=sso\xb7"), InputError);
}

// The nesting guard once counted brackets inside strings, so "]]]]" in a string let
// deeper nesting through than --max-json-depth allows.
TEST(Problem, JsonNestingGuardIgnoresBracketsInsideStrings) {
  InputLimits limits;
  limits.max_nesting = 8;
  const std::string deep = "{\"a\":\"" + std::string(20, ']') + "\",\"b\":" + std::string(10, '[') +
                           std::string(10, ']') + "}";
  try {
    parse_json_text(deep, "f.json", limits);
    FAIL() << "nesting of 11 passed a limit of 8";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nested deeper than 8 levels at line 1, column 40"),
              std::string::npos)
        << e.what();
  }
  // Brackets and escaped quotes inside a string are not nesting.
  EXPECT_NO_THROW(parse_json_text("{\"a\":\"[[[[[[[[[[\\\"[[[[[\"}", "f.json", limits));
}

TEST(Problem, AnOverflowingNumberIsReportedWithItsLineAndColumn) {
  try {
    parse_json_text("{\n  \"name\": \"1e999\",\n  \"x\": 1e999\n}", "f.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the number 1e999 at line 3, column 8"), std::string::npos)
        << e.what();
  }
}

TEST(Problem, BytesThatAreNotUtf8AreEscapedInMessages) {
  try {
    parse_json_text("{\"name\": \"ab\xff\x01\"}", "f.json");
    FAIL();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\xff'), std::string::npos) << message;
    EXPECT_NE(message.find("\\xff"), std::string::npos) << message;
  }
  EXPECT_EQ(printable("caf\xc3\xa9 \x01 \xc0\xaf \xed\xa0\x80"),
            "caf\xc3\xa9 \\x01 \\xc0\\xaf \\xed\\xa0\\x80");  // UTF-8 kept; overlong, surrogate not
}

// models.eclipse was validated, then dropped: it now reaches the flight, both models.
TEST(Problem, TheEclipseModelReachesTheFlight) {
  json doc = example();
  doc["models"]["eclipse"] = "cylindrical";
  Problem p = load_problem(doc);
  EXPECT_EQ(p.flight.eclipse, EclipseModel::cylindrical);
  EXPECT_EQ(resolved_json(p)["models"]["eclipse"], "cylindrical");
  doc["models"]["eclipse"] = "conical";
  p = load_problem(doc);
  EXPECT_EQ(p.flight.eclipse, EclipseModel::conical);
  EXPECT_EQ(resolved_json(p)["models"]["eclipse"], "conical");
  doc["models"]["eclipse"] = "cone";
  try {
    load_problem(doc);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key_path(), "models.eclipse");
  }
}

// The trackers' rate limit and re-acquisition (docs/model.md 14) reach the trackers; a rate
// limit puts the body rate in the history; the resolved form keeps both.
TEST(Problem, RateLimitAndReacquisitionReachTheTrackers) {
  json doc = example();
  EXPECT_FALSE(load_problem(doc).flight.body_rate);
  doc["trackers"][0]["reacquisition_s"] = 6;
  Problem p = load_problem(doc);
  EXPECT_FALSE(p.flight.body_rate);  // re-acquisition alone needs no rates
  EXPECT_DOUBLE_EQ(p.trackers[0].tracker.reacquisition_s, 6.0);
  doc["trackers"][0]["max_rate_deg_s"] = 1.5;
  p = load_problem(doc);
  EXPECT_TRUE(p.flight.body_rate);
  EXPECT_DOUBLE_EQ(*p.trackers[0].tracker.max_rate_rad_s, 1.5 * kDeg);
  const json resolved = resolved_json(p);
  EXPECT_DOUBLE_EQ(resolved["trackers"][0]["max_rate_deg_s"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(resolved["trackers"][0]["reacquisition_s"].get<double>(), 6.0);
}

// The noise and the accuracy requirement (docs/model.md 15) reach the trackers and the flight in
// rad; the objective accepts accuracy_met; the resolved form keeps them all.
TEST(Problem, AccuracyKeysReachTheTrackersAndTheFlight) {
  json doc = example();
  EXPECT_FALSE(load_problem(doc).flight.accuracy.has_value());
  for (auto& t : doc["trackers"]) {
    t["noise_cross_arcsec"] = 1.4;
    t["noise_roll_arcsec"] = 13;
  }
  doc["accuracy"] = {{"requirement_arcsec", {5, 5, 20}}, {"sigma_multiple", 2}};
  doc["objective"] = {{"accuracy_met", 1}, {"mean_t_rel", 0.1}};
  const Problem p = load_problem(doc);
  ASSERT_TRUE(p.trackers[0].tracker.noise.has_value());
  EXPECT_DOUBLE_EQ(p.trackers[0].tracker.noise->cross_rad, 1.4 * kArcsec);
  EXPECT_DOUBLE_EQ(p.trackers[0].tracker.noise->roll_rad, 13 * kArcsec);
  ASSERT_TRUE(p.flight.accuracy.has_value());
  EXPECT_FALSE(p.flight.accuracy->worst_rad.has_value());
  EXPECT_DOUBLE_EQ(p.flight.accuracy->per_axis_rad->z, 20 * kArcsec);
  EXPECT_DOUBLE_EQ(p.flight.accuracy->sigma_multiple, 2.0);
  EXPECT_EQ(p.objective[0].kind, ObjectiveTerm::Kind::accuracy_met);
  const json resolved = resolved_json(p);
  EXPECT_DOUBLE_EQ(resolved["accuracy"]["requirement_arcsec"][2].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(resolved["trackers"][1]["noise_roll_arcsec"].get<double>(), 13.0);
  EXPECT_EQ(load_problem(resolved).flight.accuracy->per_axis_rad->x,
            p.flight.accuracy->per_axis_rad->x);
}

// attitude.slew (docs/model.md 14) reaches the flight in rad, and the resolved form keeps it.
TEST(Problem, SlewLimitsReachTheFlight) {
  json doc = example();
  EXPECT_FALSE(load_problem(doc).flight.attitude.slew.has_value());
  doc["attitude"]["slew"] = {{"max_rate_deg_s", 2.5}, {"max_accel_deg_s2", 0.5}};
  const Problem p = load_problem(doc);
  ASSERT_TRUE(p.flight.attitude.slew.has_value());
  EXPECT_DOUBLE_EQ(p.flight.attitude.slew->max_rate_rad_s, 2.5 * kDeg);
  EXPECT_DOUBLE_EQ(p.flight.attitude.slew->max_accel_rad_s2, 0.5 * kDeg);
  const json resolved = resolved_json(p);
  EXPECT_DOUBLE_EQ(resolved["attitude"]["slew"]["max_rate_deg_s"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(load_problem(resolved).flight.attitude.slew->max_accel_rad_s2, 0.5 * kDeg);
}

// The datasheet keys (docs/model.md 11, 12) reach the trackers and the flight: the history
// carries the Moon when a tracker tests it, down to the least illumination any of them
// minds; the resolved form keeps them.
TEST(Problem, DatasheetExclusionsReachTheTrackersAndTheFlight) {
  json doc = example();
  EXPECT_FALSE(load_problem(doc).flight.moon.enabled);
  doc["trackers"][0]["moon_exclusion_deg"] = 25;
  doc["trackers"][0]["moon_min_illumination"] = 0.3;
  doc["trackers"][0]["earth_dark_exclusion_deg"] = 5;
  Problem p = load_problem(doc);
  const Tracker& t = p.trackers[0].tracker;
  EXPECT_DOUBLE_EQ(*t.moon_exclusion_rad, 25 * kDeg);
  EXPECT_DOUBLE_EQ(t.moon_min_illumination, 0.3);
  EXPECT_DOUBLE_EQ(t.dark_exclusion_rad(), 5 * kDeg);
  EXPECT_TRUE(p.flight.moon.enabled);
  EXPECT_DOUBLE_EQ(p.flight.moon.min_illumination, 0.3);
  const json first = doc["trackers"][0];  // a copy: push_back may move the array
  doc["trackers"].push_back(first);
  doc["trackers"].back()["name"] = "other";
  doc["trackers"].back()["moon_min_illumination"] = 0.1;
  p = load_problem(doc);
  EXPECT_DOUBLE_EQ(p.flight.moon.min_illumination, 0.1);
  const json r = resolved_json(p);
  EXPECT_EQ(r["trackers"][0]["moon_exclusion_deg"], 25.0);
  EXPECT_EQ(r["trackers"][0]["earth_dark_exclusion_deg"], 5.0);
  EXPECT_EQ(load_problem(r).flight.moon.min_illumination, 0.1);  // the resolved form reloads
  EXPECT_FALSE(r["trackers"][0].contains("bogus"));
  EXPECT_FALSE(load_problem(example()).trackers[0].tracker.earth_dark_exclusion_rad.has_value());
}

// Inputs that are valid but almost surely not meant (issue 19): each warned about once,
// starting with its key path; the example itself draws none.
TEST(Problem, WarningsForInputsAlmostSurelyNotMeant) {
  EXPECT_TRUE(load_problem(example()).warnings.empty());
  const std::vector<std::pair<std::vector<const char*>, std::string>> cases = {
      {{"simulation.step_s=600"}, "simulation.step_s: 600 s is more than 1/20 of the orbit"},
      {{"simulation.duration_s=3000"}, "simulation.duration_s: 3000 s is shorter than one orbit"},
      {{"orbit.inclination_deg=1.7"}, "orbit.inclination_deg: 1.7 deg looks like radians"},
      {{"trackers.2.sun_exclusion_deg=0.5"},
       "trackers.2.sun_exclusion_deg: 0.5 deg looks like radians"},
      {{"trackers.0.fixed=true", "trackers.0.az_deg=-90"},
       "trackers.0.fixed: the tracker is fixed 90 deg outside its own region"},
      {{"objective.longest_outage_2=50"},
       "objective.longest_outage_2: a positive weight rewards longer outages"},
      {{"objective.at_least_2=-1"}, "objective.at_least_2: a negative weight rewards less"},
      {{"trackers.0.region.outer=[[170,0],[-170,0],[-170,20],[170,20]]", "trackers.0.az_deg=0",
        "trackers.0.el_deg=10", "trackers.0.region.holes=[]"},
       "trackers.0.region: an edge from az 170 to az -170 deg spans 340 deg"},
  };
  for (const auto& [assignments, expected] : cases) {
    json doc = example();
    for (const char* a : assignments) apply_override(doc, a);
    const Problem p = load_problem(doc);
    ASSERT_EQ(p.warnings.size(), 1u) << expected;
    EXPECT_EQ(p.warnings[0].rfind(expected, 0), 0u) << p.warnings[0];
  }
}

// A closed ring (last vertex = first, the GeoJSON convention) is the same region, and
// orbit.ltdn_h is the ascending node's local time 12 h away.
TEST(Problem, ClosedRingsAndTheDescendingNode) {
  json open = example(), closed = example();
  closed["trackers"][0]["region"]["outer"] = json::parse("[[0,0],[180,0],[180,80],[0,80],[0,0]]");
  const Problem a = load_problem(open), b = load_problem(closed);
  EXPECT_EQ(a.trackers[0].region->polygons()[0].outer.size(),
            b.trackers[0].region->polygons()[0].outer.size());
  EXPECT_DOUBLE_EQ(a.trackers[0].region->area_deg2(), b.trackers[0].region->area_deg2());
  json dn = example();
  dn["orbit"].erase("ltan_h");
  dn["orbit"]["ltdn_h"] = 22.5;
  const Problem c = load_problem(dn);
  EXPECT_DOUBLE_EQ(*c.ltan_h, 10.5);
  EXPECT_DOUBLE_EQ(c.flight.elements.raan_rad, a.flight.elements.raan_rad);
  EXPECT_NE(error_after({"orbit.ltdn_h=22.5"}).find("give either ltan_h or ltdn_h"),
            std::string::npos)
      << error_after({"orbit.ltdn_h=22.5"});
}

TEST(Problem, RequirementsAreReadAndResolved) {
  json doc = example();
  apply_override(doc, "constraints.max_outage_s={\"2\": 60, \"1\": 0}");
  apply_override(doc, "constraints.min_t_rel=0.85");
  apply_override(doc, "constraints.min_at_least={\"3\": 0.5}");
  const Problem p = load_problem(doc);
  ASSERT_EQ(p.requirements.size(), 4u);
  // Outages first (by m, the object's key order), then T_rel, then A_m.
  EXPECT_EQ(p.requirements[0].key(), "constraints.max_outage_s.1");
  EXPECT_EQ(p.requirements[0].bound, 0.0);
  EXPECT_EQ(p.requirements[1].key(), "constraints.max_outage_s.2");
  EXPECT_EQ(p.requirements[1].bound, 60.0);
  EXPECT_TRUE(p.requirements[1].at_most());
  EXPECT_EQ(p.requirements[2].key(), "constraints.min_t_rel");
  EXPECT_FALSE(p.requirements[2].at_most());
  EXPECT_EQ(p.requirements[3].key(), "constraints.min_at_least.3");
  EXPECT_EQ(p.requirements[3].bound, 0.5);
  // The resolved form keeps them and loads back to the same requirements.
  const Problem again = load_problem(resolved_json(p));
  ASSERT_EQ(again.requirements.size(), p.requirements.size());
  for (std::size_t i = 0; i < p.requirements.size(); ++i) {
    EXPECT_EQ(again.requirements[i].key(), p.requirements[i].key());
    EXPECT_EQ(again.requirements[i].bound, p.requirements[i].bound);
  }
}

// A tracker to be placed needs no boresight (issue 19): it starts deepest inside its
// region, or at the zenith without one, and the loader says where; a fixed one does.
TEST(Problem, AFreeTrackerWithoutABoresightStartsInsideItsRegion) {
  json doc = example();
  doc["trackers"][0].erase("az_deg");
  doc["trackers"][0].erase("el_deg");
  doc["trackers"][0]["region"] = {{"outer", {{-170, 0}, {-10, 0}, {-10, 75}, {-170, 75}}}};
  doc["trackers"][1].erase("az_deg");
  doc["trackers"][1].erase("el_deg");
  // Alone, the free head starts at its region's deepest point.
  json alone = doc;
  alone["trackers"] = json::array({doc["trackers"][0]});
  alone["objective"] = {{"mean_t_rel", 1.0}};
  const Problem one = load_problem(alone);
  double az, el;
  az_el_from_boresight(one.trackers[0].tracker.boresight_B, az, el);
  EXPECT_NEAR(az / kDeg, -90, 1e-3);
  EXPECT_NEAR(el / kDeg, 37.5, 1e-3);
  EXPECT_EQ(one.notes[0].rfind("trackers.0: no boresight given: it starts at az -90.00, el 37.50 "
                               "deg, the point deepest inside its region",
                               0),
            0u)
      << one.notes[0];
  // Beside a given head closer than the separations allow (min 40 deg, so 50 sought), it
  // starts inside its region at least 50 deg from it, and says so.
  const Problem p = load_problem(doc);
  EXPECT_TRUE(p.trackers[0].boresight_defaulted);
  az_el_from_boresight(p.trackers[0].tracker.boresight_B, az, el);
  EXPECT_TRUE(p.trackers[0].region->contains(az / kDeg, el / kDeg));
  EXPECT_GE(angle_between(p.trackers[0].tracker.boresight_B, p.trackers[2].tracker.boresight_B),
            50 * kDeg - 1e-9);
  EXPECT_NEAR(p.trackers[1].tracker.boresight_B.z, -1.0, 1e-15);  // the zenith, -z_B
  EXPECT_FALSE(p.trackers[2].boresight_defaulted);
  ASSERT_EQ(p.notes.size(), 2u);
  EXPECT_NE(p.notes[0].find("from the heads before it (spread, not stacked on one point)"),
            std::string::npos)
      << p.notes[0];
  EXPECT_NE(p.notes[1].find("the zenith"), std::string::npos) << p.notes[1];
  EXPECT_TRUE(p.warnings.empty());
  doc["trackers"][1]["fixed"] = true;
  EXPECT_EQ(error_after({}, doc),
            "trackers.1: the boresight is missing: a fixed tracker needs az_deg and el_deg, or "
            "boresight_body");
}

// Three free heads of one region started stacked on its deepest point (the same az/el),
// separations violated before the search began: now spread, each pair as far apart as
// the region allows up to the separation sought.
TEST(Problem, FreeHeadsOfOneRegionStartSpreadNotStacked) {
  json doc = example();
  for (int t = 0; t < 3; ++t) {
    doc["trackers"][t].erase("az_deg");
    doc["trackers"][t].erase("el_deg");
    doc["trackers"][t].erase("boresight_body");
    doc["trackers"][t]["region"] = {{"outer", {{-170, 0}, {-10, 0}, {-10, 75}, {-170, 75}}}};
  }
  const Problem p = load_problem(doc);
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      EXPECT_GE(angle_between(p.trackers[i].tracker.boresight_B, p.trackers[j].tracker.boresight_B),
                40 * kDeg)
          << i << " " << j;
  for (const GeometryCheck& c : geometry_checks(p)) EXPECT_GE(c.margin_deg, 0) << c.what;
}

// Numbers through unit conversions come back as the user wrote them (issue 19), and
// numbers that need every digit are left alone.
TEST(Problem, ResolvedNumbersCarryNoConversionNoise) {
  EXPECT_EQ(tidy_number(29.999999999999996), 30.0);  // 30 deg -> rad -> boresight -> deg
  EXPECT_EQ(tidy_number(0.1 + 0.2), 0.3);
  EXPECT_EQ(tidy_number(-49.99999999999999), -50.0);
  EXPECT_EQ(tidy_number(337.85560661117245), 337.85560661117245);
  EXPECT_EQ(tidy_number(1.0 / 3.0), 1.0 / 3.0);
  EXPECT_EQ(tidy_number(7.292115e-05), 7.292115e-05);
  EXPECT_EQ(tidy_number(0.0), 0.0);
  const json r = resolved_json(load_problem(example()));
  EXPECT_EQ(r["trackers"][0]["el_deg"].get<double>(), 30.0);
  EXPECT_EQ(r["trackers"][1]["az_deg"].get<double>(), -90.0);
}

// The structure's keys (docs/model.md 16): a mesh path relative to the problem file's
// folder, its unit, each tracker's aperture and clearance cone; bad meshes and
// apertures are errors with their key path.
TEST(Problem, SpacecraftMeshKeys) {
  const std::string dir = ::testing::TempDir();
  {  // a 2 m cube in millimetres, centred on the origin
    std::ofstream out(dir + "stplace_problem_cube.off");
    out << "OFF\n8 6 0\n";
    for (int i = 0; i < 8; ++i)
      out << (i & 1 ? 1000 : -1000) << " " << (i & 2 ? 1000 : -1000) << " "
          << (i & 4 ? 1000 : -1000) << "\n";
    out << "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
  }
  json doc = example();
  doc["spacecraft"] = {{"mesh", "stplace_problem_cube.off"}, {"mesh_unit", "mm"}};
  doc["trackers"][0]["position_m"] = {0, -1.05, 0};  // 5 cm off the -y face
  doc["trackers"][0]["structure_clearance_deg"] = 12;
  doc["trackers"][1]["position_m"] = {0, 1.05, 0};
  doc["trackers"][2]["position_m"] = {0, 0, -1.05};
  const Problem p = load_problem(doc, {}, dir);
  ASSERT_TRUE(p.spacecraft);
  EXPECT_EQ(p.spacecraft->structure->triangle_count(), 12u);
  EXPECT_EQ(p.trackers[0].clearance_rad, 12 * kDeg);
  EXPECT_NEAR(p.trackers[1].clearance_rad / kDeg, 10, 1e-12);  // fov 20 / 2
  // ST1 at az 90 el 30 from the -y face looks into the cube's direction: +y is the body,
  // so it is obstructed; its margin is the distance minus 12 deg.
  const std::optional<double> m1 =
      p.trackers[0].structure_margin_rad(p.trackers[0].tracker.boresight_B);
  ASSERT_TRUE(m1);
  EXPECT_LT(*m1, 0);
  EXPECT_TRUE(p.tracker_list()[0].obstructed);
  // Looking straight out of its face (-y): 90 deg from the face plane, less the face's
  // depression seen from 5 cm, atan(0.05 / hypot(1, 1)) off the far corners.
  EXPECT_NEAR(*p.trackers[0].structure_margin_rad({0, -1, 0}) / kDeg,
              90 + std::atan(0.05 / std::hypot(1.0, 1.0)) / kDeg - 12, 1e-9);
  const json r = resolved_json(p);
  EXPECT_EQ(r["spacecraft"]["mesh_unit"], "mm");
  EXPECT_EQ(load_problem(r).trackers[0].clearance_rad, p.trackers[0].clearance_rad);

  auto error = [&](json d) {
    try {
      load_problem(d, {}, dir);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  json d = doc;
  d["trackers"][2].erase("position_m");
  EXPECT_EQ(error(d).rfind("trackers.2.position_m: needed with spacecraft.mesh", 0), 0u)
      << error(d);
  d = doc;
  d["trackers"][2]["position_m"] = {0.1, 0.2, 0.3};
  EXPECT_EQ(error(d).rfind("trackers.2.position_m: the aperture [0.1, 0.2, 0.3] m lies inside", 0),
            0u)
      << error(d);
  d = doc;
  d["spacecraft"]["mesh"] = "no_such.off";
  EXPECT_NE(error(d).find("spacecraft.mesh: "), std::string::npos);
  EXPECT_NE(error(d).find("no_such.off: no such file"), std::string::npos) << error(d);
  d = doc;
  d["spacecraft"]["mesh_unit"] = "km";
  EXPECT_EQ(error(d).rfind("spacecraft.mesh_unit: expected one of", 0), 0u) << error(d);
  d = doc;
  d["trackers"][0]["structure_clearance_deg"] = 0;
  EXPECT_EQ(error(d).rfind("trackers.0.structure_clearance_deg: must be in (0, 90] deg", 0), 0u)
      << error(d);
  // An aperture without a mesh has no effect, and says so.
  json plain = example();
  plain["trackers"][0]["position_m"] = {0, -1.05, 0};
  const Problem q = load_problem(plain);
  ASSERT_EQ(q.warnings.size(), 1u);
  EXPECT_EQ(q.warnings[0], "trackers.0.position_m: has no effect without spacecraft.mesh");
  EXPECT_FALSE(q.tracker_list()[0].obstructed);
}
