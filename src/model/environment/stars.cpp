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

constexpr int kBands = 180;           // declination bands of 1 deg
constexpr double kSlack = 1e-9;       // rad: windows a little wide, so that rounding never
                                      // drops a candidate (the dot product decides)
constexpr std::uint32_t kFace = 512;  // cube-map cells per face edge (0.1-0.2 deg)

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

// The cube map of StarField::at_least: per cell 0 (no direction of it has m stars), 1
// (every one has), 2 (it depends: count), 3 (not worked out yet).
struct StarField::Cells {
  mutable std::vector<std::atomic<std::uint8_t>> state;  // filled from const at_least
  Cells() : state(6u * kFace * kFace) {
    for (auto& s : state) s.store(3, std::memory_order_relaxed);
  }
};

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

int StarField::count_within(Vec3 e, double r, double cos_r) const {
  if (r < 0) return 0;
  const double n = norm(e);
  const Vec3 u = (1.0 / n) * e;
  const double dec = std::asin(std::clamp(u.z, -1.0, 1.0));
  const double ra = wrap_ra(std::atan2(u.y, u.x));
  const int b0 = band_of(dec - r - kSlack), b1 = band_of(dec + r + kSlack);
  // The cone's extent in right ascension (the tangent meridians), or all of it round a pole.
  const bool all = std::abs(dec) + r + kSlack >= 0.5 * kPi;
  const double half_window =
      all ? kPi : std::asin(std::min(1.0, std::sin(r) / std::cos(dec))) + kSlack;
  int count = 0;
  const auto scan = [&](std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i)
      count += u.x * x_[i] + u.y * y_[i] + u.z * z_[i] >= cos_r;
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
  return count;
}

int StarField::count(Vec3 e_J) const {
  return count_within(e_J, half_angle_rad_, cos_half_);
}

const StarField::Cells& StarField::cells(int m) const {
  std::call_once(cells_once_[m - 1], [&] { cells_[m - 1] = std::make_unique<Cells>(); });
  return *cells_[m - 1];
}

bool StarField::at_least(Vec3 e, int m) const {
  if (m <= 0) return true;
  if (m > kMemoMinima) return count(e) >= m;
  // The cube-map cell of e: the face of its largest component, the gnomonic coordinates
  // of the other two (great circles are straight lines there, so a cell is a spherical
  // quadrilateral whose farthest point from its centre is a corner).
  const double ax = std::abs(e.x), ay = std::abs(e.y), az = std::abs(e.z);
  int face;
  double u, v;
  if (ax >= ay && ax >= az) {
    face = e.x > 0 ? 0 : 1, u = e.y / ax, v = e.z / ax;
  } else if (ay >= az) {
    face = e.y > 0 ? 2 : 3, u = e.x / ay, v = e.z / ay;
  } else {
    face = e.z > 0 ? 4 : 5, u = e.x / az, v = e.y / az;
  }
  const auto cell = [](double w) {
    return std::min(kFace - 1, static_cast<std::uint32_t>(std::max(0.0, (w + 1) * 0.5 * kFace)));
  };
  const std::uint32_t i = cell(u), j = cell(v);
  std::atomic<std::uint8_t>& slot =
      cells(m).state[(static_cast<std::size_t>(face) * kFace + i) * kFace + j];
  std::uint8_t state = slot.load(std::memory_order_relaxed);
  if (state == 3) {
    const auto point = [&](double a, double b) {
      const double s = face % 2 ? -1.0 : 1.0;
      return normalized(face < 2 ? Vec3{s, a, b} : face < 4 ? Vec3{a, s, b} : Vec3{a, b, s});
    };
    const double u0 = -1 + 2.0 * i / kFace, u1 = -1 + 2.0 * (i + 1) / kFace;
    const double v0 = -1 + 2.0 * j / kFace, v1 = -1 + 2.0 * (j + 1) / kFace;
    const Vec3 centre = point(0.5 * (u0 + u1), 0.5 * (v0 + v1));
    double rho = 0;
    for (const Vec3& c : {point(u0, v0), point(u0, v1), point(u1, v0), point(u1, v1)})
      rho = std::max(rho, std::atan2(norm(cross(c, centre)), dot(c, centre)));
    rho += kSlack;
    const double inner = half_angle_rad_ - rho, outer = half_angle_rad_ + rho;
    state = count_within(centre, inner, std::cos(inner)) >= m  ? 1
            : count_within(centre, outer, std::cos(outer)) < m ? 0
                                                               : 2;
    slot.store(state, std::memory_order_relaxed);
  }
  return state == 2 ? count(e) >= m : state == 1;
}

}  // namespace stplace
