// The star catalogue and the exact counts in a tracker's field (docs/model.md 21).
#include "stplace/model/environment/stars.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "stplace/core/error.hpp"
#include "stplace/model/constants.hpp"

namespace stplace {
namespace {

constexpr int kBands = 180;                    // declination bands of 1 deg
constexpr double kSlack = 1e-9;                // rad: windows a little wide, so that rounding never
                                               // drops a candidate (the dot product decides)
constexpr std::uint32_t kFace = kStarCells;    // cube-map cells per face edge (0.45-0.7 deg)
constexpr std::uint32_t kSub = kStarSubCells;  // sub-cells per cell edge
constexpr std::uint32_t kFine = kFace * kSub;

std::ifstream open_catalogue(const std::string& path, const std::string& key_path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(key_path, "\"" + path + "\" is a directory, expected a star catalogue file");
  std::ifstream in(path);
  if (!in)
    throw InputError(key_path,
                     "cannot read the star catalogue \"" + path + "\"" +
                         (path == kBsc5Path ? " (Debian's xplanet package ships it: apt-get "
                                              "install xplanet, or run scripts/deps)"
                                            : ""));
  return in;
}

[[noreturn]] void bad_row(const std::string& key_path, const std::string& path, std::size_t line,
                          const std::string& what) {
  throw InputError(key_path, path + " line " + std::to_string(line) + ": " + what);
}

void check_star(const CatalogueStar& s, double ra_deg, double dec_deg, const std::string& key_path,
                const std::string& path, std::size_t line) {
  if (!std::isfinite(ra_deg) || !std::isfinite(dec_deg) || !std::isfinite(s.vmag))
    bad_row(key_path, path, line, "every value must be finite");
  if (dec_deg < -90 || dec_deg > 90)
    bad_row(key_path, path, line,
            "declination " + std::to_string(dec_deg) + " deg is outside [-90, 90]");
  if (ra_deg < -360 || ra_deg > 720)
    bad_row(key_path, path, line,
            "right ascension " + std::to_string(ra_deg) + " deg is outside [0, 360)");
  if (s.vmag < -30 || s.vmag > 30)
    bad_row(key_path, path, line,
            "magnitude " + std::to_string(s.vmag) + " is not a visual magnitude");
}

double wrap_ra(double ra) {
  ra = std::fmod(ra, 2 * kPi);
  return ra < 0 ? ra + 2 * kPi : ra;
}

int band_of(double dec_rad) {
  return std::clamp(static_cast<int>(std::floor((dec_rad + 0.5 * kPi) / kDeg)), 0, kBands - 1);
}

}  // namespace

std::vector<CatalogueStar> read_bsc5(const std::string& path, const std::string& key_path) {
  std::ifstream in = open_catalogue(path, key_path);
  std::vector<CatalogueStar> stars;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream row(line);
    double dec_deg = 0, ra_h = 0;
    CatalogueStar s;
    if (!(row >> dec_deg >> ra_h >> s.vmag))
      bad_row(key_path, path, n, "expected \"Dec_deg RA_h V ...\", got \"" + line + "\"");
    check_star(s, 15 * ra_h, dec_deg, key_path, path, n);
    s.ra_rad = wrap_ra(15 * ra_h * kDeg);
    s.dec_rad = dec_deg * kDeg;
    stars.push_back(s);
  }
  if (stars.empty()) throw InputError(key_path, path + ": no stars in the catalogue");
  return stars;
}

std::vector<CatalogueStar> read_star_csv(const std::string& path, const std::string& key_path) {
  std::ifstream in = open_catalogue(path, key_path);
  std::string line;
  std::size_t n = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) {
      c.erase(0, c.find_first_not_of(" \t\r"));
      c.erase(c.find_last_not_of(" \t\r") + 1);
      header.push_back(c);
    }
  }
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(key_path, path + ": the header line must name ra_deg, dec_deg and vmag " +
                                     "(any order); " + name + " is missing");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ra_c = column("ra_deg"), dec_c = column("dec_deg"), v_c = column("vmag");
  std::vector<CatalogueStar> stars;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
    if (cells.size() < header.size())
      bad_row(key_path, path, n,
              "expected " + std::to_string(header.size()) + " values, got " +
                  std::to_string(cells.size()));
    const auto number = [&](std::size_t c) {
      try {
        std::size_t used = 0;
        const double v = std::stod(cells[c], &used);
        if (cells[c].find_first_not_of(" \t\r", used) != std::string::npos) throw std::exception();
        return v;
      } catch (const std::exception&) {
        bad_row(key_path, path, n, header[c] + " \"" + cells[c] + "\" is not a number");
      }
    };
    CatalogueStar s;
    const double ra_deg = number(ra_c), dec_deg = number(dec_c);
    s.vmag = number(v_c);
    check_star(s, ra_deg, dec_deg, key_path, path, n);
    s.ra_rad = wrap_ra(ra_deg * kDeg);
    s.dec_rad = dec_deg * kDeg;
    stars.push_back(s);
  }
  if (stars.empty()) throw InputError(key_path, path + ": no stars after the header line");
  return stars;
}

// The cube map of count and at_least: for each cell, the stars every direction of the cell
// has in its field (within fov / 2 - rho of the cell's centre, rho the centre's distance to
// the farthest corner) and the ring of those it may have (within fov / 2 + rho), which are
// the only ones a count tests.
struct StarField::Cells {
  std::vector<std::uint32_t> inner;  ///< per cell: the stars always in the field
  std::vector<std::uint32_t> first;  ///< per cell + 1: its ring's first star in `ring`
  std::vector<double> ring;          ///< the rings' stars, x, y, z after x, y, z (one line)
};

namespace {

// The cube-map cell of direction e (any length): the face of its largest component, the
// gnomonic coordinates of the other two, kFace cells along each. Great circles are straight
// lines there, so a cell is a spherical quadrilateral whose farthest point from its centre
// is a corner.
struct CubeCell {
  std::size_t cell;   ///< the cell, kFace x kFace a face
  std::uint32_t sub;  ///< the sub-cell inside it, kSub x kSub
};

// The fine grid's index of gnomonic coordinate w: kSub times the cell's, to the bit (the
// scalings by 0.5 kFace and 0.5 kFine are exact), so fine / kSub is the cell.
inline std::uint32_t fine_index(double w) {
  return std::min(kFine - 1, static_cast<std::uint32_t>(std::max(0.0, (w + 1) * 0.5 * kFine)));
}

inline CubeCell cube_cells(Vec3 e) {
  const double ax = std::abs(e.x), ay = std::abs(e.y), az = std::abs(e.z);
  int face;
  double u, v, inv;
  if (ax >= ay && ax >= az) {
    face = e.x > 0 ? 0 : 1, inv = 1 / ax, u = e.y * inv, v = e.z * inv;
  } else if (ay >= az) {
    face = e.y > 0 ? 2 : 3, inv = 1 / ay, u = e.x * inv, v = e.z * inv;
  } else {
    face = e.z > 0 ? 4 : 5, inv = 1 / az, u = e.x * inv, v = e.y * inv;
  }
  const std::uint32_t fu = fine_index(u), fv = fine_index(v);
  return {(static_cast<std::size_t>(face) * kFace + fu / kSub) * kFace + fv / kSub,
          (fu % kSub) * kSub + fv % kSub};
}

inline std::size_t cube_cell(Vec3 e) {
  return cube_cells(e).cell;
}

// Cell c's centre (unit) and the angular distance to its farthest corner, rad.
std::pair<Vec3, double> cell_cap(std::size_t c) {
  const int face = static_cast<int>(c / (kFace * kFace));
  const auto i = static_cast<std::uint32_t>(c / kFace % kFace),
             j = static_cast<std::uint32_t>(c % kFace);
  const auto point = [&](double a, double b) {
    const double s = face % 2 ? -1.0 : 1.0;
    return normalized(face < 2 ? Vec3{s, a, b} : face < 4 ? Vec3{a, s, b} : Vec3{a, b, s});
  };
  const double u0 = -1 + 2.0 * i / kFace, u1 = -1 + 2.0 * (i + 1) / kFace;
  const double v0 = -1 + 2.0 * j / kFace, v1 = -1 + 2.0 * (j + 1) / kFace;
  const Vec3 centre = point(0.5 * (u0 + u1), 0.5 * (v0 + v1));
  double rho = 0;
  for (const Vec3& corner : {point(u0, v0), point(u0, v1), point(u1, v0), point(u1, v1)})
    rho = std::max(rho, std::atan2(norm(cross(corner, centre)), dot(corner, centre)));
  return {centre, rho + kSlack};
}

// The point of face `face` at gnomonic coordinates (a, b), unit.
Vec3 face_point(int face, double a, double b) {
  const double s = face % 2 ? -1.0 : 1.0;
  return normalized(face < 2 ? Vec3{s, a, b} : face < 4 ? Vec3{a, s, b} : Vec3{a, b, s});
}

// A cap's thresholds for a field of half-angle r about any of its directions: a star with
// d . s >= cos(r - rho) from the cap's centre d is in every field, one with d . s <
// cos(r + rho) in none. From cos rho alone (the least dot product of the centre with the
// corners), by the angle sums, rho widened a little so that rounding stays on the safe side.
struct CapBounds {
  double always, never;
};
CapBounds cap_bounds(double cos_rho, double cos_r, double sin_r) {
  const double sin_rho = std::min(1.0, std::sqrt(std::max(0.0, 1 - cos_rho * cos_rho)) + 1e-9);
  const double c = std::sqrt(1 - sin_rho * sin_rho);
  // r - rho < 0: no star is always in (1.5 above every dot product).
  const double always = sin_r < sin_rho && cos_r > c ? 1.5 : cos_r * c + sin_r * sin_rho;
  return {always, cos_r * c - sin_r * sin_rho};
}

}  // namespace

StarField::StarField(const std::vector<CatalogueStar>& catalogue, double vmag_limit,
                     double half_angle_rad)
    : vmag_limit_(vmag_limit),
      half_angle_rad_(half_angle_rad),
      cos_half_(std::cos(half_angle_rad)) {
  for (const CatalogueStar& s : catalogue)
    if (s.vmag <= vmag_limit) kept_.push_back(s);
  std::vector<std::size_t> order(kept_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const int ba = band_of(kept_[a].dec_rad), bb = band_of(kept_[b].dec_rad);
    return ba != bb ? ba < bb : kept_[a].ra_rad < kept_[b].ra_rad;
  });
  band_first_.assign(kBands + 1, 0);
  for (std::size_t i : order) {
    const CatalogueStar& s = kept_[i];
    x_.push_back(std::cos(s.dec_rad) * std::cos(s.ra_rad));
    y_.push_back(std::cos(s.dec_rad) * std::sin(s.ra_rad));
    z_.push_back(std::sin(s.dec_rad));
    ra_.push_back(s.ra_rad);
    ++band_first_[static_cast<std::size_t>(band_of(s.dec_rad)) + 1];
  }
  for (int b = 0; b < kBands; ++b) band_first_[b + 1] += band_first_[b];
}

StarField::~StarField() = default;

template <class Visit>
void StarField::candidates(Vec3 e, double r, Visit&& visit) const {
  const Vec3 u = (1.0 / norm(e)) * e;
  const double dec = std::asin(std::clamp(u.z, -1.0, 1.0));
  const double ra = wrap_ra(std::atan2(u.y, u.x));
  const int b0 = band_of(dec - r - kSlack), b1 = band_of(dec + r + kSlack);
  // The cone's extent in right ascension (the tangent meridians), or all of it round a pole.
  const bool all = std::abs(dec) + r + kSlack >= 0.5 * kPi;
  const double half_window =
      all ? kPi : std::asin(std::min(1.0, std::sin(r) / std::cos(dec))) + kSlack;
  const auto scan = [&](std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i) visit(i);
  };
  for (int b = b0; b <= b1; ++b) {
    const std::size_t first = band_first_[b], last = band_first_[b + 1];
    if (all || half_window >= kPi) {
      scan(first, last);
      continue;
    }
    const auto begin = ra_.begin();
    const auto at = [&](double a) {
      return static_cast<std::size_t>(std::lower_bound(begin + first, begin + last, a) - begin);
    };
    const double lo = ra - half_window, hi = ra + half_window;
    if (lo < 0) {
      scan(first, at(hi));
      scan(at(lo + 2 * kPi), last);
    } else if (hi >= 2 * kPi) {
      scan(at(lo), last);
      scan(first, at(hi - 2 * kPi));
    } else {
      scan(at(lo), at(hi));
    }
  }
}

const StarField::Cells& StarField::cells() const {
  std::call_once(cells_once_, [&] {
    auto c = std::make_unique<Cells>();
    const std::size_t n = 6u * kFace * kFace;
    c->inner.resize(n);
    c->first.resize(n + 1);
    for (std::size_t cell = 0; cell < n; ++cell) {
      const std::pair<Vec3, double> cap = cell_cap(cell);
      const Vec3 centre = cap.first;  // not a structured binding: clang 14 cannot capture one
      const double rho = cap.second;
      const double inner = half_angle_rad_ - rho, outer = half_angle_rad_ + rho;
      const double cos_inner = std::cos(inner), cos_outer = std::cos(outer);
      std::uint32_t always = 0;
      candidates(centre, outer, [&](std::size_t k) {
        const double d = centre.x * x_[k] + centre.y * y_[k] + centre.z * z_[k];
        if (inner >= 0 && d >= cos_inner) {
          ++always;
        } else if (d >= cos_outer) {
          c->ring.insert(c->ring.end(), {x_[k], y_[k], z_[k]});
        }
      });
      c->inner[cell] = always;
      c->first[cell + 1] = static_cast<std::uint32_t>(c->ring.size() / 3);
    }
    cells_ = std::move(c);
  });
  return *cells_;
}

int StarField::count(Vec3 e_J) const {
  const Cells& c = cells();
  const std::size_t cell = cube_cell(e_J);
  const Vec3 u = (1.0 / norm(e_J)) * e_J;
  int n = static_cast<int>(c.inner[cell]);
  for (std::uint32_t k = c.first[cell]; k < c.first[cell + 1]; ++k)
    n += u.x * c.ring[3 * k] + u.y * c.ring[3 * k + 1] + u.z * c.ring[3 * k + 2] >= cos_half_;
  return n;
}

// Inlined into the verdicts' loop (a call a step costs 10 %).
[[gnu::always_inline]] inline bool StarField::ring_reaches(const Cells& c, std::size_t cell,
                                                           Vec3 e_J, int m) const {
  // count's dot products, stopped once the verdict is known either way.
  const Vec3 u = (1.0 / norm(e_J)) * e_J;
  int n = static_cast<int>(c.inner[cell]);
  auto left = static_cast<int>(c.first[cell + 1] - c.first[cell]);
  for (std::uint32_t k = c.first[cell]; n < m && left + n >= m; ++k, --left)
    n += u.x * c.ring[3 * k] + u.y * c.ring[3 * k + 1] + u.z * c.ring[3 * k + 2] >= cos_half_;
  return n >= m;
}

bool StarField::at_least(Vec3 e_J, int m) const {
  const Cells& c = cells();
  return ring_reaches(c, cube_cell(e_J), e_J, m);
}

// The sub-cells' verdicts for minimum m of one undecided cell (kSub x kSub bytes at
// `out`): each sub-cell's cap classifies the cell's ring stars again, against its own
// thresholds; its stars always in the field are the cell's and those of the ring within
// r - rho of its centre. 0 none of its directions has m stars, 1 all of them, 2 count.
void StarField::decide_sub_cells(const Cells& c, std::size_t cell, int m, std::uint8_t* out) const {
  const int face = static_cast<int>(cell / (kFace * kFace));
  const auto i = static_cast<std::uint32_t>(cell / kFace % kFace),
             j = static_cast<std::uint32_t>(cell % kFace);
  const auto at = [](std::uint32_t n) { return -1 + 2.0 * n / kFine; };
  Vec3 corner[kSub + 1][kSub + 1];
  for (std::uint32_t a = 0; a <= kSub; ++a)
    for (std::uint32_t b = 0; b <= kSub; ++b)
      corner[a][b] = face_point(face, at(i * kSub + a), at(j * kSub + b));
  const double cos_r = std::cos(half_angle_rad_), sin_r = std::sin(half_angle_rad_);
  const double* ring = c.ring.data() + 3 * static_cast<std::size_t>(c.first[cell]);
  const std::uint32_t ring_n = c.first[cell + 1] - c.first[cell];
  for (std::uint32_t a = 0; a < kSub; ++a)
    for (std::uint32_t b = 0; b < kSub; ++b) {
      const Vec3 centre = face_point(face, 0.5 * (at(i * kSub + a) + at(i * kSub + a + 1)),
                                     0.5 * (at(j * kSub + b) + at(j * kSub + b + 1)));
      const double cos_rho =
          std::min({dot(centre, corner[a][b]), dot(centre, corner[a + 1][b]),
                    dot(centre, corner[a][b + 1]), dot(centre, corner[a + 1][b + 1])});
      const CapBounds bound = cap_bounds(cos_rho, cos_r, sin_r);
      int always = static_cast<int>(c.inner[cell]), maybe = 0;
      for (std::uint32_t k = 0; k < ring_n; ++k) {
        const double d =
            centre.x * ring[3 * k] + centre.y * ring[3 * k + 1] + centre.z * ring[3 * k + 2];
        always += d >= bound.always;
        maybe += d < bound.always && d >= bound.never;
      }
      out[a * kSub + b] = always >= m ? 1 : always + maybe < m ? 0 : 2;
    }
}

const StarField::Decision& StarField::decided(int m) const {
  const Cells& c = cells();
  const std::size_t slot = static_cast<std::size_t>(std::min(m, kDecidedMinima)) - 1;
  std::call_once(decided_once_[slot], [&] {
    Decision d;
    // Slots 0 and 1: the sub-cells of a cell decided as a whole (0: none rich, 1: all).
    d.fine = {0, 0, 0x5555555555555555ULL, 0x5555555555555555ULL};  // all 0, all 1
    d.slot.resize(c.inner.size());
    for (std::size_t cell = 0; cell < d.slot.size(); ++cell) {
      const auto n = static_cast<int>(c.inner[cell]);
      const auto ring = static_cast<int>(c.first[cell + 1] - c.first[cell]);
      const int state = n >= m ? 1 : n + ring < m ? 0 : 2;
      d.slot[cell] = static_cast<std::uint32_t>(state == 2 ? d.fine.size() / 2
                                                           : static_cast<std::size_t>(state));
      if (state != 2) continue;
      std::uint8_t sub[kSub * kSub];
      decide_sub_cells(c, cell, m, sub);
      std::uint64_t word[2] = {0, 0};
      for (std::uint32_t i = 0; i < kSub * kSub; ++i)
        word[i / 32] |= std::uint64_t{sub[i]} << (2 * (i % 32));
      d.fine.insert(d.fine.end(), {word[0], word[1]});
    }
    decided_[slot] = std::move(d);
  });
  return decided_[slot];
}

void StarField::verdicts(const double* dcm, std::size_t stride, std::size_t steps, Vec3 e, int m,
                         std::uint8_t* rich) const {
  std::vector<std::uint32_t> cell(steps), sub(steps);
  for (std::size_t k = 0; k < steps; ++k) {
    const CubeCell at = cube_cells(j2000_direction(dcm + k, stride, e));
    cell[k] = static_cast<std::uint32_t>(at.cell), sub[k] = at.sub;
  }
  verdicts_in_cells(cell.data(), sub.data(), dcm, stride, steps, e, m, rich);
}

void StarField::verdicts_in_cells(const std::uint32_t* cell, const std::uint32_t* sub,
                                  const double* dcm, std::size_t stride, std::size_t steps, Vec3 e,
                                  int m, std::uint8_t* rich) const {
  if (m > kDecidedMinima || m <= 0) {  // no tables for this minimum: every step counted
    std::fill(rich, rich + steps, std::uint8_t{2});
    count_open(cell, dcm, stride, steps, e, m, rich);
    return;
  }
  const Decision& d = decided(m);
  // Two passes: the tables' verdicts for every step without a branch on them, then the
  // count for the few steps they leave (a branch a step on the table was mispredicted at
  // every fourth step).
  const std::uint64_t* fine = d.fine.data();
  const std::uint32_t* slot = d.slot.data();
  for (std::size_t k = 0; k < steps; ++k) {
    const std::uint64_t word = fine[2 * static_cast<std::size_t>(slot[cell[k]]) + sub[k] / 32];
    rich[k] = static_cast<std::uint8_t>((word >> (2 * (sub[k] % 32))) & 3u);
  }
  count_open(cell, dcm, stride, steps, e, m, rich);
}

StarField::Tables StarField::tables(int m) const {
  const Decision& d = decided(m);
  return {d.slot.data(), d.fine.data()};
}

void StarField::count_open(const std::uint32_t* cell, const double* dcm, std::size_t stride,
                           std::size_t steps, Vec3 e, int m, std::uint8_t* state) const {
  const Cells& c = cells();
  for (std::size_t k = 0; k < steps; ++k)
    if (state[k] == 2)
      state[k] = ring_reaches(c, cell[k], j2000_direction(dcm + k, stride, e), m) ? 1 : 0;
}

}  // namespace stplace
