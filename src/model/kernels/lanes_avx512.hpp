// The lane traits of AVX-512 (F, BW, VL): sixteen steps a vector, comparisons
// into mask registers, counts by POPCNT. See lanes_scalar.hpp for what each
// operation means.
struct Avx512Lanes {
  static constexpr std::size_t kWidth = 16;
  static constexpr std::size_t kMapDirections = 4;
  static constexpr bool kPopcountPlacement = true;
  static constexpr bool kPrefetch = true;
  using F = __m512;
  using M = __mmask16;
  using I = __m512i;

  static F load(const float* p) { return _mm512_loadu_ps(p); }
  static F load_aligned(const float* p) { return _mm512_load_ps(p); }
  static F set1(float x) { return _mm512_set1_ps(x); }
  static F add(F a, F b) { return _mm512_add_ps(a, b); }
  static F sub(F a, F b) { return _mm512_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm512_mul_ps(a, b); }
  static F min(F a, F b) { return _mm512_min_ps(a, b); }
  static F max(F a, F b) { return _mm512_max_ps(a, b); }
  static F sqrt(F a) { return _mm512_sqrt_ps(a); }

  static M ge_where(M gate, F a, F b) { return _mm512_mask_cmp_ps_mask(gate, a, b, _CMP_GE_OQ); }
  static F select(M m, F a, F b) { return _mm512_mask_blend_ps(m, b, a); }
  static M ge(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
  static M none() { return 0; }
  static M gt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  static M mask_or(M a, M b) { return static_cast<M>(a | b); }
  static M mask_and(M a, M b) { return static_cast<M>(a & b); }
  static M mask_xor(M a, M b) { return static_cast<M>(a ^ b); }
  static M mask_not(M a) { return static_cast<M>(~a); }
  static M bytes_nonzero(const std::uint8_t* p) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    return _mm_test_epi8_mask(v, v);
  }
  static M ints_nonzero(const std::int32_t* p) {
    const __m512i v = _mm512_load_si512(p);
    return _mm512_test_epi32_mask(v, v);
  }
  static bool any(M m) { return m != 0; }
  static std::uint32_t bits(M m) { return m; }
  static std::uint32_t count(M m) { return static_cast<std::uint32_t>(_mm_popcnt_u32(m)); }

  static I izero() { return _mm512_setzero_si512(); }
  static I add_where(I c, M m) { return _mm512_mask_add_epi32(c, m, c, _mm512_set1_epi32(1)); }
  static I load_bytes(const std::uint8_t* p) {
    return _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  }
  static void store_bytes(std::uint8_t* p, I c) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm512_cvtepi32_epi8(c));
  }
  static std::uint32_t bits_above(I c, std::uint32_t m) {
    return _mm512_cmpgt_epu32_mask(c, _mm512_set1_epi32(static_cast<int>(m)));
  }

  static std::uint64_t lane_sum(I c) {
    alignas(64) std::int32_t x[16];
    _mm512_store_si512(x, c);
    std::uint64_t s = 0;
    for (std::int32_t v : x) s += static_cast<std::uint64_t>(v);
    return s;
  }

  static void prefetch(const void* p) { _mm_prefetch(static_cast<const char*>(p), _MM_HINT_T0); }
};

// The device kernels' double lanes on AVX-512: eight steps a vector (see ScalarDoubles).
struct Avx512Doubles {
  static constexpr std::size_t kWidth = 8;
  using D = __m512d;
  using M = __mmask8;
  using X = __m256i;

  static D widen(const float* p) { return _mm512_cvtps_pd(_mm256_loadu_ps(p)); }
  static D load(const double* p) { return _mm512_loadu_pd(p); }
  static D div(D a, D b) { return _mm512_div_pd(a, b); }
  static D abs(D a) { return _mm512_abs_pd(a); }
  static void store_index(std::uint32_t* p, X i) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), i);
  }
  static X gather_index(const std::uint32_t* table, X i) {
    return _mm256_i32gather_epi32(reinterpret_cast<const int*>(table), i, 4);
  }
  static void store_states(std::uint8_t* out, const std::uint64_t* words, X slot, X sub) {
    const __m256i at = _mm256_add_epi32(_mm256_slli_epi32(slot, 1), _mm256_srli_epi32(sub, 5));
    const __m512i w = _mm512_i32gather_epi64(at, reinterpret_cast<const long long*>(words), 8);
    const __m512i shift =
        _mm512_cvtepu32_epi64(_mm256_slli_epi32(_mm256_and_si256(sub, _mm256_set1_epi32(31)), 1));
    const __m512i s = _mm512_and_si512(_mm512_srlv_epi64(w, shift), _mm512_set1_epi64(3));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out), _mm512_cvtepi64_epi8(s));
  }
  static D set1(double x) { return _mm512_set1_pd(x); }
  static D add(D a, D b) { return _mm512_add_pd(a, b); }
  static D sub(D a, D b) { return _mm512_sub_pd(a, b); }
  static D mul(D a, D b) { return _mm512_mul_pd(a, b); }
  static D min(D a, D b) { return _mm512_min_pd(a, b); }
  static D max(D a, D b) { return _mm512_max_pd(a, b); }

  static M lt(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static M ge(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
  static M gt(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
  static M none() { return 0; }
  static M mask_or(M a, M b) { return static_cast<M>(a | b); }
  static M mask_and(M a, M b) { return static_cast<M>(a & b); }
  static M mask_not(M a) { return static_cast<M>(~a); }
  static M bytes_nonzero(const std::uint8_t* p) {
    const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
    return static_cast<M>(_mm_test_epi8_mask(v, v));
  }
  static M bytes_equal(const std::uint8_t* p, std::uint8_t v) {
    const __m128i b = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
    return static_cast<M>(_mm_cmpeq_epi8_mask(b, _mm_set1_epi8(static_cast<char>(v))));
  }
  static D select(M m, D a, D b) { return _mm512_mask_blend_pd(m, b, a); }
  static std::uint32_t bits(M m) { return m; }
  static std::uint32_t count(M m) { return static_cast<std::uint32_t>(_mm_popcnt_u32(m)); }

  static X truncate(D a) { return _mm512_cvttpd_epi32(a); }
  static X min_index(X a, std::int32_t b) { return _mm256_min_epi32(a, _mm256_set1_epi32(b)); }
  static D to_double(X i) { return _mm512_cvtepi32_pd(i); }
  static void corners(const double* at, X i, D& a, D& b, D& c, D& d) {
    alignas(32) std::int32_t k[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(k), i);
    __m512d z[4];  // lanes j and j + 4 of the eight 4-double loads
    for (int j = 0; j < 4; ++j)
      z[j] = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(at + 2 * k[j])),
                                _mm256_loadu_pd(at + 2 * k[j + 4]), 1);
    const __m512d ac01 = _mm512_unpacklo_pd(z[0], z[1]), bd01 = _mm512_unpackhi_pd(z[0], z[1]);
    const __m512d ac23 = _mm512_unpacklo_pd(z[2], z[3]), bd23 = _mm512_unpackhi_pd(z[2], z[3]);
    const __m512i first = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
    const __m512i second = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    a = _mm512_permutex2var_pd(ac01, first, ac23), c = _mm512_permutex2var_pd(ac01, second, ac23);
    b = _mm512_permutex2var_pd(bd01, first, bd23), d = _mm512_permutex2var_pd(bd01, second, bd23);
  }
  static bool all_equal(X i, std::int32_t j) {
    return _mm256_cmpeq_epi32_mask(i, _mm256_set1_epi32(j)) == 0xFF;
  }
  static std::int32_t first(X i) { return _mm_cvtsi128_si32(_mm256_castsi256_si128(i)); }
  static double lane_sum(D a) {
    alignas(64) double x[8];
    _mm512_store_pd(x, a);
    return ((x[0] + x[1]) + (x[2] + x[3])) + ((x[4] + x[5]) + (x[6] + x[7]));
  }
};
