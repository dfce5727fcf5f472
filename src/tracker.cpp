#include "stplace/tracker.hpp"

#include "tracker_kernels.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace stplace {

using kernels::MapTile;
using kernels::tracker_scalar;

SimdPath best_simd_path() {
#if defined(__x86_64__) || defined(__i386__)
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("popcnt"))
    return SimdPath::avx512;
  if (__builtin_cpu_supports("avx2")) return SimdPath::avx2;
#endif
#if defined(__SSE2__)
  return SimdPath::sse2;
#else
  return SimdPath::scalar;
#endif
}

namespace {

std::atomic<SimdPath> g_simd_path{best_simd_path()};

bool use_sse2() {
#if defined(__SSE2__)
  return g_simd_path.load(std::memory_order_relaxed) != SimdPath::scalar;
#else
  return false;
#endif
}

bool use_avx2() {  // avx512 machines run the AVX2 kernels that have no AVX-512 form
  return g_simd_path.load(std::memory_order_relaxed) >= SimdPath::avx2;
}

bool use_avx512() {
  return g_simd_path.load(std::memory_order_relaxed) == SimdPath::avx512;
}

}  // namespace

SimdPath simd_path() {
  return g_simd_path.load();
}

SimdPath set_simd_path(SimdPath wanted) {
  const SimdPath best = best_simd_path();
  g_simd_path = static_cast<int>(wanted) <= static_cast<int>(best) ? wanted : best;
  return g_simd_path.load();
}

std::string_view simd_path_name(SimdPath path) {
  switch (path) {
    case SimdPath::scalar:
      return "scalar";
    case SimdPath::sse2:
      return "sse2";
    case SimdPath::avx2:
      return "avx2";
    case SimdPath::avx512:
      return "avx512";
  }
  return "scalar";
}

TrackerTest::TrackerTest(const Tracker& t, double earth_radius_m)
    : ex(static_cast<float>(t.boresight_B.x)),
      ey(static_cast<float>(t.boresight_B.y)),
      ez(static_cast<float>(t.boresight_B.z)),
      cos_sun(static_cast<float>(std::cos(t.sun_half_angle_rad))),
      cos_extra(static_cast<float>(std::cos(t.earth_extra_rad))),
      sin_extra(static_cast<float>(std::sin(t.earth_extra_rad))),
      limb_radius(static_cast<float>(earth_radius_m + t.atmosphere_m)) {}

PlacementTests::PlacementTests(std::span<const Tracker> trackers, double earth_radius_m) {
  tests.reserve(trackers.size());
  for (const Tracker& t : trackers) {
    tests.emplace_back(t, earth_radius_m);
    const std::size_t i = tests.size() - 1;
    limit_as_previous.push_back(i > 0 && tests[i].limb_radius == tests[i - 1].limb_radius &&
                                tests[i].cos_extra == tests[i - 1].cos_extra &&
                                tests[i].sin_extra == tests[i - 1].sin_extra);
  }
}

Vec3 boresight_from_az_el(double az, double el) {
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}

void az_el_from_boresight(Vec3 e, double& az, double& el) {
  az = std::atan2(e.y, e.x);
  el = std::atan2(-e.z, std::hypot(e.x, e.y));
}

namespace {

template <bool kCauses>
TrackerCounts tracker_kernel(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                             const Tracker& tracker, double earth_radius_m, std::uint8_t* sky_out,
                             std::uint8_t* cause_out) {
  const TrackerTest c(tracker, earth_radius_m);
  TrackerCounts counts;
  std::size_t k = begin;
#if defined(__SSE2__)
  // Four steps a lane-parallel iteration (SSE2 is part of every x86-64).
  const __m128 ex = _mm_set1_ps(c.ex), ey = _mm_set1_ps(c.ey), ez = _mm_set1_ps(c.ez);
  const __m128 cos_sun = _mm_set1_ps(c.cos_sun), cos_extra = _mm_set1_ps(c.cos_extra);
  const __m128 sin_extra = _mm_set1_ps(c.sin_extra), limb = _mm_set1_ps(c.limb_radius);
  const __m128 one = _mm_set1_ps(1.0f), zero = _mm_setzero_ps();
  const __m128i one_i = _mm_set1_epi32(1), zero_i = _mm_setzero_si128();
  __m128i sun_n = zero_i, earth_n = zero_i, sky_n = zero_i;  // per-lane counts, < 2^31 steps
  for (const bool sse2 = use_sse2(); sse2 && k + 4 <= end; k += 4) {
    const __m128 to_sun = _mm_add_ps(_mm_add_ps(_mm_mul_ps(ex, _mm_loadu_ps(&h.sun_x[k])),
                                                _mm_mul_ps(ey, _mm_loadu_ps(&h.sun_y[k]))),
                                     _mm_mul_ps(ez, _mm_loadu_ps(&h.sun_z[k])));
    const __m128 to_nadir = _mm_add_ps(_mm_add_ps(_mm_mul_ps(ex, _mm_loadu_ps(&h.nadir_x[k])),
                                                  _mm_mul_ps(ey, _mm_loadu_ps(&h.nadir_y[k]))),
                                       _mm_mul_ps(ez, _mm_loadu_ps(&h.nadir_z[k])));
    // min(x, 1) and max(y, 0) pick the same operand as std::min(1, x) and std::max(0, y).
    const __m128 sin_rho = _mm_min_ps(_mm_mul_ps(limb, _mm_loadu_ps(&h.inv_radius_per_m[k])), one);
    const __m128 cos_rho =
        _mm_sqrt_ps(_mm_max_ps(_mm_sub_ps(one, _mm_mul_ps(sin_rho, sin_rho)), zero));
    const __m128 cos_limit =
        _mm_sub_ps(_mm_mul_ps(cos_rho, cos_extra), _mm_mul_ps(sin_rho, sin_extra));
    std::int32_t can_blind_bytes;
    std::memcpy(&can_blind_bytes, &h.sun_can_blind[k], 4);
    const __m128i can_blind = _mm_unpacklo_epi16(
        _mm_unpacklo_epi8(_mm_cvtsi32_si128(can_blind_bytes), zero_i), zero_i);  // 0/1 a lane
    const __m128i blinded =
        _mm_and_si128(_mm_castps_si128(_mm_cmpge_ps(to_sun, cos_sun)), can_blind);
    const __m128i blocked =
        _mm_and_si128(_mm_castps_si128(_mm_cmpgt_ps(to_nadir, cos_limit)), one_i);
    const __m128i clear = _mm_xor_si128(_mm_or_si128(blinded, blocked), one_i);
    sun_n = _mm_add_epi32(sun_n, blinded);
    earth_n = _mm_add_epi32(earth_n, blocked);
    sky_n = _mm_add_epi32(sky_n, clear);
    const __m128i clear_bytes = _mm_packus_epi16(_mm_packs_epi32(clear, zero_i), zero_i);
    const std::int32_t clear4 = _mm_cvtsi128_si32(clear_bytes);
    std::memcpy(&sky_out[k - begin], &clear4, 4);
    if constexpr (kCauses) {
      const __m128i cause = _mm_or_si128(blinded, _mm_slli_epi32(blocked, 1));
      const std::int32_t cause4 =
          _mm_cvtsi128_si32(_mm_packus_epi16(_mm_packs_epi32(cause, zero_i), zero_i));
      std::memcpy(&cause_out[k - begin], &cause4, 4);
    }
  }
  std::int32_t lanes[4];
  _mm_storeu_si128(reinterpret_cast<__m128i*>(lanes), sun_n);
  for (std::int32_t v : lanes) counts.sun += static_cast<std::uint64_t>(v);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(lanes), earth_n);
  for (std::int32_t v : lanes) counts.earth += static_cast<std::uint64_t>(v);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(lanes), sky_n);
  for (std::int32_t v : lanes) counts.sky += static_cast<std::uint64_t>(v);
#endif
  tracker_scalar<kCauses>(h, k, end, c, sky_out + (k - begin),
                          cause_out ? cause_out + (k - begin) : nullptr, counts);
  return counts;
}

}  // namespace

TrackerCounts evaluate_tracker(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                               const Tracker& tracker, double earth_radius_m, std::uint8_t* sky_out,
                               std::uint8_t* cause_out) {
  if (cause_out)
    return tracker_kernel<true>(h, begin, end, tracker, earth_radius_m, sky_out, cause_out);
  return tracker_kernel<false>(h, begin, end, tracker, earth_radius_m, sky_out, nullptr);
}

TrackerCounts evaluate_tracker(const AttitudeHistory& h, const Tracker& tracker,
                               double earth_radius_m, std::uint8_t* sky_out,
                               std::uint8_t* cause_out) {
  TrackerCounts total;
  std::uint8_t scratch[kTileSteps];
  for (std::size_t begin = 0; begin < h.steps; begin += kTileSteps) {
    const std::size_t end = std::min(h.steps, begin + kTileSteps);
    const TrackerCounts c = evaluate_tracker(h, begin, end, tracker, earth_radius_m,
                                             sky_out ? sky_out + begin : scratch,
                                             cause_out ? cause_out + begin : nullptr);
    total.sky += c.sky;
    total.sun += c.sun;
    total.earth += c.earth;
  }
  return total;
}

void set_at_least_bits(const std::uint8_t* coverage, std::size_t from, std::size_t to,
                       std::size_t T, std::uint64_t* at_least) {
  for (std::size_t m = 1; m <= T; ++m) {
    std::uint64_t* row = at_least + (m - 1) * kTileWords;
    std::size_t j = from;
#if defined(__SSE2__)
    if (use_sse2()) {
      for (; j < to && j % 16 != 0; ++j) row[j / 64] |= std::uint64_t{coverage[j] >= m} << (j % 64);
      const __m128i below = _mm_set1_epi8(static_cast<char>(m - 1));
      for (; j + 16 <= to; j += 16) {  // c >= m, unsigned: max(c, m - 1) != m - 1
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(coverage + j));
        const auto out = static_cast<std::uint32_t>(
            _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, below), below)));
        row[j / 64] |= static_cast<std::uint64_t>(~out & 0xFFFFu) << (j % 64);
      }
    }
#endif
    for (; j < to; ++j) row[j / 64] |= std::uint64_t{coverage[j] >= m} << (j % 64);
  }
}

void evaluate_trackers(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                       const PlacementTests& placement, std::uint8_t* coverage,
                       TrackerCounts* counts, bool sky_only, std::uint64_t* at_least) {
  const std::vector<TrackerTest>& tests = placement.tests;
  const std::vector<std::uint8_t>& limit_as_previous = placement.limit_as_previous;
  const std::size_t T = tests.size();
  if (at_least) std::fill(at_least, at_least + T * kTileWords, std::uint64_t{0});
  if (use_avx2()) {
    if (use_avx512())
      kernels::trackers_avx512(h, begin, end, tests.data(), limit_as_previous.data(), T, coverage,
                               counts, sky_only, at_least);
    else
      kernels::trackers_avx2(h, begin, end, tests.data(), limit_as_previous.data(), T, coverage,
                             counts, sky_only, at_least);
    return;
  }
  std::size_t k = begin;
#if defined(__SSE2__)
  struct Lanes {
    __m128 ex, ey, ez, cos_sun, cos_extra, sin_extra, limb;
    __m128i sun_n, earth_n, sky_n;
  };
  std::vector<Lanes> lanes(T);
  for (std::size_t t = 0; t < T; ++t) {
    const TrackerTest& c = tests[t];
    lanes[t] = {_mm_set1_ps(c.ex),          _mm_set1_ps(c.ey),        _mm_set1_ps(c.ez),
                _mm_set1_ps(c.cos_sun),     _mm_set1_ps(c.cos_extra), _mm_set1_ps(c.sin_extra),
                _mm_set1_ps(c.limb_radius), _mm_setzero_si128(),      _mm_setzero_si128(),
                _mm_setzero_si128()};
  }
  const __m128 one = _mm_set1_ps(1.0f), zero = _mm_setzero_ps();
  const __m128i one_i = _mm_set1_epi32(1), zero_i = _mm_setzero_si128();
  for (const bool sse2 = use_sse2(); sse2 && k + 4 <= end; k += 4) {
    // The step data are loaded once for every tracker: one pass over memory.
    const __m128 sx = _mm_loadu_ps(&h.sun_x[k]), sy = _mm_loadu_ps(&h.sun_y[k]);
    const __m128 sz = _mm_loadu_ps(&h.sun_z[k]), nx = _mm_loadu_ps(&h.nadir_x[k]);
    const __m128 ny = _mm_loadu_ps(&h.nadir_y[k]), nz = _mm_loadu_ps(&h.nadir_z[k]);
    const __m128 inv_r = _mm_loadu_ps(&h.inv_radius_per_m[k]);
    std::int32_t can_blind_bytes;
    std::memcpy(&can_blind_bytes, &h.sun_can_blind[k], 4);
    const __m128i can_blind =
        _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(can_blind_bytes), zero_i), zero_i);
    __m128i c_k = zero_i;
    __m128 cos_limit = zero;
    for (std::size_t t = 0; t < T; ++t) {
      Lanes& L = lanes[t];
      if (!limit_as_previous[t]) {  // the same operations as tracker_kernel's, lane by lane
        const __m128 sin_rho = _mm_min_ps(_mm_mul_ps(L.limb, inv_r), one);
        const __m128 cos_rho =
            _mm_sqrt_ps(_mm_max_ps(_mm_sub_ps(one, _mm_mul_ps(sin_rho, sin_rho)), zero));
        cos_limit = _mm_sub_ps(_mm_mul_ps(cos_rho, L.cos_extra), _mm_mul_ps(sin_rho, L.sin_extra));
      }
      const __m128 to_sun =
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(L.ex, sx), _mm_mul_ps(L.ey, sy)), _mm_mul_ps(L.ez, sz));
      const __m128 to_nadir =
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(L.ex, nx), _mm_mul_ps(L.ey, ny)), _mm_mul_ps(L.ez, nz));
      const __m128i blinded =
          _mm_and_si128(_mm_castps_si128(_mm_cmpge_ps(to_sun, L.cos_sun)), can_blind);
      const __m128i blocked =
          _mm_and_si128(_mm_castps_si128(_mm_cmpgt_ps(to_nadir, cos_limit)), one_i);
      const __m128i clear = _mm_xor_si128(_mm_or_si128(blinded, blocked), one_i);
      L.sun_n = _mm_add_epi32(L.sun_n, blinded);
      L.earth_n = _mm_add_epi32(L.earth_n, blocked);
      L.sky_n = _mm_add_epi32(L.sky_n, clear);
      c_k = _mm_add_epi32(c_k, clear);
    }
    const std::int32_t c4 =
        _mm_cvtsi128_si32(_mm_packus_epi16(_mm_packs_epi32(c_k, zero_i), zero_i));
    std::memcpy(&coverage[k - begin], &c4, 4);
  }
  for (std::size_t t = 0; t < T; ++t) {
    std::int32_t v[4];
    _mm_storeu_si128(reinterpret_cast<__m128i*>(v), lanes[t].sun_n);
    for (std::int32_t x : v) counts[t].sun += static_cast<std::uint64_t>(x);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(v), lanes[t].earth_n);
    for (std::int32_t x : v) counts[t].earth += static_cast<std::uint64_t>(x);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(v), lanes[t].sky_n);
    for (std::int32_t x : v) counts[t].sky += static_cast<std::uint64_t>(x);
  }
#endif
  for (; k < end; k += 4) {  // the tail (everything without SSE2), four steps at a time
    const std::size_t stop = std::min(end, k + 4);
    std::uint8_t flags[4];
    std::fill(coverage + (k - begin), coverage + (stop - begin), std::uint8_t{0});
    for (std::size_t t = 0; t < T; ++t) {
      tracker_scalar<false>(h, k, stop, tests[t], flags, nullptr, counts[t]);
      for (std::size_t j = k; j < stop; ++j)
        coverage[j - begin] = static_cast<std::uint8_t>(coverage[j - begin] + flags[j - k]);
    }
  }
  if (at_least) set_at_least_bits(coverage, 0, end - begin, T, at_least);
}

namespace {

#if defined(__SSE2__)
// The SSE2 map kernel's pieces: one direction's boresight in all lanes, four
// steps of a tile, and one direction's counts as sums of -1 masks (blinded,
// blocked, either, and clear within the gain mask).
struct DirectionLanes {
  __m128 x, y, z;
  DirectionLanes(float ex, float ey, float ez)
      : x(_mm_set1_ps(ex)), y(_mm_set1_ps(ey)), z(_mm_set1_ps(ez)) {}
};

struct TileLanes {
  __m128 sx, sy, sz, nx, ny, nz, limit, threshold;
  __m128i in_mask;
  TileLanes(const MapTile& t, std::size_t j, bool with_mask)
      : sx(_mm_load_ps(&t.sx[j])),
        sy(_mm_load_ps(&t.sy[j])),
        sz(_mm_load_ps(&t.sz[j])),
        nx(_mm_load_ps(&t.nx[j])),
        ny(_mm_load_ps(&t.ny[j])),
        nz(_mm_load_ps(&t.nz[j])),
        limit(_mm_load_ps(&t.cos_limit[j])),
        threshold(_mm_load_ps(&t.sun_threshold[j])),
        in_mask(with_mask ? _mm_load_si128(reinterpret_cast<const __m128i*>(&t.mask[j]))
                          : _mm_setzero_si128()) {}
};

struct DirectionSums {
  __m128i sun = _mm_setzero_si128(), earth = sun, blind = sun, masked = sun;

  template <bool kMasked>
  void add(const DirectionLanes& e, const TileLanes& s) {
    const __m128 to_sun =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(e.x, s.sx), _mm_mul_ps(e.y, s.sy)), _mm_mul_ps(e.z, s.sz));
    const __m128 to_nadir =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(e.x, s.nx), _mm_mul_ps(e.y, s.ny)), _mm_mul_ps(e.z, s.nz));
    const __m128i blinded = _mm_castps_si128(_mm_cmpge_ps(to_sun, s.threshold));
    const __m128i blocked = _mm_castps_si128(_mm_cmpgt_ps(to_nadir, s.limit));
    const __m128i either = _mm_or_si128(blinded, blocked);
    sun = _mm_sub_epi32(sun, blinded);
    earth = _mm_sub_epi32(earth, blocked);
    blind = _mm_sub_epi32(blind, either);
    if constexpr (kMasked) masked = _mm_sub_epi32(masked, _mm_andnot_si128(either, s.in_mask));
  }

  static std::uint32_t lane_sum(__m128i v) {
    std::int32_t x[4];
    _mm_storeu_si128(reinterpret_cast<__m128i*>(x), v);
    return static_cast<std::uint32_t>(x[0] + x[1] + x[2] + x[3]);
  }

  /// Adds the counts over a tile of `steps` steps to one direction's totals.
  void add_to(std::uint32_t steps, std::uint32_t& sky_total, std::uint32_t& sun_total,
              std::uint32_t& earth_total, std::uint32_t& masked_total) const {
    sun_total += lane_sum(sun);
    earth_total += lane_sum(earth);
    sky_total += steps - lane_sum(blind);
    masked_total += lane_sum(masked);
  }
};
#endif

template <bool kMasked>
void directions_kernel(const AttitudeHistory& h, const TrackerTest& c, std::span<const float> dir_x,
                       std::span<const float> dir_y, std::span<const float> dir_z,
                       const std::uint8_t* mask, std::uint32_t* sky, std::uint32_t* sun,
                       std::uint32_t* earth, std::uint32_t* masked) {
  const std::size_t D = dir_x.size();
  // Steps in lanes, directions two at a time in registers: each tile of the
  // history is read from L1 once per pair of directions, and the counts stay in
  // registers for the whole tile (compute-bound, not memory-bound).
  auto tile = std::make_unique<MapTile>();
  for (std::size_t begin = 0; begin < h.steps; begin += kTileSteps) {
    const std::size_t end = std::min(h.steps, begin + kTileSteps);
    tile->fill(h, begin, end, c, mask);
    const MapTile& t = *tile;
    const auto n = static_cast<std::uint32_t>(t.steps);
    if (use_avx512()) {
      kernels::directions_avx512(t, kMasked, dir_x.data(), dir_y.data(), dir_z.data(), D, sky, sun,
                                 earth, masked);
      continue;
    }
    if (use_avx2()) {
      kernels::directions_avx2(t, kMasked, dir_x.data(), dir_y.data(), dir_z.data(), D, sky, sun,
                               earth, masked);
      continue;
    }
    std::size_t d = 0;
#if defined(__SSE2__)
    for (const bool sse2 = use_sse2(); sse2 && d + 2 <= D; d += 2) {
      const DirectionLanes a(dir_x[d], dir_y[d], dir_z[d]);
      const DirectionLanes b(dir_x[d + 1], dir_y[d + 1], dir_z[d + 1]);
      DirectionSums a_sums, b_sums;
      for (std::size_t j = 0; j < t.padded; j += 4) {
        const TileLanes step(t, j, kMasked);
        a_sums.add<kMasked>(a, step);
        b_sums.add<kMasked>(b, step);
      }
      a_sums.add_to(n, sky[d], sun[d], earth[d], masked[d]);
      b_sums.add_to(n, sky[d + 1], sun[d + 1], earth[d + 1], masked[d + 1]);
    }
#endif
    for (; d < D; ++d) {  // the last odd direction (every direction without SSE2)
      const float ex = dir_x[d], ey = dir_y[d], ez = dir_z[d];
      std::uint32_t n_sun = 0, n_earth = 0, n_blind = 0, n_masked = 0;
      for (std::size_t j = 0; j < t.steps; ++j) {
        const float to_sun = ex * t.sx[j] + ey * t.sy[j] + ez * t.sz[j];
        const float to_nadir = ex * t.nx[j] + ey * t.ny[j] + ez * t.nz[j];
        const std::uint32_t blinded = to_sun >= t.sun_threshold[j];
        const std::uint32_t blocked = to_nadir > t.cos_limit[j];
        n_sun += blinded;
        n_earth += blocked;
        n_blind += blinded | blocked;
        n_masked += (1u ^ (blinded | blocked)) & static_cast<std::uint32_t>(t.mask[j] & 1);
      }
      sun[d] += n_sun, earth[d] += n_earth, sky[d] += n - n_blind, masked[d] += n_masked;
    }
  }
}

}  // namespace

void evaluate_directions(const AttitudeHistory& h, const Tracker& tracker, double earth_radius_m,
                         std::span<const float> dir_x, std::span<const float> dir_y,
                         std::span<const float> dir_z, const std::uint8_t* mask, std::uint32_t* sky,
                         std::uint32_t* sun, std::uint32_t* earth, std::uint32_t* masked) {
  const TrackerTest c(tracker, earth_radius_m);
  if (mask)
    directions_kernel<true>(h, c, dir_x, dir_y, dir_z, mask, sky, sun, earth, masked);
  else
    directions_kernel<false>(h, c, dir_x, dir_y, dir_z, mask, sky, sun, earth, masked);
}

}  // namespace stplace
