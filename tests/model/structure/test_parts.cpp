// Moving parts seen from an aperture (docs/model.md 20): the table of drive angles at which
// a part enters a clearance cone against the exact angular distance at every angle, with
// the cells' memo and without, and the distance to a triangle against sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stplace/model/structure/parts.hpp"

namespace stplace {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// A 2.4 x 2 m plate, 2 cm thick, along -Y from y = -0.6 (a solar wing at drive angle 0).
std::shared_ptr<const Structure> wing() {
  const double x = 1.2, y0 = -0.6, y1 = -2.6, z = 0.01;
  const Vec3 v[8] = {{-x, y0, -z}, {x, y0, -z}, {x, y1, -z}, {-x, y1, -z},
                     {-x, y0, z},  {x, y0, z},  {x, y1, z},  {-x, y1, z}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::vector<std::array<Vec3, 3>> t;
  for (const auto& i : f) t.push_back({v[i[0]], v[i[1]], v[i[2]]});
  return std::make_shared<const Structure>(t);
}

TEST(Parts, TheTableIsTheExactDistanceAtEveryAngle) {
  std::vector<double> angles;
  for (int i = 0; i < 360; ++i) angles.push_back(i * kDegree);
  const Vec3 aperture{0.4, -0.5, -0.3};
  const double clearance = 10 * kDegree;
  const PartView view(wing(), {0, 1, 0}, {0, -0.6, 0}, angles, aperture, clearance);
  std::mt19937_64 random(7);
  std::normal_distribution<double> gauss;
  std::size_t blocked = 0, clear = 0;
  for (int n = 0; n < 60; ++n) {
    // Boresights towards the wing's side half the time, anywhere the other half.
    Vec3 e = normalized({gauss(random), gauss(random), gauss(random)});
    if (n % 2) e = normalized(Vec3{0.3 * gauss(random), -1, -0.6 + 0.5 * gauss(random)});
    for (int pass = 0; pass < 4; ++pass) {  // then from the cells' memo, and beside e
      if (pass == 2) e = normalized(e + Vec3{0.02, -0.01, 0.015});  // another fine cell
      if (pass == 3) e = normalized(e + Vec3{-0.004, 0.003, 0.0});  // maybe the same one
      const std::vector<std::uint8_t> table = view.blocked(e);
      ASSERT_EQ(table.size(), angles.size());
      for (std::size_t i = 0; i < angles.size(); ++i) {
        const bool exact = view.angular_distance(e, i) < clearance;
        ASSERT_EQ(table[i] != 0, exact) << "boresight " << n << " angle " << i << " pass " << pass;
        (exact ? blocked : clear) += 1;
      }
    }
  }
  EXPECT_GT(blocked, 500u);  // both verdicts are exercised
  EXPECT_GT(clear, 500u);
}

// A boresight next to another in the same cell gets its own verdict where the cell's
// verdict depends on the place in it.
TEST(Parts, BoresightsOfOneCellGetTheirOwnVerdicts) {
  const std::vector<double> angles = {0.0};
  const PartView view(wing(), {0, 1, 0}, {0, -0.6, 0}, angles, {0, -0.5, -1.0}, 5 * kDegree);
  // Sweep across the plate's far edge (25.5 deg below the horizontal) in 0.01 deg steps,
  // many to a cell: the verdict flips where the exact distance crosses the clearance.
  int flips = 0;
  bool last = false;
  for (int k = 0; k <= 2000; ++k) {
    const double el = (10.0 + 0.01 * k) * kDegree;  // from 1 m above the plate, down onto it
    const Vec3 e{0, -std::cos(el), std::sin(el)};
    const bool b = view.blocked(e)[0] != 0;
    ASSERT_EQ(b, view.angular_distance(e, 0) < 5 * kDegree) << k;
    if (k > 0 && b != last) ++flips;
    last = b;
  }
  EXPECT_EQ(flips, 1);
}

TEST(Parts, DistanceToATriangleIsTheNearestOfItsPoints) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 2, 0};
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> u(-2, 3);
  for (int n = 0; n < 200; ++n) {
    const Vec3 p{u(random), u(random), u(random)};
    double best = 1e300;
    for (int i = 0; i <= 200; ++i)
      for (int j = 0; i + j <= 200; ++j) {
        const double s = i / 200.0, t = j / 200.0;
        best = std::min(best, norm(p - (a + s * (b - a) + t * (c - a))));
      }
    const double d = distance_to_triangle(p, a, b, c);
    EXPECT_LE(d, best + 1e-12) << n;
    EXPECT_GT(d, best - 0.02) << n;  // the sampling's own spacing
  }
}

}  // namespace
}  // namespace stplace
