// The fused attitude knowledge of docs/model.md 15 against closed forms worked by hand.
// With J = a I + (b - a) e e^T per tracker (a = 1/sc^2, b = 1/sr^2), the sum over a
// set is diagonal in the right axes, so each case has a closed-form covariance.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/model/sensors/tracker.hpp"

namespace stplace {
namespace {

Tracker head(const char* name, Vec3 e, double cross_arcsec, double roll_arcsec) {
  Tracker t;
  t.name = name;
  t.boresight_B = e;
  t.noise = TrackerNoise{cross_arcsec * kArcsec, roll_arcsec * kArcsec};
  return t;
}

AccuracyRequirement worst(double arcsec, double multiple = 3) {
  AccuracyRequirement r;
  r.worst_rad = arcsec * kArcsec;
  r.sigma_multiple = multiple;
  return r;
}

// One head along z: sc about x and y (across it), sr about z (its boresight).
TEST(Accuracy, OneTrackerIsCrossCrossRoll) {
  const std::vector<Tracker> t = {head("A", {0, 0, 1}, 2.0, 16.0)};
  const SetKnowledge k = KnowledgeModel(t, worst(60)).knowledge(1);
  EXPECT_NEAR(k.axis_rad.x / kArcsec, 2.0, 1e-12);
  EXPECT_NEAR(k.axis_rad.y / kArcsec, 2.0, 1e-12);
  EXPECT_NEAR(k.axis_rad.z / kArcsec, 16.0, 1e-12);
  EXPECT_NEAR(k.worst_rad / kArcsec, 16.0, 1e-12);
  EXPECT_TRUE(k.met);  // 3 x 16 = 48 <= 60
  EXPECT_FALSE(KnowledgeModel(t, worst(47.9)).knowledge(1).met);
}

// Two heads along x and y: 1/sqrt(1/sc^2 + 1/sr^2) about x and y, sc/sqrt(2) about z.
TEST(Accuracy, TwoTrackersAtNinetyDegrees) {
  const double sc = 3.0, sr = 20.0;
  const std::vector<Tracker> t = {head("X", {1, 0, 0}, sc, sr), head("Y", {0, 1, 0}, sc, sr)};
  const SetKnowledge k = KnowledgeModel(t, worst(10)).knowledge(3);
  const double xy = 1.0 / std::sqrt(1.0 / (sc * sc) + 1.0 / (sr * sr));
  EXPECT_NEAR(k.axis_rad.x / kArcsec, xy, 1e-12);
  EXPECT_NEAR(k.axis_rad.y / kArcsec, xy, 1e-12);
  EXPECT_NEAR(k.axis_rad.z / kArcsec, sc / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(k.worst_rad / kArcsec, xy, 1e-12);  // 2.966 > 2.121
}

// Two heads th apart with sr -> infinity (1e7 sc): sc/sqrt(2) about their plane's normal,
// sc/sqrt(1 - cos th) about their bisector, sc/sqrt(1 + cos th) about the in-plane axis
// across it. The heads are in the x-y plane, symmetric about x.
TEST(Accuracy, TwoTrackersAtAnAngleWithoutRollInformation) {
  const double sc = 1.0;
  for (double th_deg : {20.0, 45.0, 90.0, 150.0}) {
    const double h = 0.5 * th_deg * kDeg, c = std::cos(th_deg * kDeg);
    const std::vector<Tracker> t = {head("A", {std::cos(h), std::sin(h), 0}, sc, 1e7),
                                    head("B", {std::cos(h), -std::sin(h), 0}, sc, 1e7)};
    const SetKnowledge k = KnowledgeModel(t, worst(10)).knowledge(3);
    EXPECT_NEAR(k.axis_rad.x / kArcsec, sc / std::sqrt(1.0 - c), 1e-9) << th_deg;
    EXPECT_NEAR(k.axis_rad.y / kArcsec, sc / std::sqrt(1.0 + c), 1e-9) << th_deg;
    EXPECT_NEAR(k.axis_rad.z / kArcsec, sc / std::sqrt(2.0), 1e-9) << th_deg;
    EXPECT_NEAR(k.worst_rad / kArcsec, sc / std::sqrt(1.0 - std::max(c, -c)), 1e-9) << th_deg;
  }
}

// Roll noise 8x the cross noise: two heads 30 deg apart are worse than two 90 deg apart
// by the ratio of their smallest information eigenvalues, along the bisector:
// 2a - (a - b)(1 + cos th), a = 1/sc^2, b = 1/sr^2. At 90 deg 1.015625, at 30 deg
// 0.163164: the worst error 2.4950x larger.
TEST(Accuracy, ThirtyDegreesApartIsTwoAndAHalfTimesWorseThanNinety) {
  const double sc = 1.0, sr = 8.0, a = 1.0, b = 1.0 / 64.0;
  double worst_error[2];
  int i = 0;
  for (double th_deg : {90.0, 30.0}) {
    const double h = 0.5 * th_deg * kDeg;
    const std::vector<Tracker> t = {head("A", {0, std::cos(h), std::sin(h)}, sc, sr),
                                    head("B", {0, std::cos(h), -std::sin(h)}, sc, sr)};
    worst_error[i] = KnowledgeModel(t, worst(10)).knowledge(3).worst_rad / kArcsec;
    const double exact = 1.0 / std::sqrt(2 * a - (a - b) * (1 + std::cos(th_deg * kDeg)));
    EXPECT_NEAR(worst_error[i], exact, 1e-12) << th_deg;
    ++i;
  }
  EXPECT_NEAR(worst_error[1] / worst_error[0], 2.4950, 5e-4);
}

// The fused covariance does not depend on the order in which the trackers are listed.
TEST(Accuracy, TheCovarianceDoesNotDependOnTheTrackersOrder) {
  const std::vector<Tracker> t = {head("A", boresight_from_az_el(0.3, 0.5), 2, 15),
                                  head("B", boresight_from_az_el(2.1, 0.2), 3, 25),
                                  head("C", boresight_from_az_el(-1.9, 0.9), 1.5, 9)};
  const std::vector<Tracker> u = {t[2], t[0], t[1]};  // u[0] = C, u[1] = A, u[2] = B
  const KnowledgeModel m(t, worst(10)), n(u, worst(10));
  for (std::uint32_t set = 1; set < 8; ++set) {
    const std::uint32_t a = set & 1u, b = (set >> 1) & 1u, c = (set >> 2) & 1u;
    const std::uint32_t permuted = c | (a << 1) | (b << 2);
    const SetKnowledge x = m.knowledge(set), y = n.knowledge(permuted);
    EXPECT_NEAR(x.worst_rad, y.worst_rad, 1e-12 * x.worst_rad) << set;
    EXPECT_NEAR(x.axis_rad.x, y.axis_rad.x, 1e-12 * x.axis_rad.x) << set;
    EXPECT_NEAR(x.axis_rad.y, y.axis_rad.y, 1e-12 * x.axis_rad.y) << set;
    EXPECT_NEAR(x.axis_rad.z, y.axis_rad.z, 1e-12 * x.axis_rad.z) << set;
  }
}

// No tracker delivering: no attitude. Per-axis requirements compare each axis.
TEST(Accuracy, EmptySetAndPerAxisRequirement) {
  const std::vector<Tracker> t = {head("A", {0, 0, 1}, 2.0, 16.0)};
  const SetKnowledge none = KnowledgeModel(t, worst(60)).knowledge(0);
  EXPECT_TRUE(std::isinf(none.worst_rad));
  EXPECT_FALSE(none.met);
  AccuracyRequirement r;
  r.per_axis_rad = Vec3{6.0 * kArcsec, 6.0 * kArcsec, 1000 * kArcsec};  // boresight free
  EXPECT_TRUE(KnowledgeModel(t, r).knowledge(1).met);                   // 3 x 2 = 6 <= 6
  r.per_axis_rad->y = 5.9 * kArcsec;
  EXPECT_FALSE(KnowledgeModel(t, r).knowledge(1).met);
}

TEST(Accuracy, BadInputIsRefused) {
  std::vector<Tracker> t = {head("A", {0, 0, 1}, 2.0, 16.0)};
  t[0].noise.reset();
  EXPECT_THROW(KnowledgeModel(t, worst(10)), std::invalid_argument);
  std::vector<Tracker> many(17, head("A", {0, 0, 1}, 2.0, 16.0));
  EXPECT_THROW(KnowledgeModel(many, worst(10)), std::invalid_argument);
  AccuracyRequirement neither;
  EXPECT_THROW(KnowledgeModel(std::vector<Tracker>{head("A", {0, 0, 1}, 2, 16)}, neither),
               std::invalid_argument);
}

}  // namespace
}  // namespace stplace
