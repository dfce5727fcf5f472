// CCSDS OEM and AEM (ccsds.hpp): hand-written messages read into the model's frame and
// time, malformed ones refused with their line, and the round trips through a flight:
// stplace's own orbit and attitude written out and read back give the same T_rel.
#include "stplace/problem/ccsds.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "source_path.hpp"
#include "stplace/app/commands.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/output/report.hpp"
#include "stplace/problem/files.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {
namespace {

const Epoch kEpoch = parse_epoch("2026-03-21T00:00:00Z");

std::string oem(const std::string& meta_extra, const std::string& data,
                const std::string& frame = "EME2000", const std::string& system = "UTC") {
  return "CCSDS_OEM_VERS = 2.0\nCREATION_DATE = 2026-12-17T00:00:00\nORIGINATOR = test\n\n"
         "META_START\nOBJECT_NAME = SAT\nOBJECT_ID = 2026-001A\nCENTER_NAME = EARTH\n"
         "REF_FRAME = " +
         frame + "\nTIME_SYSTEM = " + system +
         "\n"
         "START_TIME = 2026-03-21T00:00:00\nSTOP_TIME = 2026-03-21T00:03:00\n" +
         meta_extra + "META_STOP\nCOMMENT a comment line is skipped\n" + data;
}

// A circular two-body orbit of radius 7000 km (n = sqrt(mu / r^3)), a record a minute.
const std::string kData =
    "2026-03-21T00:00:00.000 7000.000 0.000 0.0 0.000000 7.546053 0.0\n"
    "2026-03-21T00:01:00.000 6985.363 452.448 0.0 -0.487742 7.530274 0.0\n"
    "2026-03-21T00:02:00.000 6941.512 903.003 0.0 -0.973444 7.483003 0.0\n"
    "2026-03-21T00:03:00.000 6868.631 1349.782 0.0 -1.455075 7.404436 0.0\n";

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key_path(), "orbit.oem_file");
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(Oem, RecordsRotatedIntoTheModelsFrame) {
  const OemContents c = parse_oem(
      oem("INTERPOLATION = LAGRANGE\nINTERPOLATION_DEGREE = 3\n", kData), "t.oem", kEpoch);
  EXPECT_EQ(c.records, 4u);
  EXPECT_EQ(c.object_name, "SAT");
  EXPECT_TRUE(c.notes.empty());
  // At a record: the record, in km -> m, rotated EME2000 -> mean of date.
  const StateVector s = c.ephemeris->state_I(60.0);
  const Vec3 expected =
      apply(eme2000_to_I(kEpoch.days_since_j2000 + 60.0 / 86400), {6985.363e3, 452.448e3, 0});
  EXPECT_LT(norm(s.r_m - expected), 1e-6);
  // The precession since J2000 is visible: 26 years, about 0.36 deg of longitude.
  EXPECT_GT(norm(s.r_m - Vec3{6985.363e3, 452.448e3, 0}), 30e3);
  EXPECT_TRUE(c.ephemeris->covers(0, 180));
  EXPECT_FALSE(c.ephemeris->covers(0, 181));
}

TEST(Oem, TimeSystemsAndDayOfYear) {
  // 00:01:09.184 TT is 00:00:00 UTC in 2026 (TT - UTC = 32.184 + 37 s).
  const std::string tt =
      "2026-080T00:01:09.184 7000.000 0.000 0.0 0.000000 7.546053 0.0\n"
      "2026-080T00:02:09.184 6985.363 452.448 0.0 -0.487742 7.530274 0.0\n";
  const OemContents c =
      parse_oem(oem("INTERPOLATION = LINEAR\n", tt, "GCRF", "TT"), "t.oem", kEpoch);
  EXPECT_NEAR(c.ephemeris->start_s(), 0.0, 1e-6);
  EXPECT_NEAR(c.ephemeris->stop_s(), 60.0, 1e-6);
  const OemContents g = parse_oem(oem("", kData, "EME2000", "GPS"), "t.oem", kEpoch);
  EXPECT_NEAR(g.ephemeris->start_s(), -18.0, 1e-6);  // GPS = UTC + 18 s in 2026
  ASSERT_EQ(g.notes.size(), 1u);                     // no INTERPOLATION: Hermite, said
  EXPECT_NE(g.notes[0].find("Hermite"), std::string::npos);
}

TEST(Oem, MalformedFilesAreRefusedWithTheirLine) {
  const auto with = [](const std::string& text) {
    return message_of([&] { parse_oem(text, "bad.oem", kEpoch); });
  };
  EXPECT_NE(with(oem("", "2026-03-21T00:00:00 7000 0 0 0 7.5\n"))
                .find("bad.oem line 15: expected an epoch and 6 numbers"),
            std::string::npos)
      << with(oem("", "2026-03-21T00:00:00 7000 0 0 0 7.5\n"));
  EXPECT_NE(with(oem("", "2026-03-21T00:00:00 7000 0 zero 0 7.5 0\n"))
                .find("line 15: expected a number for Z"),
            std::string::npos);
  EXPECT_NE(with(oem("", "21/03/2026 7000 0 0 0 7.5 0\n")).find("expected an epoch like"),
            std::string::npos);
  EXPECT_NE(with(oem("", kData, "ITRF")).find("REF_FRAME = ITRF: expected EME2000, GCRF or ICRF"),
            std::string::npos);
  std::string moon = oem("", kData);
  moon.replace(moon.find("CENTER_NAME = EARTH"), 19, "CENTER_NAME = MOON");
  EXPECT_NE(with(moon).find("line 8: CENTER_NAME = MOON"), std::string::npos) << with(moon);
  EXPECT_NE(with(oem("", kData, "EME2000", "UT1")).find("TIME_SYSTEM = UT1"), std::string::npos);
  const std::string backwards =
      "2026-03-21T00:01:00 7000 0 0 0 7.5 0\n2026-03-21T00:00:00 7000 0 0 0 7.5 0\n";
  EXPECT_NE(with(oem("", backwards)).find("line 16: epochs must increase"), std::string::npos);
  EXPECT_NE(with(oem("INTERPOLATION = LAGRANGE\nINTERPOLATION_DEGREE = 7\n", kData))
                .find("has 4 records; its interpolation needs at least 8"),
            std::string::npos);
  EXPECT_NE(with(oem("INTERPOLATION = SPLINE\n", kData)).find("INTERPOLATION = SPLINE"),
            std::string::npos);
  EXPECT_NE(
      with(oem("",
               "2026-03-21T00:00:00 7000000 0 0 0 7500 0\n2026-03-21T00:01:00 7.0 0 0 0 7.5 0\n"))
          .find(
              "line 15: the position is 7000000.000000 km from the Earth's centre, beyond 2e6 km"),
      std::string::npos);
  EXPECT_NE(with(oem("", "2026-03-21T00:00:00 7.0 0 0 0 7.5 0\n")).find("inside the Earth"),
            std::string::npos);
  EXPECT_NE(with("META_START\n").find("line 1: expected the first line to be CCSDS_OEM_VERS"),
            std::string::npos);
  EXPECT_NE(with("CCSDS_OEM_VERS = 2.0\nMETA_START\nCENTER_NAME = EARTH\n")
                .find("META_START without META_STOP"),
            std::string::npos);
  EXPECT_NE(message_of([] { read_oem("/nonexistent/x.oem", kEpoch, 1 << 20); }).find("x.oem"),
            std::string::npos);
}

// kData with its line k (0-based) replaced.
std::string data_with(std::size_t k, const std::string& line) {
  std::istringstream in(kData);
  std::string out, l;
  for (std::size_t i = 0; std::getline(in, l); ++i) out += (i == k ? line : l) + "\n";
  return out;
}

// Every record is checked, not only the first: before, one record at 1e308 km made NaN
// positions that counted as clear sky, a velocity typo (7000 km/s) moved the spacecraft
// 76 847 km off its orbit, and zero velocities passed.
TEST(Oem, EveryRecordIsCheckedAgainstTheEarthAndItsNeighbours) {
  const auto with = [](const std::string& data) {
    return message_of([&] { parse_oem(oem("INTERPOLATION = LINEAR\n", data), "bad.oem", kEpoch); });
  };
  EXPECT_NE(with(data_with(2, "2026-03-21T00:02:00.000 1e308 903.003 0.0 -0.973444 7.483003 0.0"))
                .find("bad.oem line 18: the position is"),
            std::string::npos);
  EXPECT_NE(with(data_with(2, "2026-03-21T00:02:00.000 6941.512 903.003 0.0 -0.973444 7000 0.0"))
                .find("line 18: the speed is 7000.000068 km/s, at least the escape speed"),
            std::string::npos)
      << with(data_with(2, "2026-03-21T00:02:00.000 6941.512 903.003 0.0 -0.973444 7000 0.0"));
  const std::string still =
      "2026-03-21T00:00:00 7000 0 0 0 0 0\n2026-03-21T00:01:00 6985.363 452.448 0 0 0 0\n";
  EXPECT_NE(with(still).find("line 16: the velocity (0 km/s) makes no orbit"), std::string::npos)
      << with(still);
  // One digit wrong (6995 for 6985 km): 10 km off, beyond 0.1 + 0.6 + 0.12 km at 60 s.
  const std::string typo = with(data_with(1,
                                          "2026-03-21T00:01:00.000 6995.363 452.448 0.0 "
                                          "-0.487742 7.530274 0.0"));
  EXPECT_NE(typo.find("line 17: the record does not follow"), std::string::npos) << typo;
  EXPECT_NE(typo.find("reaches a position 10 km"), std::string::npos) << typo;
  EXPECT_NE(typo.find("beyond the tolerances 0.8"), std::string::npos) << typo;
  // The same orbit with the third record's digits as written: accepted.
  EXPECT_NO_THROW(parse_oem(oem("INTERPOLATION = LINEAR\n", kData), "good.oem", kEpoch));
}

// The circular orbit of kData a record a second from 2016-12-31T23:59:59 UTC, over the
// leap second 23:59:60 (TAI - UTC 36 s before, 37 s after), labelled on `system`.
std::string over_the_leap_second(const std::string& system) {
  const double mu = 398600.4418, r = 7000.0, n = std::sqrt(mu / (r * r * r));
  const char* utc[] = {"2016-12-31T23:59:59", "2016-12-31T23:59:60", "2017-01-01T00:00:00"};
  const char* tai[] = {"2017-01-01T00:00:35", "2017-01-01T00:00:36", "2017-01-01T00:00:37"};
  std::string data;
  char line[200];
  for (int k = 0; k < 3; ++k) {
    const double a = n * k;
    std::snprintf(line, sizeof line, "%s %.6f %.6f 0 %.9f %.9f 0\n",
                  system == "UTC" ? utc[k] : tai[k], r * std::cos(a), r * std::sin(a),
                  -n * r * std::sin(a), n * r * std::cos(a));
    data += line;
  }
  return oem("INTERPOLATION = LINEAR\n", data, "EME2000", system);
}

TEST(Oem, LeapSecondsAndImpossibleDates) {
  const Epoch epoch = parse_epoch("2016-12-31T23:59:00Z");
  // UTC over 23:59:60 (refused before: "epochs must increase"), and the same flight
  // labelled in TAI (before: its TAI - UTC looked up at the TAI label read as UTC, 1 s off).
  for (const char* system : {"UTC", "TAI"}) {
    const OemContents c = parse_oem(over_the_leap_second(system), "leap.oem", epoch);
    EXPECT_NEAR(c.ephemeris->start_s(), 59.0, 1e-6) << system;
    EXPECT_NEAR(c.ephemeris->stop_s(), 61.0, 1e-6) << system;
    const double a = std::sqrt(398600.4418 / 343e9);  // the record at 23:59:60, 1 s on
    const Vec3 at_60 = apply(eme2000_to_I(epoch.days_since_j2000 + 60.0 / 86400),
                             {7000e3 * std::cos(a), 7000e3 * std::sin(a), 0});
    EXPECT_LT(norm(c.ephemeris->state_I(60.0).r_m - at_60), 1.0) << system;
  }
  const auto with = [](const std::string& data) {
    return message_of([&] { parse_oem(oem("INTERPOLATION = LINEAR\n", data), "bad.oem", kEpoch); });
  };
  EXPECT_NE(with(data_with(1, "2026-03-21T23:59:60 6985.363 452.448 0.0 -0.487742 7.530274 0.0"))
                .find("second 60 exists only in UTC, in the last minute of a day that ends in a "
                      "leap second"),
            std::string::npos);
  for (const char* date :
       {"2026-02-31T00:01:00", "2026-03-21T00:05:0x1p2", "2026-03-21T00:01:+1", "2026-366T00:00:00",
        "2026-03-21T24:00:00", "2026-03-21T00:01:00.", "2026-03-21T00:01:00.5e1"})
    EXPECT_NE(with(data_with(1, std::string(date) + " 6985.363 452.448 0.0 -0.487742 7.530274 0.0"))
                  .find("expected an epoch like"),
              std::string::npos)
        << date;
}

TEST(Oem, SegmentsCovarianceAndAByteOrderMark) {
  const std::string meta = "INTERPOLATION = LINEAR\n";
  const auto with = [](const std::string& text) {
    return message_of([&] { parse_oem(text, "bad.oem", kEpoch); });
  };
  // A UTF-8 BOM before the first line is accepted.
  EXPECT_EQ(parse_oem("\xEF\xBB\xBF" + oem(meta, kData), "bom.oem", kEpoch).records, 4u);
  // COVARIANCE_START without its stop swallowed the rest of the file.
  EXPECT_NE(with(oem(meta, data_with(1, "COVARIANCE_START")))
                .find("line 17: COVARIANCE_START without COVARIANCE_STOP"),
            std::string::npos);
  // Two segments: [0, 60] s and [120, 180] s leave a gap, noted; a flight over it refused.
  const auto segment = [&](std::size_t from, std::size_t to) {
    std::istringstream in(kData);
    std::string out, l;
    for (std::size_t i = 0; std::getline(in, l); ++i)
      if (i >= from && i <= to) out += l + "\n";
    return "META_START\nCENTER_NAME = EARTH\nREF_FRAME = EME2000\nTIME_SYSTEM = UTC\n" + meta +
           "META_STOP\n" + out;
  };
  const std::string head = "CCSDS_OEM_VERS = 2.0\n";
  const OemContents gap = parse_oem(head + segment(0, 1) + segment(2, 3), "gap.oem", kEpoch);
  ASSERT_EQ(gap.notes.size(), 1u);
  EXPECT_NE(gap.notes[0].find("gap.oem: the segments at lines 2 and 10 leave a gap from "
                              "2026-03-21T00:01:00.000Z to 2026-03-21T00:02:00.000Z"),
            std::string::npos)
      << gap.notes[0];
  EXPECT_FALSE(gap.ephemeris->covers(0, 180));
  // Overlapping segments of one orbit are accepted, of two orbits refused.
  EXPECT_NO_THROW(parse_oem(head + segment(0, 2) + segment(1, 3), "overlap.oem", kEpoch));
  std::string moved = segment(1, 3);  // the same records 2 km up in z: another orbit
  for (std::size_t at = moved.find(" 0.0 "); at != std::string::npos;
       at = moved.find(" 0.0 ", at + 5))
    moved.replace(at, 5, " 2.0 ");  // the z field of each line
  const std::string two = with(head + segment(0, 2) + moved);
  EXPECT_NE(two.find("line 11: the segment overlaps the one at line 2 with another orbit: at "
                     "2026-03-21T00:01:00.000Z they are 2.0"),
            std::string::npos)
      << two;
}

std::string aem(const std::string& meta, const std::string& data) {
  return "CCSDS_AEM_VERS = 1.0\nCREATION_DATE = 2026-12-17T00:00:00\nORIGINATOR = test\n"
         "META_START\nOBJECT_NAME = SAT\nOBJECT_ID = 2026-001A\n" +
         meta +
         "TIME_SYSTEM = UTC\nSTART_TIME = 2026-03-21T00:00:00\nSTOP_TIME = 2026-03-21T00:01:00\n"
         "ATTITUDE_TYPE = QUATERNION\nMETA_STOP\nDATA_START\n" +
         data + "DATA_STOP\n";
}

TEST(Aem, BothQuaternionOrdersAndBothDirectionsGiveTheSameAttitude) {
  // A 90 deg turn about z: body x along EME2000 y. cos 45 = sin 45 = 0.70710678...
  const std::string h = "0.7071067811865476";
  const std::string first = aem(
      "REF_FRAME_A = EME2000\nREF_FRAME_B = SC_BODY_1\nATTITUDE_DIR = A2B\nQUATERNION_TYPE = "
      "FIRST\n",
      "2026-03-21T00:00:00 " + h + " 0 0 " + h + "\n2026-03-21T00:01:00 " + h + " 0 0 " + h + "\n");
  const std::string last = aem(
      "REF_FRAME_A = EME2000\nREF_FRAME_B = SC_BODY_1\nATTITUDE_DIR = A2B\nQUATERNION_TYPE = "
      "LAST\n",
      "2026-03-21T00:00:00 0 0 " + h + " " + h + "\n2026-03-21T00:01:00 0 0 " + h + " " + h + "\n");
  const std::string b2a =
      aem("REF_FRAME_A = EME2000\nREF_FRAME_B = SC_BODY_1\nATTITUDE_DIR = B2A\nQUATERNION_TYPE = "
          "FIRST\n",
          "2026-03-21T00:00:00 " + h + " 0 0 -" + h + "\n2026-03-21T00:01:00 " + h + " 0 0 -" + h +
              "\n");
  const std::string body_first = aem(
      "REF_FRAME_A = SC_BODY_1\nREF_FRAME_B = EME2000\nATTITUDE_DIR = B2A\nQUATERNION_TYPE = "
      "LAST\n",
      "2026-03-21T00:00:00 0 0 " + h + " " + h + "\n2026-03-21T00:01:00 0 0 " + h + " " + h + "\n");
  const Mat3 p = eme2000_to_I(kEpoch.days_since_j2000 + 30.0 / 86400);
  const Vec3 expected_x = apply(p, {0, 1, 0});  // body x in I
  for (const std::string& text : {first, last, b2a, body_first}) {
    const AemContents c = parse_aem(text, "t.aem", kEpoch);
    EXPECT_EQ(c.records, 2u);
    EXPECT_LT(norm(c.ephemeris->dcm_IB(30).col[0] - expected_x), 1e-7) << text;
  }
}

TEST(Aem, MalformedFilesAreRefused) {
  const auto with = [](const std::string& text) {
    try {
      parse_aem(text, "bad.aem", kEpoch);
    } catch (const InputError& e) {
      EXPECT_EQ(e.key_path(), "attitude.aem_file");
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string meta = "REF_FRAME_A = EME2000\nREF_FRAME_B = SC_BODY_1\nATTITUDE_DIR = A2B\n";
  EXPECT_NE(with(aem(meta, "2026-03-21T00:00:00 1 0 0 0\n")).find("QUATERNION_TYPE = (missing)"),
            std::string::npos);
  EXPECT_NE(with(aem(meta + "QUATERNION_TYPE = FIRST\n", "2026-03-21T00:00:00 1 0 0\n"))
                .find("line 17: expected an epoch and 4 numbers"),
            std::string::npos)
      << with(aem(meta + "QUATERNION_TYPE = FIRST\n", "2026-03-21T00:00:00 1 0 0\n"));
  EXPECT_NE(with(aem(meta + "QUATERNION_TYPE = FIRST\n", "2026-03-21T00:00:00 2 0 0 0\n"))
                .find("norm is 2"),
            std::string::npos);
  EXPECT_NE(with(aem("REF_FRAME_A = SC_BODY_1\nREF_FRAME_B = SC_BODY_2\nATTITUDE_DIR = "
                     "A2B\nQUATERNION_TYPE = FIRST\n",
                     ""))
                .find("one inertial frame"),
            std::string::npos);
  // The body frame must be the body: an Earth-fixed or orbital frame is refused.
  for (const char* frame : {"ITRF", "LVLH"})
    EXPECT_NE(with(aem(std::string("REF_FRAME_A = EME2000\nREF_FRAME_B = ") + frame +
                           "\nATTITUDE_DIR = A2B\nQUATERNION_TYPE = FIRST\n",
                       "2026-03-21T00:00:00 1 0 0 0\n"))
                  .find(std::string("REF_FRAME_B = ") + frame +
                        ": expected the spacecraft's body frame, SC_BODY_1"),
              std::string::npos)
        << frame;
  // An epoch given twice with two attitudes (the second silently won before).
  EXPECT_NE(with(aem(meta + "QUATERNION_TYPE = FIRST\n",
                     "2026-03-21T00:00:00 1 0 0 0\n2026-03-21T00:00:00 0 1 0 0\n"))
                .find("line 18: a second record at 2026-03-21T00:00:00, 180.000000 deg from the "
                      "attitude the first one gives"),
            std::string::npos);
  EXPECT_EQ(parse_aem(aem(meta + "QUATERNION_TYPE = FIRST\n",
                          "2026-03-21T00:00:00 1 0 0 0\n2026-03-21T00:00:00 1 0 0 0\n"
                          "2026-03-21T00:01:00 1 0 0 0\n"),
                      "twice.aem", kEpoch)
                .records,
            2u);
  std::string euler = aem(meta + "QUATERNION_TYPE = FIRST\n", "");
  euler.replace(euler.find("ATTITUDE_TYPE = QUATERNION"), 26, "ATTITUDE_TYPE = EULER_ANGLE");
  EXPECT_NE(with(euler).find("stplace reads quaternions"), std::string::npos);
}

// The default problem, its replications all flown from the epoch (an OEM is one orbit).
LoadedProblem imager(const std::vector<std::string>& overrides) {
  const std::string path = stplace::testing::source_path("problems/sso500_imager.json");
  std::vector<std::string> all = {"simulation.epoch_spread_days=0"};
  all.insert(all.end(), overrides.begin(), overrides.end());
  return load_problem_text(read_text_file(path, 1 << 20), path, all, "", {});
}

std::string temporary(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("stplace_test_" + name);
  std::ofstream(path) << text;
  return path.string();
}

TEST(CcsdsRoundTrip, AKeplerianOrbitWrittenAsAnOemGivesTheSameTrel) {
  // Written every 60 s (Hermite, degree 7), flown at 10 s: the interpolation is exercised.
  const LoadedProblem coarse = imager({"simulation.step_s=60", "simulation.duration_s=86460"});
  const std::string file = temporary("orbit.oem", replay_oem(coarse.problem));
  const LoadedProblem elements = imager({});
  const LoadedProblem table = imager({"orbit={\"oem_file\": \"" + file + "\"}"});
  ASSERT_TRUE(table.problem.flight.orbit_table);
  const Evaluation a = evaluate_loaded(elements, false, 2).evaluation;
  const Evaluation b = evaluate_loaded(table, false, 2).evaluation;
  for (std::size_t t = 0; t < a.trackers.size(); ++t)
    EXPECT_NEAR(a.trackers[t].t_rel.mean, b.trackers[t].t_rel.mean, 0.001) << t;
  // The states themselves: within a metre of the elements' orbit over the day.
  const Orbit orbit(elements.problem.flight.elements, elements.problem.flight.constants,
                    elements.problem.flight.j2);
  double worst = 0;
  for (double t = 0; t <= 86340; t += 37)
    worst = std::max(worst,
                     norm(table.problem.flight.orbit_table->state_I(t).r_m - orbit.state_I(t).r_m));
  EXPECT_LT(worst, 1.0);
  // The osculating elements of the first record are the problem's.
  EXPECT_NEAR(table.problem.flight.elements.semi_major_axis_m,
              elements.problem.flight.elements.semi_major_axis_m, 1.0);
  EXPECT_NEAR(table.problem.flight.elements.inclination_rad,
              elements.problem.flight.elements.inclination_rad, 1e-7);
}

TEST(CcsdsRoundTrip, TheRandomModelsAttitudeAsAnAemGivesTheSameResults) {
  const LoadedProblem model = imager({"simulation.replications=1"});
  const std::string file = temporary("attitude.aem", replay_aem(model.problem));
  const LoadedProblem plan =
      imager({"simulation.replications=1", "attitude.aem_file=\"" + file + "\""});
  ASSERT_TRUE(plan.problem.flight.attitude_table);
  const Evaluation a = evaluate_loaded(model, false, 1).evaluation;
  const Evaluation b = evaluate_loaded(plan, false, 1).evaluation;
  const double one_step = 1.0 / static_cast<double>(a.steps);
  for (std::size_t t = 0; t < a.trackers.size(); ++t) {
    EXPECT_NEAR(a.trackers[t].t_rel.mean, b.trackers[t].t_rel.mean, 0.5 * one_step) << t;
    EXPECT_NEAR(a.trackers[t].sun_blinded.mean, b.trackers[t].sun_blinded.mean, 0.5 * one_step);
  }
  for (std::size_t m = 0; m < a.at_least.size(); ++m)
    EXPECT_NEAR(a.at_least[m].mean, b.at_least[m].mean, 0.5 * one_step);
  // With slews and a rate limit, the plan's rates come from the slerp intervals.
  EXPECT_THROW(imager({"simulation.replications=1", "attitude.aem_file=\"" + file + "\"",
                       "attitude.slew={\"max_rate_deg_s\": 2, \"max_accel_deg_s2\": 0.5}"}),
               InputError);
}

TEST(CcsdsRoundTrip, FilesThatDoNotCoverTheFlightAreRefused) {
  const LoadedProblem short_run = imager({"simulation.duration_s=3600"});
  const std::string file = temporary("short.oem", replay_oem(short_run.problem));
  try {
    imager({"orbit={\"oem_file\": \"" + file + "\"}"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key_path(), "orbit.oem_file");
    EXPECT_NE(
        std::string(e.what()).find("covers 2026-03-21T00:00:00.000Z to 2026-03-21T00:59:50.000Z"),
        std::string::npos)
        << e.what();
  }
  // Replications spread over the year need the year.
  try {
    imager({"orbit={\"oem_file\": \"" + file + "\"}", "simulation.duration_s=3000",
            "simulation.epoch_spread_days=30"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("epoch_spread_days"), std::string::npos) << e.what();
  }
  EXPECT_THROW(imager({"orbit.oem_file=\"" + file + "\""}), InputError);  // elements beside it
  // The same hour as two segments with 100 s missing between them: the gap is named.
  const std::string text = replay_oem(short_run.problem);
  const std::size_t meta = text.find("META_START"), data = text.find("META_STOP") + 10;
  std::vector<std::string> lines;
  std::istringstream in(text.substr(data));
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  std::string split = text.substr(0, data) + "\n";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i == 100) split += text.substr(meta, data - meta) + "\n";
    if (i < 100 || i >= 110) split += lines[i] + "\n";
  }
  const std::string gap = temporary("gap.oem", split);
  try {
    imager({"orbit={\"oem_file\": \"" + gap + "\"}", "simulation.duration_s=3000"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has no records from 2026-03-21T00:16:30.000Z to "
                                         "2026-03-21T00:18:20.000Z (a gap between two of its "
                                         "segments), where replication 0 flies"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace stplace
