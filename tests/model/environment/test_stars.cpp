// The star catalogue and the counts in a field (docs/model.md 21): the file's own counts,
// published neighbourhoods of bright stars (astropy on the same file), the memo against
// the count, the CSV form against bsc5, and the precession's size.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "stplace/core/error.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/model/dynamics/drive.hpp"
#include "stplace/model/dynamics/ephemeris.hpp"
#include "stplace/model/environment/stars.hpp"
#include "stplace/model/environment/time.hpp"
#include "stplace/model/kernels/kernels.hpp"

namespace stplace {
namespace {

namespace fs = std::filesystem;

const std::vector<CatalogueStar>& bsc5() {
  static const std::vector<CatalogueStar> stars = read_bsc5(kBsc5Path, "stars.catalogue");
  return stars;
}

// J2000 right ascension (h, min, s) and declination (sign, deg, arcmin, arcsec).
Vec3 direction(double h, double m, double s, int sign, double d, double am, double as) {
  const double ra = (h + m / 60 + s / 3600) * 15 * kDeg;
  const double dec = sign * (d + am / 60 + as / 3600) * kDeg;
  return {std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec)};
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stplace_test_stars";
  fs::create_directories(dir);
  return dir / name;
}

TEST(Stars, TheCatalogueHoldsTheFilesStars) {
  // KNOWN_VALUES Part III, counted from /usr/share/xplanet/stars/BSC.
  ASSERT_EQ(bsc5().size(), 9096u);
  const std::pair<double, std::size_t> brighter[] = {{4.5, 904}, {5, 1630}, {5.5, 2887}, {6, 5080}};
  for (const auto& [limit, expected] : brighter)
    EXPECT_EQ(StarField(bsc5(), limit, 10 * kDeg).stars(), expected) << "V <= " << limit;
}

TEST(Stars, CountsAroundBrightStarsAreAstropys) {
  // astropy SkyCoord.separation on the same file (KNOWN_VALUES Part III), no precession.
  const StarField v5_10(bsc5(), 5, 10 * kDeg);
  EXPECT_EQ(v5_10.count(direction(2, 31, 49.09, 1, 89, 15, 50.8)), 8);  // Polaris
  EXPECT_EQ(v5_10.count(direction(0, 51, 26.28, -1, 27, 7, 42.0)), 3);  // south galactic pole
  EXPECT_EQ(v5_10.count(direction(5, 36, 12.8, -1, 1, 12, 6.9)), 31);   // Alnilam
  EXPECT_EQ(StarField(bsc5(), 3, 5 * kDeg).count(direction(5, 36, 12.8, -1, 1, 12, 6.9)), 4);
  EXPECT_EQ(StarField(bsc5(), 6, 8 * kDeg).count(direction(6, 45, 8.9, -1, 16, 42, 58)), 41);
}

// The index and the memo give the count of testing every star, everywhere on the sky
// (the poles, right ascension 0, the cube map's edges and stars on the field's edge
// included), and so do the verdicts' tables of cells and sub-cells.
TEST(Stars, TheIndexAndTheMemoCountEveryStar) {
  std::mt19937_64 random(5);
  std::normal_distribution<double> gauss;
  for (double half_deg : {4.0, 10.0, 30.0}) {
    const StarField field(bsc5(), 5.5, half_deg * kDeg);
    const std::vector<CatalogueStar> kept = field.kept();  // a copy: kept() returns one
    const double cos_half = std::cos(half_deg * kDeg);
    for (int n = 0; n < 3000; ++n) {
      Vec3 e = normalized({gauss(random), gauss(random), gauss(random)});
      if (n % 10 == 1) e = normalized({1e-3 * gauss(random), 1e-3 * gauss(random), 1});  // a pole
      if (n % 10 == 2) e = normalized({1, 1e-9 * gauss(random), 0.3 * gauss(random)});   // ra 0
      if (n % 10 == 3) e = normalized({1, 1, 1 + 1e-12 * gauss(random)});  // a cube corner
      if (n % 10 == 4) {  // a star within 1e-7 rad of the field's edge: the thresholds' test
        const CatalogueStar s = kept[random() % kept.size()];
        const Vec3 u{std::cos(s.dec_rad) * std::cos(s.ra_rad),
                     std::cos(s.dec_rad) * std::sin(s.ra_rad), std::sin(s.dec_rad)};
        const Vec3 w = normalized(cross(u, {gauss(random), gauss(random), gauss(random)}));
        const double a = half_deg * kDeg + 1e-7 * gauss(random);
        e = std::cos(a) * u + std::sin(a) * w;
      }
      int brute = 0;
      for (const CatalogueStar& s : kept) {
        const Vec3 u{std::cos(s.dec_rad) * std::cos(s.ra_rad),
                     std::cos(s.dec_rad) * std::sin(s.ra_rad), std::sin(s.dec_rad)};
        brute += dot(e, u) >= cos_half;
      }
      ASSERT_EQ(field.count(e), brute) << "half-angle " << half_deg << " direction " << n;
      const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // C_JB: e_J = e
      for (int m : {1, brute, brute + 1, 3, 8}) {
        ASSERT_EQ(field.at_least(e, m), brute >= m) << "m " << m << " direction " << n;
        if (m < 1) continue;
        std::uint8_t rich = 2;  // the verdicts' tables: the cells, then their sub-cells
        field.verdicts(identity, 1, 1, e, m, &rich);
        ASSERT_EQ(rich, brute >= m ? 1 : 0) << "verdict, m " << m << " direction " << n;
      }
    }
  }
}

// The verdicts of the flight's path (star_verdicts: the cells in the kernels' lanes, then the
// tables) on every instruction set this CPU has, against the exact count: a history whose
// attitude turns the boresight to random directions, onto the cube map's edges and corners
// (where a cell is decided by the last bit) and to within 1e-7 rad of a star at the field's
// edge.
TEST(Stars, FlightVerdictsOnEveryPathAreTheCounts) {
  const std::size_t n = 4000;
  AttitudeHistory h = allocate_history(n, false, false, false, 0, 0, 0, true);
  Tracker t;
  t.boresight_B = normalized({0.3, -0.2, 0.93});
  auto field = std::make_shared<const StarField>(bsc5(), 5.5, 5 * kDeg);
  const std::vector<CatalogueStar> kept = field->kept();  // a copy: kept() returns one
  std::mt19937_64 random(21);
  std::normal_distribution<double> gauss;
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 target = normalized({gauss(random), gauss(random), gauss(random)});
    if (k % 5 == 1) target = normalized({1, 1e-13 * gauss(random), 0.4 * gauss(random)});  // edge
    if (k % 5 == 2) target = normalized({-1, 1 + 1e-13 * gauss(random), 1});               // corner
    if (k % 5 == 3) {  // a star on the field's edge
      const CatalogueStar s = kept[random() % kept.size()];
      const Vec3 u{std::cos(s.dec_rad) * std::cos(s.ra_rad),
                   std::cos(s.dec_rad) * std::sin(s.ra_rad), std::sin(s.dec_rad)};
      const Vec3 w = normalized(cross(u, {gauss(random), gauss(random), gauss(random)}));
      const double a = 5 * kDeg + 1e-7 * gauss(random);
      target = std::cos(a) * u + std::sin(a) * w;
    }
    // C_JB: the rotation about e x target taking the boresight onto the target.
    const Vec3 e = t.boresight_B, axis = normalized(cross(e, target));
    const double angle = std::acos(std::clamp(dot(e, target), -1.0, 1.0));
    Mat3 c_jb;
    for (Vec3& col : c_jb.col) col = rotate_about(col, axis, angle);  // the identity's, turned
    store_star_dcm(h, k, c_jb);
  }
  const SimdPath best = simd_path();
  for (int m : {1, 3, 6}) {
    t.stars = StarTest{m, 5.5, field};
    std::vector<std::uint8_t> want(n);
    for (std::size_t k = 0; k < n; ++k)
      want[k] =
          field->count(j2000_direction(h.star_dcm.data() + k, h.star_stride, t.boresight_B)) >= m;
    for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
      if (set_simd_path(path) != path) continue;
      std::vector<std::uint8_t> rich(n, 7);
      TrackerCounts counts;
      star_verdicts(t, h, 0, n, rich.data(), counts, false);
      for (std::size_t k = 0; k < n; ++k)
        ASSERT_EQ(rich[k], want[k]) << "m " << m << " step " << k << " on " << simd_path_name(path);
    }
    set_simd_path(best);
  }
}

TEST(Stars, ACsvOfTheSameStarsCountsAsBsc5) {
  const fs::path csv = scratch("bsc5.csv");
  {
    std::ofstream out(csv);
    out << "vmag, dec_deg ,ra_deg,name\n";  // any order, spaces, other columns
    out.precision(17);
    for (const CatalogueStar& s : bsc5())
      out << s.vmag << "," << s.dec_rad / kDeg << "," << s.ra_rad / kDeg << ",x\n";
  }
  const std::vector<CatalogueStar> stars = read_star_csv(csv.string(), "stars.catalogue");
  ASSERT_EQ(stars.size(), bsc5().size());
  const StarField a(bsc5(), 5.5, 5 * kDeg), b(stars, 5.5, 5 * kDeg);
  std::mt19937_64 random(9);
  std::normal_distribution<double> gauss;
  for (int n = 0; n < 500; ++n) {
    const Vec3 e = normalized({gauss(random), gauss(random), gauss(random)});
    ASSERT_EQ(a.count(e), b.count(e)) << n;
  }
}

std::string error_of(const std::string& text, bool csv = true) {
  const fs::path f = scratch("bad.csv");
  std::ofstream(f) << text;
  try {
    if (csv)
      read_star_csv(f.string(), "stars.catalogue");
    else
      read_bsc5(f.string(), "stars.catalogue");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Stars, BadCataloguesAreRefusedWithTheirLine) {
  EXPECT_NE(error_of("ra_deg,dec_deg\n1,2\n").find("vmag is missing"), std::string::npos);
  EXPECT_NE(error_of("ra_deg,dec_deg,vmag\n").find("no stars"), std::string::npos);
  EXPECT_NE(error_of("ra_deg,dec_deg,vmag\n10,20,3\n10,95,3\n").find("line 3: declination"),
            std::string::npos);
  EXPECT_NE(error_of("ra_deg,dec_deg,vmag\n10,x,3\n").find("line 2: dec_deg \"x\" is not a number"),
            std::string::npos);
  EXPECT_NE(error_of("ra_deg,dec_deg,vmag\n10,20,nan\n").find("line 2: every value must be finite"),
            std::string::npos);
  EXPECT_NE(error_of("ra_deg,dec_deg,vmag\n10,20\n").find("line 2: expected 3 values"),
            std::string::npos);
  EXPECT_NE(error_of("# header\n 1.0 2.0 3.0 \"x\"\nbad\n", false).find("line 3: expected"),
            std::string::npos);
  try {
    read_star_csv(fs::temp_directory_path().string(), "stars.catalogue");
    FAIL() << "a directory was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  try {
    read_star_csv("/nonexistent/stars.csv", "stars.catalogue");
    FAIL() << "a missing file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stars.catalogue: cannot read"), std::string::npos);
  }
}

// eraPmat06 at 2026-03-21T00:00 turns J2000 directions by 0.3662 deg (ERFA, KNOWN_VALUES):
// the size of the frame change the star test makes.
TEST(Stars, ThePrecessionToDateTurnsTheSkyByItsKnownAngle) {
  const Mat3 p = gcrf_to_I(days_since_j2000(2026, 3, 21, 0, 0, 0));
  const double trace = p.col[0].x + p.col[1].y + p.col[2].z;
  EXPECT_NEAR(std::acos(0.5 * (trace - 1)) / kDeg, 0.3662, 5e-5);
}

}  // namespace
}  // namespace stplace
