// The AVX2 and AVX-512 variants of the tracker kernels: eight and sixteen
// steps a lane-parallel iteration instead of SSE2's four. Only these functions
// are compiled for those instruction sets (the target attribute, not a flag on
// the file), so nothing else in the program can pick up their instructions;
// they run only where the CPU reports them (simd_path()). The operations are
// those of tracker_scalar, in the same order and without FMA, so they decide
// every step exactly as it does.
#include "tracker_kernels.hpp"

#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>

namespace stplace::kernels {

constexpr std::size_t kPrefetchSteps = 512;  ///< 2 KiB ahead in each float array

// The hardware prefetcher alone leaves the fused kernels waiting on memory:
// they ask for the cache line of step k + kPrefetchSteps of every array (call
// once per 16 steps; k % 16 == 0). On a history far larger than the caches
// this is worth about 1.25x (docs/performance.md).
inline void prefetch_ahead(const AttitudeHistory& h, std::size_t k) {
  const std::size_t p = k + kPrefetchSteps;
  if (p + 16 > h.steps) return;
  for (const float* a : {&h.sun_x[p], &h.sun_y[p], &h.sun_z[p], &h.nadir_x[p], &h.nadir_y[p],
                         &h.nadir_z[p], &h.inv_radius_per_m[p]})
    _mm_prefetch(reinterpret_cast<const char*>(a), _MM_HINT_T0);
  if (p % 64 == 0) _mm_prefetch(reinterpret_cast<const char*>(&h.sun_can_blind[p]), _MM_HINT_T0);
}

__attribute__((target("avx2"))) void trackers_avx2(const AttitudeHistory& h, std::size_t begin,
                                                   std::size_t end, const TrackerTest* tests,
                                                   const std::uint8_t* limit_as_previous,
                                                   std::size_t T, std::uint8_t* coverage,
                                                   TrackerCounts* counts, bool sky_only,
                                                   std::uint64_t* at_least) {
  // Per-tracker lane counts (sun, earth, sky) live in L1; the step data are
  // loaded once for all trackers.
  constexpr std::size_t kMaxAtOnce = 64;
  alignas(32) std::int32_t acc[kMaxAtOnce][3][8] = {};
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256i one_i = _mm256_set1_epi32(1), zero_i = _mm256_setzero_si256();
  const std::size_t n_t = T < kMaxAtOnce ? T : kMaxAtOnce;  // the loader allows at most 64
  std::size_t k = begin;
  for (; k + 8 <= end; k += 8) {
    if (k % 16 == 0) prefetch_ahead(h, k);
    const __m256 sx = _mm256_loadu_ps(&h.sun_x[k]), sy = _mm256_loadu_ps(&h.sun_y[k]);
    const __m256 sz = _mm256_loadu_ps(&h.sun_z[k]), nx = _mm256_loadu_ps(&h.nadir_x[k]);
    const __m256 ny = _mm256_loadu_ps(&h.nadir_y[k]), nz = _mm256_loadu_ps(&h.nadir_z[k]);
    const __m256 inv_r = _mm256_loadu_ps(&h.inv_radius_per_m[k]);
    const __m256i can_blind = _mm256_cvtepu8_epi32(
        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(&h.sun_can_blind[k])));
    __m256i c_k = zero_i;
    __m256 cos_limit = zero;
    for (std::size_t t = 0; t < n_t; ++t) {
      const TrackerTest& c = tests[t];
      if (!limit_as_previous[t]) {
        const __m256 sin_rho =
            _mm256_min_ps(_mm256_mul_ps(_mm256_set1_ps(c.limb_radius), inv_r), one);
        const __m256 cos_rho = _mm256_sqrt_ps(
            _mm256_max_ps(_mm256_sub_ps(one, _mm256_mul_ps(sin_rho, sin_rho)), zero));
        cos_limit = _mm256_sub_ps(_mm256_mul_ps(cos_rho, _mm256_set1_ps(c.cos_extra)),
                                  _mm256_mul_ps(sin_rho, _mm256_set1_ps(c.sin_extra)));
      }
      const __m256 ex = _mm256_set1_ps(c.ex), ey = _mm256_set1_ps(c.ey), ez = _mm256_set1_ps(c.ez);
      const __m256 to_sun = _mm256_add_ps(
          _mm256_add_ps(_mm256_mul_ps(ex, sx), _mm256_mul_ps(ey, sy)), _mm256_mul_ps(ez, sz));
      const __m256 to_nadir = _mm256_add_ps(
          _mm256_add_ps(_mm256_mul_ps(ex, nx), _mm256_mul_ps(ey, ny)), _mm256_mul_ps(ez, nz));
      const __m256i blinded = _mm256_and_si256(
          _mm256_castps_si256(_mm256_cmp_ps(to_sun, _mm256_set1_ps(c.cos_sun), _CMP_GE_OQ)),
          can_blind);
      const __m256i blocked = _mm256_and_si256(
          _mm256_castps_si256(_mm256_cmp_ps(to_nadir, cos_limit, _CMP_GT_OQ)), one_i);
      const __m256i clear = _mm256_xor_si256(_mm256_or_si256(blinded, blocked), one_i);
      __m256i* a = reinterpret_cast<__m256i*>(acc[t]);
      if (!sky_only) {
        _mm256_store_si256(a + 0, _mm256_add_epi32(_mm256_load_si256(a + 0), blinded));
        _mm256_store_si256(a + 1, _mm256_add_epi32(_mm256_load_si256(a + 1), blocked));
      }
      _mm256_store_si256(a + 2, _mm256_add_epi32(_mm256_load_si256(a + 2), clear));
      c_k = _mm256_add_epi32(c_k, clear);
    }
    // Eight c_k as bytes.
    const __m128i c16 =
        _mm_packs_epi32(_mm256_castsi256_si128(c_k), _mm256_extracti128_si256(c_k, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(&coverage[k - begin]), _mm_packus_epi16(c16, c16));
    if (at_least)  // eight bits of each row: c_k > m - 1 (bytes of a word little-endian, as on x86)
      for (std::size_t m = 0; m < n_t; ++m) {
        const auto bits = static_cast<std::uint8_t>(_mm256_movemask_ps(
            _mm256_castsi256_ps(_mm256_cmpgt_epi32(c_k, _mm256_set1_epi32(static_cast<int>(m))))));
        std::memcpy(reinterpret_cast<unsigned char*>(at_least + m * kTileWords) + (k - begin) / 8,
                    &bits, 1);
      }
  }
  for (std::size_t t = 0; t < n_t; ++t)
    for (int j = 0; j < 8; ++j) {
      counts[t].sun += static_cast<std::uint64_t>(acc[t][0][j]);
      counts[t].earth += static_cast<std::uint64_t>(acc[t][1][j]);
      counts[t].sky += static_cast<std::uint64_t>(acc[t][2][j]);
    }
  fused_tail(h, begin, k, end, tests, n_t, coverage, counts, at_least);
}

namespace {

// Counts of one direction over a tile, as sums of -1 masks.
struct DirectionSums {
  __m256i sun, earth, blind, masked;
};

__attribute__((target("avx2"))) inline void add_direction(const MapTile& t, std::size_t j, __m256 x,
                                                          __m256 y, __m256 z, bool with_mask,
                                                          DirectionSums& a) {
  const __m256 to_sun = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(x, _mm256_load_ps(&t.sx[j])),
                                                    _mm256_mul_ps(y, _mm256_load_ps(&t.sy[j]))),
                                      _mm256_mul_ps(z, _mm256_load_ps(&t.sz[j])));
  const __m256 to_nadir = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(x, _mm256_load_ps(&t.nx[j])),
                                                      _mm256_mul_ps(y, _mm256_load_ps(&t.ny[j]))),
                                        _mm256_mul_ps(z, _mm256_load_ps(&t.nz[j])));
  const __m256i blinded =
      _mm256_castps_si256(_mm256_cmp_ps(to_sun, _mm256_load_ps(&t.sun_threshold[j]), _CMP_GE_OQ));
  const __m256i blocked =
      _mm256_castps_si256(_mm256_cmp_ps(to_nadir, _mm256_load_ps(&t.cos_limit[j]), _CMP_GT_OQ));
  const __m256i blind = _mm256_or_si256(blinded, blocked);
  a.sun = _mm256_sub_epi32(a.sun, blinded);
  a.earth = _mm256_sub_epi32(a.earth, blocked);
  a.blind = _mm256_sub_epi32(a.blind, blind);
  if (with_mask)
    a.masked = _mm256_sub_epi32(
        a.masked, _mm256_andnot_si256(
                      blind, _mm256_load_si256(reinterpret_cast<const __m256i*>(&t.mask[j]))));
}

__attribute__((target("avx2"))) inline std::uint32_t lane_sum(__m256i v) {
  alignas(32) std::int32_t x[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(x), v);
  std::int32_t s = 0;
  for (std::int32_t e : x) s += e;
  return static_cast<std::uint32_t>(s);
}

}  // namespace

__attribute__((target("avx2"))) void directions_avx2(const MapTile& t, bool with_mask,
                                                     const float* dir_x, const float* dir_y,
                                                     const float* dir_z, std::size_t D,
                                                     std::uint32_t* sky, std::uint32_t* sun,
                                                     std::uint32_t* earth, std::uint32_t* masked) {
  const auto n = static_cast<std::uint32_t>(t.steps);
  // Two directions at a time in registers; the padding steps neither blind nor block.
  for (std::size_t d = 0; d < D; d += 2) {
    const std::size_t e = d + 1 < D ? d + 1 : d;  // an odd last direction is done twice, kept once
    const __m256 ax = _mm256_set1_ps(dir_x[d]), ay = _mm256_set1_ps(dir_y[d]);
    const __m256 az = _mm256_set1_ps(dir_z[d]);
    const __m256 bx = _mm256_set1_ps(dir_x[e]), by = _mm256_set1_ps(dir_y[e]);
    const __m256 bz = _mm256_set1_ps(dir_z[e]);
    const __m256i z = _mm256_setzero_si256();
    DirectionSums a{z, z, z, z}, b{z, z, z, z};
    for (std::size_t j = 0; j < t.padded; j += 8) {
      add_direction(t, j, ax, ay, az, with_mask, a);
      add_direction(t, j, bx, by, bz, with_mask, b);
    }
    sun[d] += lane_sum(a.sun), earth[d] += lane_sum(a.earth);
    sky[d] += n - lane_sum(a.blind), masked[d] += lane_sum(a.masked);
    if (e != d) {
      sun[e] += lane_sum(b.sun), earth[e] += lane_sum(b.earth);
      sky[e] += n - lane_sum(b.blind), masked[e] += lane_sum(b.masked);
    }
  }
}

}  // namespace stplace::kernels

#endif  // x86

#if defined(__x86_64__) || defined(__i386__)
namespace stplace::kernels {

// GCC 12's AVX-512 min/max intrinsics start from an "undefined" vector that
// -Wmaybe-uninitialized reports falsely (the value is never read).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// The fused placement pass with AVX-512 (16 steps a vector, comparisons into
// mask registers, counts by popcount): the same operations as tracker_scalar.
// kTrackers > 0: the tracker count known at compile time (the tracker loop
// unrolls and its constants stay in registers); 0: any count up to 64.
// kSkyOnly: leave out the Sun and Earth counts (the optimiser's inner loop).
template <std::size_t kTrackers, bool kSkyOnly>
__attribute__((target("avx512f,avx512bw,avx512vl,popcnt"))) void trackers_avx512_for(
    const AttitudeHistory& h, std::size_t begin, std::size_t end, const TrackerTest* tests,
    const std::uint8_t* limit_as_previous, std::size_t T, std::uint8_t* coverage,
    TrackerCounts* counts, std::uint64_t* at_least) {
  constexpr std::size_t kMaxAtOnce = kTrackers ? kTrackers : 64;
  std::uint64_t sun_n[kMaxAtOnce] = {}, earth_n[kMaxAtOnce] = {}, sky_n[kMaxAtOnce] = {};
  const __m512 one = _mm512_set1_ps(1.0f), zero = _mm512_setzero_ps();
  const __m512i one_i = _mm512_set1_epi32(1);
  const std::size_t n_t = kTrackers ? kTrackers : (T < kMaxAtOnce ? T : kMaxAtOnce);
  std::size_t k = begin;
  for (; k + 16 <= end; k += 16) {
    prefetch_ahead(h, k);
    const __m512 sx = _mm512_loadu_ps(&h.sun_x[k]), sy = _mm512_loadu_ps(&h.sun_y[k]);
    const __m512 sz = _mm512_loadu_ps(&h.sun_z[k]), nx = _mm512_loadu_ps(&h.nadir_x[k]);
    const __m512 ny = _mm512_loadu_ps(&h.nadir_y[k]), nz = _mm512_loadu_ps(&h.nadir_z[k]);
    const __m512 inv_r = _mm512_loadu_ps(&h.inv_radius_per_m[k]);
    const __m128i blind_bytes =
        _mm_loadu_si128(reinterpret_cast<const __m128i*>(&h.sun_can_blind[k]));
    const __mmask16 can_blind = _mm_test_epi8_mask(blind_bytes, blind_bytes);
    __m512i c_k = _mm512_setzero_si512();
    __m512 cos_limit = zero;
    for (std::size_t t = 0; t < n_t; ++t) {
      const TrackerTest& c = tests[t];
      if (!limit_as_previous[t]) {
        const __m512 sin_rho =
            _mm512_min_ps(_mm512_mul_ps(_mm512_set1_ps(c.limb_radius), inv_r), one);
        const __m512 cos_rho = _mm512_sqrt_ps(
            _mm512_max_ps(_mm512_sub_ps(one, _mm512_mul_ps(sin_rho, sin_rho)), zero));
        cos_limit = _mm512_sub_ps(_mm512_mul_ps(cos_rho, _mm512_set1_ps(c.cos_extra)),
                                  _mm512_mul_ps(sin_rho, _mm512_set1_ps(c.sin_extra)));
      }
      const __m512 ex = _mm512_set1_ps(c.ex), ey = _mm512_set1_ps(c.ey), ez = _mm512_set1_ps(c.ez);
      const __m512 to_sun = _mm512_add_ps(
          _mm512_add_ps(_mm512_mul_ps(ex, sx), _mm512_mul_ps(ey, sy)), _mm512_mul_ps(ez, sz));
      const __m512 to_nadir = _mm512_add_ps(
          _mm512_add_ps(_mm512_mul_ps(ex, nx), _mm512_mul_ps(ey, ny)), _mm512_mul_ps(ez, nz));
      const __mmask16 blinded =
          _mm512_mask_cmp_ps_mask(can_blind, to_sun, _mm512_set1_ps(c.cos_sun), _CMP_GE_OQ);
      const __mmask16 blocked = _mm512_cmp_ps_mask(to_nadir, cos_limit, _CMP_GT_OQ);
      const auto clear = static_cast<__mmask16>(~(blinded | blocked));
      if constexpr (!kSkyOnly) {
        sun_n[t] += static_cast<std::uint64_t>(_mm_popcnt_u32(blinded));
        earth_n[t] += static_cast<std::uint64_t>(_mm_popcnt_u32(blocked));
      }
      sky_n[t] += static_cast<std::uint64_t>(_mm_popcnt_u32(clear));
      c_k = _mm512_mask_add_epi32(c_k, clear, c_k, one_i);
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(&coverage[k - begin]), _mm512_cvtepi32_epi8(c_k));
    if (at_least)  // sixteen bits of each row: c_k > m - 1 (bytes of a word little-endian, as on
                   // x86)
      for (std::size_t m = 0; m < n_t; ++m) {
        const __mmask16 bits = _mm512_cmpgt_epu32_mask(c_k, _mm512_set1_epi32(static_cast<int>(m)));
        std::memcpy(reinterpret_cast<unsigned char*>(at_least + m * kTileWords) + (k - begin) / 8,
                    &bits, 2);
      }
  }
  for (std::size_t t = 0; t < n_t; ++t) {
    counts[t].sun += sun_n[t];
    counts[t].earth += earth_n[t];
    counts[t].sky += sky_n[t];
  }
  fused_tail(h, begin, k, end, tests, n_t, coverage, counts, at_least);
}

template <bool kSkyOnly>
void trackers_avx512_dispatch(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                              const TrackerTest* tests, const std::uint8_t* same, std::size_t T,
                              std::uint8_t* coverage, TrackerCounts* counts,
                              std::uint64_t* at_least) {
  switch (T) {
    case 2:
      return trackers_avx512_for<2, kSkyOnly>(h, begin, end, tests, same, T, coverage, counts,
                                              at_least);
    case 3:
      return trackers_avx512_for<3, kSkyOnly>(h, begin, end, tests, same, T, coverage, counts,
                                              at_least);
    case 4:
      return trackers_avx512_for<4, kSkyOnly>(h, begin, end, tests, same, T, coverage, counts,
                                              at_least);
    default:
      return trackers_avx512_for<0, kSkyOnly>(h, begin, end, tests, same, T, coverage, counts,
                                              at_least);
  }
}

void trackers_avx512(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                     const TrackerTest* tests, const std::uint8_t* limit_as_previous, std::size_t T,
                     std::uint8_t* coverage, TrackerCounts* counts, bool sky_only,
                     std::uint64_t* at_least) {
  if (sky_only)
    trackers_avx512_dispatch<true>(h, begin, end, tests, limit_as_previous, T, coverage, counts,
                                   at_least);
  else
    trackers_avx512_dispatch<false>(h, begin, end, tests, limit_as_previous, T, coverage, counts,
                                    at_least);
}

namespace {

// One direction's counts over a map tile, in lanes: incremented under the
// comparisons' masks (vector adds, which leave the scalar units free).
struct DirectionCounts512 {
  __m512i sun, earth, blind, masked;
};

template <bool kMasked>
__attribute__((target("avx512f"))) inline void add_direction_512(const MapTile& t, std::size_t j,
                                                                 __m512 x, __m512 y, __m512 z,
                                                                 __mmask16 in_mask,
                                                                 DirectionCounts512& a) {
  const __m512i one = _mm512_set1_epi32(1);
  const __m512 to_sun = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(x, _mm512_load_ps(&t.sx[j])),
                                                    _mm512_mul_ps(y, _mm512_load_ps(&t.sy[j]))),
                                      _mm512_mul_ps(z, _mm512_load_ps(&t.sz[j])));
  const __m512 to_nadir = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(x, _mm512_load_ps(&t.nx[j])),
                                                      _mm512_mul_ps(y, _mm512_load_ps(&t.ny[j]))),
                                        _mm512_mul_ps(z, _mm512_load_ps(&t.nz[j])));
  const __mmask16 blinded =
      _mm512_cmp_ps_mask(to_sun, _mm512_load_ps(&t.sun_threshold[j]), _CMP_GE_OQ);
  const __mmask16 blocked =
      _mm512_cmp_ps_mask(to_nadir, _mm512_load_ps(&t.cos_limit[j]), _CMP_GT_OQ);
  const auto blind = static_cast<__mmask16>(blinded | blocked);
  a.sun = _mm512_mask_add_epi32(a.sun, blinded, a.sun, one);
  a.earth = _mm512_mask_add_epi32(a.earth, blocked, a.earth, one);
  a.blind = _mm512_mask_add_epi32(a.blind, blind, a.blind, one);
  if constexpr (kMasked)
    a.masked =
        _mm512_mask_add_epi32(a.masked, static_cast<__mmask16>(~blind & in_mask), a.masked, one);
}

__attribute__((target("avx512f"))) inline std::uint32_t lane_sum_512(__m512i v) {
  alignas(64) std::int32_t x[16];
  _mm512_store_si512(x, v);
  std::int32_t s = 0;
  for (std::int32_t e : x) s += e;
  return static_cast<std::uint32_t>(s);
}

template <bool kMasked>
__attribute__((target("avx512f"))) void directions_avx512_for(
    const MapTile& t, const float* dir_x, const float* dir_y, const float* dir_z, std::size_t D,
    std::uint32_t* sky, std::uint32_t* sun, std::uint32_t* earth, std::uint32_t* masked) {
  const auto n = static_cast<std::uint32_t>(t.steps);
  constexpr std::size_t kAtOnce = 4;  // directions in registers; each tile load serves all four
  for (std::size_t d = 0; d < D; d += kAtOnce) {
    __m512 x[kAtOnce], y[kAtOnce], z[kAtOnce];
    DirectionCounts512 c[kAtOnce];
    for (std::size_t i = 0; i < kAtOnce; ++i) {
      const std::size_t e = d + i < D ? d + i : D - 1;  // past the end: the last again, not kept
      x[i] = _mm512_set1_ps(dir_x[e]), y[i] = _mm512_set1_ps(dir_y[e]);
      z[i] = _mm512_set1_ps(dir_z[e]);
      c[i] = {_mm512_setzero_si512(), _mm512_setzero_si512(), _mm512_setzero_si512(),
              _mm512_setzero_si512()};
    }
    for (std::size_t j = 0; j < t.padded; j += 16) {
      __mmask16 in_mask = 0;
      if constexpr (kMasked)
        in_mask =
            _mm512_test_epi32_mask(_mm512_load_si512(&t.mask[j]), _mm512_load_si512(&t.mask[j]));
      for (std::size_t i = 0; i < kAtOnce; ++i)
        add_direction_512<kMasked>(t, j, x[i], y[i], z[i], in_mask, c[i]);
    }
    for (std::size_t i = 0; i < kAtOnce && d + i < D; ++i) {
      sun[d + i] += lane_sum_512(c[i].sun), earth[d + i] += lane_sum_512(c[i].earth);
      sky[d + i] += n - lane_sum_512(c[i].blind);
      if constexpr (kMasked) masked[d + i] += lane_sum_512(c[i].masked);
    }
  }
}

}  // namespace

void directions_avx512(const MapTile& t, bool with_mask, const float* dir_x, const float* dir_y,
                       const float* dir_z, std::size_t D, std::uint32_t* sky, std::uint32_t* sun,
                       std::uint32_t* earth, std::uint32_t* masked) {
  if (with_mask)
    directions_avx512_for<true>(t, dir_x, dir_y, dir_z, D, sky, sun, earth, masked);
  else
    directions_avx512_for<false>(t, dir_x, dir_y, dir_z, D, sky, sun, earth, masked);
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace stplace::kernels
#endif
