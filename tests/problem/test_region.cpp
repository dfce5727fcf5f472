#include <gtest/gtest.h>

#include <cmath>

#include "stplace/model/constants.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/problem/region.hpp"

using namespace stplace;

namespace {

Ring square(double az0, double el0, double az1, double el1) {
  return {{az0, el0}, {az1, el0}, {az1, el1}, {az0, el1}};
}

std::string error_of(std::vector<PolygonWithHoles> p) {
  try {
    Region r(std::move(p));
  } catch (const RegionError& e) {
    return e.where + ": " + e.message;
  }
  return "";
}

}  // namespace

TEST(Region, SignedDistanceWithAHole) {
  // Outer [0, 180] x [0, 80], hole [80, 100] x [10, 30] (the docs/problem-files.md example).
  const Region r({{square(0, 0, 180, 80), {square(80, 10, 100, 30)}}});
  EXPECT_NEAR(r.signed_distance_deg(40, 40), -40, 1e-12);  // inside, 40 from the left edge
  EXPECT_NEAR(r.signed_distance_deg(90, 20), 10, 1e-12);   // centre of the hole: outside
  EXPECT_NEAR(r.signed_distance_deg(90, 5), -5, 1e-12);    // between the hole and the bottom
  EXPECT_NEAR(r.signed_distance_deg(-30, 40), 30, 1e-12);  // outside, left
  EXPECT_NEAR(r.signed_distance_deg(190, 90), std::hypot(10, 10), 1e-12);  // corner
  EXPECT_TRUE(r.contains(0, 0));  // the boundary belongs to the region
  EXPECT_NEAR(r.area_deg2(), 180 * 80 - 20 * 20, 1e-9);
}

TEST(Region, AzimuthSeamWraps) {
  // A region across az = +-180: [170, 190] x [0, 40] also holds az = -175.
  const Region r({{square(170, 0, 190, 40), {}}});
  EXPECT_LT(r.signed_distance_deg(-175, 20), 0);
  EXPECT_NEAR(r.signed_distance_deg(-175, 20), -5, 1e-12);
  EXPECT_NEAR(r.signed_distance_deg(175, 20), -5, 1e-12);
  EXPECT_NEAR(r.signed_distance_deg(-160, 20), 10, 1e-12);
  // Continuity across the seam.
  EXPECT_NEAR(r.signed_distance_deg(180 - 1e-9, 20), r.signed_distance_deg(-180 + 1e-9, 20), 1e-6);
}

TEST(Region, OrientationIsNormalised) {
  Ring clockwise = square(0, 0, 10, 10);
  std::reverse(clockwise.begin(), clockwise.end());
  const Region r({{clockwise, {}}});
  EXPECT_NEAR(r.area_deg2(), 100, 1e-12);
  EXPECT_NEAR(r.signed_distance_deg(5, 5), -5, 1e-12);
}

TEST(Region, SeveralPolygons) {
  const Region r({{square(0, 0, 10, 10), {}}, {square(100, 0, 110, 10), {}}});
  EXPECT_NEAR(r.signed_distance_deg(105, 5), -5, 1e-12);
  EXPECT_NEAR(r.signed_distance_deg(55, 5), 45, 1e-12);
}

TEST(Region, InvalidPolygonsAreNamed) {
  EXPECT_NE(error_of({{{{0, 0}, {10, 0}}, {}}}).find("outer: a polygon needs at least 3"),
            std::string::npos);
  // A bow tie is not simple.
  EXPECT_NE(error_of({{{{0, 0}, {10, 10}, {10, 0}, {0, 10}}, {}}}).find("not simple"),
            std::string::npos);
  EXPECT_NE(error_of({{{{0, 0}, {5, 0}, {10, 0}}, {}}}).find("outer"), std::string::npos);
  EXPECT_NE(
      error_of({{square(0, 0, 10, 10), {square(5, 5, 15, 8)}}}).find("holes.0: hole must lie"),
      std::string::npos);
  EXPECT_NE(error_of({{square(0, 0, 10, 10), {square(1, 1, 5, 5), square(4, 4, 6, 6)}}})
                .find("holes.1: hole overlaps hole 0"),
            std::string::npos);
  EXPECT_NE(error_of({{square(0, 0, 10, 100), {}}}).find("outer.2: elevation"), std::string::npos);
  EXPECT_NE(error_of({{square(0, 0, 10, 10), {}}, {{{0, 0}, {1, 1}}, {}}}).find("1.outer"),
            std::string::npos);
  EXPECT_EQ(error_of({{square(0, 0, 10, 10), {square(1, 1, 5, 5), square(6, 6, 8, 8)}}}), "");
}

TEST(Region, SamplesAreUniformOverTheAreaAndAvoidHoles) {
  // [0, 100] x [0, 50] with the hole [10, 40] x [10, 40] in the left half: the share of
  // samples in each half must follow the halves' areas.
  const Region r({{square(0, 0, 100, 50), {square(10, 10, 40, 40)}}});
  const double area = r.area_deg2();
  EXPECT_NEAR(area, 5000 - 900, 1e-9);
  std::uint64_t state = 12345;
  auto uniform = [&] {  // a small LCG: the test needs no library generator
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(state >> 11) * 0x1.0p-53;
  };
  const int n = 200000;
  int right = 0;
  double sum_el = 0;
  for (int i = 0; i < n; ++i) {
    const AzElPoint p = r.sample(uniform(), uniform(), uniform());
    ASSERT_TRUE(r.contains(p[0], p[1])) << p[0] << " " << p[1];
    EXPECT_FALSE(p[0] > 10.001 && p[0] < 39.999 && p[1] > 10.001 && p[1] < 39.999);
    right += p[0] >= 50;
    sum_el += p[1];
  }
  // Right half: 2500 of 4100 deg^2; 4 sigma of a binomial proportion is about 0.0044.
  EXPECT_NEAR(double(right) / n, 2500.0 / 4100.0, 0.0045);
  // Mean elevation: the hole is centred at 25, so the mean stays 25.
  EXPECT_NEAR(sum_el / n, 25.0, 0.15);
  const auto box = r.bounds_deg();
  EXPECT_EQ(box[0], 0);
  EXPECT_EQ(box[1], 100);
  EXPECT_EQ(box[2], 0);
  EXPECT_EQ(box[3], 50);
}

TEST(Region, SamplesOfSeveralPolygonsFollowTheirAreas) {
  const Region r({{square(0, 0, 10, 10), {}}, {square(100, 0, 130, 10), {}}});
  std::uint64_t state = 7;
  auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(state >> 11) * 0x1.0p-53;
  };
  int second = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) second += r.sample(uniform(), uniform(), uniform())[0] >= 100;
  EXPECT_NEAR(double(second) / n, 0.75, 0.006);
}

// Solid angles on the sphere against closed forms: a box az in [a0, a1], el in [e0, e1]
// covers (a1 - a0)(sin e1 - sin e0) sr; the hemisphere above el 0 is 2 pi sr; a slanted
// edge against a fine numerical integral of cos(el).
TEST(Region, SolidAngleOnTheSphere) {
  const double to_deg2 = (180 / kPi) * (180 / kPi);
  const Region box({{square(0, 0, 180, 80), {square(80, 10, 100, 30)}}});
  const double expected =
      kPi * std::sin(80 * kDeg) - 20 * kDeg * (std::sin(30 * kDeg) - std::sin(10 * kDeg));
  EXPECT_NEAR(box.solid_angle_deg2(), expected * to_deg2, 1e-9);
  const Region hemisphere({{square(0, 0, 360, 90), {}}});
  EXPECT_NEAR(hemisphere.solid_angle_deg2(), 2 * kPi * to_deg2, 1e-9);  // 20 626.5 deg^2
  const Region triangle({{Ring{{0, 0}, {60, 0}, {0, 60}}, {}}});
  double numeric = 0;  // the hypotenuse is el = 60 - az: the integral of sin(60 - az) d az
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double az = 60.0 * (i + 0.5) / n;
    numeric += (std::sin((60 - az) * kDeg)) * (60.0 / n) * kDeg;
  }
  EXPECT_NEAR(triangle.solid_angle_deg2(), numeric * to_deg2, 1e-6);
}

// Where a tracker given no boresight starts. By hand: a rectangle's centre; an L of arms
// 10 deg wide, whose deepest point lies on the diagonal where the distance a to the two
// outer edges equals the distance sqrt(2) (10 - a) to the inner corner (10, 10):
// a = 10 sqrt(2) / (1 + sqrt(2)) = 5.8579 deg; a 60 deg square with a 20..40 hole,
// deepest on a diagonal in the same way, towards the hole's corner (20, 20):
// a = 20 sqrt(2) / (1 + sqrt(2)) = 11.716 deg (deeper than the 10 deg midway between
// the hole's side and the outer edge).
TEST(Region, DeepestPointByHand) {
  const AzElPoint c = Region({{square(-170, 0, -10, 75), {}}}).deepest_point_deg();
  EXPECT_NEAR(c[0], -90, 1e-3);
  EXPECT_NEAR(c[1], 37.5, 1e-3);
  const Region l({{{{0, 0}, {40, 0}, {40, 10}, {10, 10}, {10, 40}, {0, 40}}, {}}});
  const AzElPoint p = l.deepest_point_deg();
  const double a = 10 * std::sqrt(2.0) / (1 + std::sqrt(2.0));
  EXPECT_NEAR(p[0], a, 1e-3);
  EXPECT_NEAR(p[1], a, 1e-3);
  EXPECT_NEAR(-l.signed_distance_deg(p[0], p[1]), a, 1e-3);
  const Region ring({{square(0, 0, 60, 60), {square(20, 20, 40, 40)}}});
  const AzElPoint q = ring.deepest_point_deg();
  EXPECT_NEAR(-ring.signed_distance_deg(q[0], q[1]), 2 * a, 1e-3);
}

// The clear part of a region (issue 16's free sky): a margin linear in elevation is
// traced exactly (the band el in [30.3, 75] of the 160 deg wide face: 160 deg x
// (sin 75 - sin 30.3) rad of sky); a blocked cap of 20 deg radius inside the face takes
// away 2 pi (1 - cos 20 deg) sr, within the 1 deg tracing's 0.3 %; without a region the
// whole sphere less that cap.
TEST(Region, ClearPartByHand) {
  const Region face({{square(-170, 0, -10, 75), {}}});
  const auto band = clear_part(
      &face, [](double, double el) { return el - 30.3; }, 1.0);
  const double rad2deg2 = (180 / kPi) * (180 / kPi);
  EXPECT_NEAR(solid_angle_deg2(band),
              160 * kDeg * (std::sin(75 * kDeg) - std::sin(30.3 * kDeg)) * rad2deg2, 1e-6);
  const Vec3 c = boresight_from_az_el(-90 * kDeg, 40 * kDeg);
  auto cap = [&](double az, double el) {
    return angle_between(boresight_from_az_el(az * kDeg, el * kDeg), c) / kDeg - 20;
  };
  const double cap_deg2 = 2 * kPi * (1 - std::cos(20 * kDeg)) * rad2deg2;
  const auto holed = clear_part(&face, cap, 1.0);
  ASSERT_EQ(holed.size(), 1u);
  EXPECT_EQ(holed[0].holes.size(), 1u);  // the cap is a hole in the face
  EXPECT_NEAR(face.solid_angle_deg2() - solid_angle_deg2(holed), cap_deg2, 0.003 * cap_deg2);
  const auto sphere = clear_part(nullptr, cap, 1.0);
  EXPECT_NEAR(kSphereDeg2 - solid_angle_deg2(sphere), cap_deg2, 0.003 * cap_deg2);
  // Nothing blocked: the region itself; everything blocked: nothing.
  EXPECT_NEAR(solid_angle_deg2(clear_part(
                  &face, [](double, double) { return 1.0; }, 1.0)),
              face.solid_angle_deg2(), 1e-9);
  EXPECT_TRUE(clear_part(
                  &face, [](double, double) { return -1.0; }, 1.0)
                  .empty());
}
