#pragma once
// The stars a tracker matches (docs/model.md 21): a catalogue of J2000 positions and visual
// magnitudes, and for one tracker's cone and magnitude limit the exact count of the stars
// in its field about any direction. The count depends on the boresight in J2000 axes alone;
// the flight gives that attitude at every step (AttitudeHistory::star_dcm).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "stplace/model/vec3.hpp"

namespace stplace {

/// The Yale Bright Star Catalogue, 5th revised edition, as Debian's xplanet ships it.
inline constexpr const char* kBsc5Path = "/usr/share/xplanet/stars/BSC";

struct CatalogueStar {
  double ra_rad = 0, dec_rad = 0;  ///< J2000 equator and equinox
  double vmag = 0;                 ///< visual magnitude V
};

/// The xplanet BSC file: lines "Dec_deg RA_h V name BSN HD SAO", '#' comments and blank
/// lines skipped. Throws InputError at `key_path` naming the file and line of a bad row.
std::vector<CatalogueStar> read_bsc5(const std::string& path, const std::string& key_path);
/// A CSV file whose header names ra_deg, dec_deg and vmag in any order (other columns
/// ignored); at least one star; every value finite; dec in [-90, 90]. Throws InputError.
std::vector<CatalogueStar> read_star_csv(const std::string& path, const std::string& key_path);

/// One tracker's view of the catalogue: the stars with V <= its limit, counted in a cone of
/// half-angle fov / 2 about a direction in J2000 axes. Counts are exact: a star is in the
/// field when e . s >= cos(half-angle) in double precision. Thread-safe.
/// A body direction e_B in J2000 axes at one step: C_JB e_B, C_JB the step's 9 doubles
/// column after column, element r at c_jb[r * stride] (AttitudeHistory::star_dcm from the
/// step's element). The one expression every star count uses (the kernels' lanes repeat
/// it), so that the verdicts and the exact counts see the same e_J.
inline Vec3 j2000_direction(const double* c_jb, std::size_t stride, Vec3 e_B) {
  const auto at = [&](std::size_t r) { return c_jb[r * stride]; };
  return {e_B.x * at(0) + e_B.y * at(3) + e_B.z * at(6),
          e_B.x * at(1) + e_B.y * at(4) + e_B.z * at(7),
          e_B.x * at(2) + e_B.y * at(5) + e_B.z * at(8)};
}

/// The cube map of StarField (docs/model.md 21): kStarCells cells along each face's edge in
/// gnomonic coordinates, kStarSubCells sub-cells along each cell's. The cell of a direction
/// e: its face (the largest |component|, 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z), u and v the
/// other two (y, z; x, z; x, y) divided by that |component|, then for w = u and v the fine
/// index min(kStarCells kStarSubCells - 1, trunc(max(0, (w + 1) 0.5 kStarCells
/// kStarSubCells))); cell = (face kStarCells + fu / kStarSubCells) kStarCells + fv /
/// kStarSubCells, sub = (fu % kStarSubCells) kStarSubCells + fv % kStarSubCells.
inline constexpr std::uint32_t kStarCells = 128, kStarSubCells = 8;

class StarField {
 public:
  StarField(const std::vector<CatalogueStar>& catalogue, double vmag_limit, double half_angle_rad);
  ~StarField();

  /// The stars in the field about e_J (J2000 axes, any length): the stars a cube-map cell
  /// of directions always has, and a dot product with each of those it may have.
  int count(Vec3 e_J) const;
  /// Whether count(e_J) >= m, the same verdict, most often from the cell's numbers alone.
  bool at_least(Vec3 e_J, int m) const;
  /// at_least(e_J, m) for `steps` steps, rich[k] 1 or 0: e_J = C_JB e with C_JB step k's
  /// 9 doubles, element r at dcm[r * stride + k] (AttitudeHistory::star_dcm).
  void verdicts(const double* dcm, std::size_t stride, std::size_t steps, Vec3 e, int m,
                std::uint8_t* rich) const;
  /// The same with each step's cube-map cell and sub-cell of e_J given (what star_cells
  /// computes, in the kernels' lanes, to the bit): the tables' verdicts, and a count
  /// where they leave it open.
  /// The tables of the verdicts for minimum m (1 <= m <= kMaxTabledMinimum), for the
  /// kernels' look-ups: a cell's 8 x 8 sub-cells' states (0 star-poor, 1 rich, 2 count) are
  /// 2 bits each, sub-cell i at bits 2 (i % 32) of fine[2 slot[cell] + i / 32].
  struct Tables {
    const std::uint32_t* slot;
    const std::uint64_t* fine;
  };
  static constexpr int kMaxTabledMinimum = 16;
  Tables tables(int m) const;
  /// Where state[k] is 2 (the tables left it open), the count's verdict instead; e_J of step
  /// k from dcm as in verdicts, `cell` its cube-map cell.
  void count_open(const std::uint32_t* cell, const double* dcm, std::size_t stride,
                  std::size_t steps, Vec3 e, int m, std::uint8_t* state) const;
  void verdicts_in_cells(const std::uint32_t* cell, const std::uint32_t* sub, const double* dcm,
                         std::size_t stride, std::size_t steps, Vec3 e, int m,
                         std::uint8_t* rich) const;
  std::size_t stars() const { return x_.size(); }
  double half_angle_rad() const { return half_angle_rad_; }
  double vmag_limit() const { return vmag_limit_; }
  /// The stars kept, J2000 unit vectors with their magnitudes (the sky picture).
  std::vector<CatalogueStar> kept() const { return kept_; }

 private:
  /// Calls visit(i) for every star that may lie within angle r of e (the declination bands
  /// within r, and in each the right-ascension window a cone of r can reach), others too.
  template <class Visit>
  void candidates(Vec3 e, double r, Visit&& visit) const;
  struct Cells;
  /// The cube map, made at the first count.
  const Cells& cells() const;
  /// Whether the ring of `cell` brings its stars always in the field up to m about e_J:
  /// its stars tested until the count reaches m or no longer can.
  bool ring_reaches(const Cells& c, std::size_t cell, Vec3 e_J, int m) const;

  double vmag_limit_, half_angle_rad_, cos_half_;
  std::vector<CatalogueStar> kept_;
  std::vector<double> x_, y_, z_;        ///< by band, then right ascension
  std::vector<double> ra_;               ///< [0, 2 pi), the same order
  std::vector<std::size_t> band_first_;  ///< band b's stars: [band_first_[b], band_first_[b + 1])
  /// For minimum m, each cube-map cell's 8 x 8 sub-cells: 0 no direction has m stars, 1
  /// every one has, 2 left to count, 2 bits each (sub-cell i at bits 2 (i % 32) of word
  /// i / 32 of its block of two). `slot[cell]` is the cell's block in `fine`: 0 and 1 for a
  /// cell decided as a whole (all 0, all 1), its own for a cell left undecided. 2 bits and
  /// 32-bit slots keep the tables of a 10-degree field (0.8 MB) in L2.
  struct Decision {
    std::vector<std::uint32_t> slot;
    std::vector<std::uint64_t> fine;
  };
  const Decision& decided(int m) const;
  void decide_sub_cells(const Cells& c, std::size_t cell, int m, std::uint8_t* out) const;
  static constexpr int kDecidedMinima = kMaxTabledMinimum;  ///< decided(m) kept up to this
  mutable std::unique_ptr<Cells> cells_;
  mutable std::once_flag cells_once_;
  mutable Decision decided_[kDecidedMinima];
  mutable std::once_flag decided_once_[kDecidedMinima];
};

}  // namespace stplace
