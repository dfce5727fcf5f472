#include "stplace/model/environment/moon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <memory>
#include <mutex>
#include <unordered_map>

#include <erfa.h>

#include "model/vector_clones.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/model/environment/sun.hpp"

namespace stplace {
namespace {

constexpr double kJ2000 = 2451545.0;

Vec3 rotate(const double m[3][3], const double v[3]) {
  return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
          m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
          m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}

}  // namespace

MoonState moon_state_I(double days_since_j2000, const double rbp[3][3]) {
  double pv[2][3];
  eraMoon98(kJ2000, days_since_j2000, pv);  // GCRS, au and au/day
  return {kAstronomicalUnit_m * rotate(rbp, pv[0]),
          (kAstronomicalUnit_m / kSecondsPerDay) * rotate(rbp, pv[1])};
}

MoonState moon_state_I(double days_since_j2000) {
  double rbp[3][3];
  eraPmat06(kJ2000, days_since_j2000, rbp);  // GCRS -> mean equator and equinox of date
  return moon_state_I(days_since_j2000, rbp);
}

double moon_illumination(Vec3 moon_I, Vec3 sun_I) {
  const double cos_psi = dot(moon_I, sun_I) / std::sqrt(dot(moon_I, moon_I) * dot(sun_I, sun_I));
  return (1.0 - std::clamp(cos_psi, -1.0, 1.0)) / 2.0;
}

namespace {

// The exact positions lie on one grid for the whole process: t = i * 3600 s after J2000
// (docs/model.md 11 allows exact positions 3600 s apart with interpolation between), 8 to a
// block with the precession matrix of the block's start (8 h: 50" a year turns it by
// 0.05"). A block is computed once and shared by every flight that crosses it: the
// replications of a run, the re-flights of the streaming evaluation, the maps and the
// figures, the design options of a study. The values depend on i alone, so the results
// do not depend on which thread computed a block first.
constexpr double kGrid_s = 3600;
constexpr std::int64_t kBlockSamples = 8;
constexpr std::size_t kMaxBlocks = 8192;  // 7.5 years of samples, 3 MB: then start again

struct Block {
  MoonState sample[kBlockSamples];
};

std::mutex cache_mutex;
std::unordered_map<std::int64_t, std::shared_ptr<const Block>> cache;

double grid_days(std::int64_t i) {
  return static_cast<double>(i) * (kGrid_s / kSecondsPerDay);
}

std::shared_ptr<const Block> block(std::int64_t b) {
  {
    const std::lock_guard<std::mutex> lock(cache_mutex);
    const auto it = cache.find(b);
    if (it != cache.end()) return it->second;
  }
  auto fresh = std::make_shared<Block>();
  double rbp[3][3];
  eraPmat06(kJ2000, grid_days(b * kBlockSamples), rbp);
  for (std::int64_t j = 0; j < kBlockSamples; ++j)
    fresh->sample[j] = moon_state_I(grid_days(b * kBlockSamples + j), rbp);
  const std::lock_guard<std::mutex> lock(cache_mutex);
  if (cache.size() >= kMaxBlocks) cache.clear();
  return cache.emplace(b, std::move(fresh)).first->second;  // another thread's, if first
}

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  return a / b - ((a % b != 0) && ((a < 0) != (b < 0)) ? 1 : 0);
}

}  // namespace

MoonTrack::MoonTrack(double epoch_days, double t0_s, double t1_s, const SunEphemeris& sun) {
  const double epoch_s = epoch_days * kSecondsPerDay;  // after J2000
  const auto first = static_cast<std::int64_t>(std::floor((epoch_s + t0_s) / kGrid_s));
  const auto last = static_cast<std::int64_t>(std::ceil((epoch_s + t1_s) / kGrid_s)) + 1;
  t0_s_ = static_cast<double>(first) * kGrid_s - epoch_s;
  per_sample_ = 1.0 / kGrid_s;
  std::vector<MoonState> samples;
  std::vector<double> illumination;
  std::shared_ptr<const Block> current;
  std::int64_t current_b = 0;
  for (std::int64_t i = first; i <= last; ++i) {
    const std::int64_t b = floor_div(i, kBlockSamples);
    if (!current || b != current_b) current = block(current_b = b);
    samples.push_back(current->sample[i - b * kBlockSamples]);
    illumination.push_back(moon_illumination(samples.back().r_m, sun.direction_I(grid_days(i))));
  }
  // The Hermite basis (h00 = 2u^3 - 3u^2 + 1, h10 = u^3 - 2u^2 + u, h01 = -2u^3 + 3u^2,
  // h11 = u^3 - u^2) gathered by powers of u.
  segments_.reserve(samples.size() - 1);
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const Vec3 p0 = samples[i].r_m, p1 = samples[i + 1].r_m;
    const Vec3 m0 = kGrid_s * samples[i].v_m_s, m1 = kGrid_s * samples[i + 1].v_m_s;
    segments_.push_back({p0, m0, 3.0 * (p1 - p0) - 2.0 * m0 - m1, 2.0 * (p0 - p1) + m0 + m1,
                         illumination[i], illumination[i + 1] - illumination[i]});
  }
}

namespace {
// One segment's cubic and line (c: c0, c1, c2, c3 by components, then k0 and dk) at n
// values of u: MoonTrack::at's operations, in a loop the compiler vectorises (the
// coefficients copied first: the outputs could otherwise overwrite them).
STPLACE_AVX2_CLONES
void evaluate_segment(const double (&coefficients)[14], const double* u, std::size_t n, double* x,
                      double* y, double* z, double* k) {
  double c[14];
  std::copy(std::begin(coefficients), std::end(coefficients), c);
#pragma GCC ivdep
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = c[0] + u[i] * (c[3] + u[i] * (c[6] + u[i] * c[9]));
    y[i] = c[1] + u[i] * (c[4] + u[i] * (c[7] + u[i] * c[10]));
    z[i] = c[2] + u[i] * (c[5] + u[i] * (c[8] + u[i] * c[11]));
    k[i] = c[12] + u[i] * c[13];
  }
}

// segment()'s look-up at n times: x = (t - t0) / 3600 s, the segment min(floor(x), last)
// (0 where x <= 0) as a double, exactly the integer segment() converts, and u = x - it.
STPLACE_AVX2_CLONES
void segments_at(const double* t_s, std::size_t n, double t0_s, double per_sample, double last,
                 double* index, double* u) {
  for (std::size_t i = 0; i < n; ++i) {
    const double x = (t_s[i] - t0_s) * per_sample;
    const double at = x > 0.0 ? std::min(std::floor(x), last) : 0.0;
    index[i] = at;
    u[i] = x - at;
  }
}
}  // namespace

void MoonTrack::at_many(const double* t_s, std::size_t n, double* x, double* y, double* z,
                        double* k) const {
  constexpr std::size_t kChunk = 64;
  double u[kChunk], index[kChunk];
  const auto last = static_cast<double>(segments_.size() - 1);
  for (std::size_t j0 = 0; j0 < n; j0 += kChunk) {
    const std::size_t m = std::min(kChunk, n - j0);
    segments_at(t_s + j0, m, t0_s_, per_sample_, last, index, u);
    for (std::size_t a = 0; a < m;) {  // each run of times in one segment
      std::size_t e = a + 1;
      while (e < m && index[e] == index[a]) ++e;
      const Segment& s = segments_[static_cast<std::size_t>(index[a])];
      const double c[14] = {s.c0.x, s.c0.y, s.c0.z, s.c1.x, s.c1.y, s.c1.z, s.c2.x,
                            s.c2.y, s.c2.z, s.c3.x, s.c3.y, s.c3.z, s.k0,   s.dk};
      evaluate_segment(c, u + a, e - a, x + j0 + a, y + j0 + a, z + j0 + a, k + j0 + a);
      a = e;
    }
  }
}

Vec3 MoonTrack::position_I_m(double t_s) const {
  Vec3 r;
  double k = 0;
  at(t_s, r, k);
  return r;
}

double MoonTrack::illumination(double t_s) const {
  Vec3 r;
  double k = 0;
  at(t_s, r, k);
  return k;
}

}  // namespace stplace
