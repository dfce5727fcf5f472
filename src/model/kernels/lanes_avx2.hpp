// The lane traits of AVX2: eight steps a vector. See lanes_scalar.hpp for what
// each operation means. Every AVX2 CPU has POPCNT.
struct Avx2Lanes {
  static constexpr std::size_t kWidth = 8;
  static constexpr std::size_t kMapDirections = 2;
  static constexpr bool kPopcountPlacement = false;
  static constexpr bool kPrefetch = true;
  using F = __m256;
  using M = __m256;  // all-ones or all-zero lanes
  using I = __m256i;

  static F load(const float* p) { return _mm256_loadu_ps(p); }
  static F load_aligned(const float* p) { return _mm256_load_ps(p); }
  static F set1(float x) { return _mm256_set1_ps(x); }
  static F add(F a, F b) { return _mm256_add_ps(a, b); }
  static F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static F min(F a, F b) { return _mm256_min_ps(a, b); }
  static F max(F a, F b) { return _mm256_max_ps(a, b); }
  static F sqrt(F a) { return _mm256_sqrt_ps(a); }

  static M ge_where(M gate, F a, F b) {
    return _mm256_and_ps(gate, _mm256_cmp_ps(a, b, _CMP_GE_OQ));
  }
  static F select(M m, F a, F b) { return _mm256_blendv_ps(b, a, m); }
  static M ge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
  static M none() { return _mm256_setzero_ps(); }
  static M gt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  static M mask_or(M a, M b) { return _mm256_or_ps(a, b); }
  static M mask_and(M a, M b) { return _mm256_and_ps(a, b); }
  static M mask_xor(M a, M b) { return _mm256_xor_ps(a, b); }
  static M mask_not(M a) { return _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1))); }
  static M bytes_nonzero(const std::uint8_t* p) {
    const __m256i lanes = load_bytes(p);
    return _mm256_castsi256_ps(_mm256_cmpgt_epi32(lanes, _mm256_setzero_si256()));  // 0 or 1
  }
  static M ints_nonzero(const std::int32_t* p) {  // the ints are 0 or -1: their own mask
    return _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(p)));
  }
  static bool any(M m) { return _mm256_movemask_ps(m) != 0; }
  static std::uint32_t bits(M m) { return static_cast<std::uint32_t>(_mm256_movemask_ps(m)); }
  static std::uint32_t count(M m) { return static_cast<std::uint32_t>(_mm_popcnt_u32(bits(m))); }

  static I izero() { return _mm256_setzero_si256(); }
  static I add_where(I c, M m) { return _mm256_sub_epi32(c, _mm256_castps_si256(m)); }
  static I load_bytes(const std::uint8_t* p) {
    return _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)));
  }
  static void store_bytes(std::uint8_t* p, I c) {
    const __m128i c16 = _mm_packs_epi32(_mm256_castsi256_si128(c), _mm256_extracti128_si256(c, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(p), _mm_packus_epi16(c16, c16));
  }
  static std::uint32_t bits_above(I c, std::uint32_t m) {
    return static_cast<std::uint32_t>(_mm256_movemask_ps(
        _mm256_castsi256_ps(_mm256_cmpgt_epi32(c, _mm256_set1_epi32(static_cast<int>(m))))));
  }

  static std::uint64_t lane_sum(I c) {
    alignas(32) std::int32_t x[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(x), c);
    std::uint64_t s = 0;
    for (std::int32_t v : x) s += static_cast<std::uint64_t>(v);
    return s;
  }

  static void prefetch(const void* p) { _mm_prefetch(static_cast<const char*>(p), _MM_HINT_T0); }
};

// The device kernels' double lanes on AVX2: four steps a vector (see ScalarDoubles).
struct Avx2Doubles {
  static constexpr std::size_t kWidth = 4;
  using D = __m256d;
  using M = __m256d;  // all-ones or all-zero lanes
  using X = __m128i;

  static D widen(const float* p) { return _mm256_cvtps_pd(_mm_loadu_ps(p)); }
  static D load(const double* p) { return _mm256_loadu_pd(p); }
  static D div(D a, D b) { return _mm256_div_pd(a, b); }
  static D abs(D a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
  static void store_index(std::uint32_t* p, X i) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), i);
  }
  static X gather_index(const std::uint32_t* table, X i) {
    return _mm_i32gather_epi32(reinterpret_cast<const int*>(table), i, 4);
  }
  static void store_states(std::uint8_t* out, const std::uint64_t* words, X slot, X sub) {
    const __m128i at = _mm_add_epi32(_mm_slli_epi32(slot, 1), _mm_srli_epi32(sub, 5));
    const __m256i w = _mm256_i32gather_epi64(reinterpret_cast<const long long*>(words), at, 8);
    const __m256i shift =
        _mm256_cvtepu32_epi64(_mm_slli_epi32(_mm_and_si128(sub, _mm_set1_epi32(31)), 1));
    const __m256i s = _mm256_and_si256(_mm256_srlv_epi64(w, shift), _mm256_set1_epi64x(3));
    // The four 64-bit lanes' low bytes into four bytes.
    const __m256i bytes = _mm256_shuffle_epi8(
        s, _mm256_set_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 8, 0, -1, -1, -1,
                           -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 8, 0));
    const std::uint32_t lo = static_cast<std::uint32_t>(_mm256_extract_epi16(bytes, 0)),
                        hi = static_cast<std::uint32_t>(_mm256_extract_epi16(bytes, 8));
    const std::uint32_t four = lo | (hi << 16);
    __builtin_memcpy(out, &four, 4);
  }
  static D set1(double x) { return _mm256_set1_pd(x); }
  static D add(D a, D b) { return _mm256_add_pd(a, b); }
  static D sub(D a, D b) { return _mm256_sub_pd(a, b); }
  static D mul(D a, D b) { return _mm256_mul_pd(a, b); }
  static D min(D a, D b) { return _mm256_min_pd(a, b); }
  static D max(D a, D b) { return _mm256_max_pd(a, b); }

  static M lt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static M ge(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
  static M gt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static M none() { return _mm256_setzero_pd(); }
  static M mask_or(M a, M b) { return _mm256_or_pd(a, b); }
  static M mask_and(M a, M b) { return _mm256_and_pd(a, b); }
  static M mask_not(M a) { return _mm256_xor_pd(a, _mm256_castsi256_pd(_mm256_set1_epi32(-1))); }
  static __m256i bytes(const std::uint8_t* p) {
    std::int32_t four;
    __builtin_memcpy(&four, p, 4);
    return _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(four));
  }
  static M bytes_nonzero(const std::uint8_t* p) {
    return _mm256_castsi256_pd(_mm256_cmpgt_epi64(bytes(p), _mm256_setzero_si256()));
  }
  static M bytes_equal(const std::uint8_t* p, std::uint8_t v) {
    return _mm256_castsi256_pd(_mm256_cmpeq_epi64(bytes(p), _mm256_set1_epi64x(v)));
  }
  static D select(M m, D a, D b) { return _mm256_blendv_pd(b, a, m); }
  static std::uint32_t bits(M m) { return static_cast<std::uint32_t>(_mm256_movemask_pd(m)); }
  static std::uint32_t count(M m) { return static_cast<std::uint32_t>(_mm_popcnt_u32(bits(m))); }

  static X truncate(D a) { return _mm256_cvttpd_epi32(a); }
  static X min_index(X a, std::int32_t b) { return _mm_min_epi32(a, _mm_set1_epi32(b)); }
  static D to_double(X i) { return _mm256_cvtepi32_pd(i); }
  static void corners(const double* at, X i, D& a, D& b, D& c, D& d) {
    alignas(16) std::int32_t k[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(k), i);
    const __m256d v0 = _mm256_loadu_pd(at + 2 * k[0]), v1 = _mm256_loadu_pd(at + 2 * k[1]);
    const __m256d v2 = _mm256_loadu_pd(at + 2 * k[2]), v3 = _mm256_loadu_pd(at + 2 * k[3]);
    const __m256d ac01 = _mm256_unpacklo_pd(v0, v1), bd01 = _mm256_unpackhi_pd(v0, v1);
    const __m256d ac23 = _mm256_unpacklo_pd(v2, v3), bd23 = _mm256_unpackhi_pd(v2, v3);
    a = _mm256_permute2f128_pd(ac01, ac23, 0x20), c = _mm256_permute2f128_pd(ac01, ac23, 0x31);
    b = _mm256_permute2f128_pd(bd01, bd23, 0x20), d = _mm256_permute2f128_pd(bd01, bd23, 0x31);
  }
  static bool all_equal(X i, std::int32_t j) {
    return _mm_movemask_epi8(_mm_cmpeq_epi32(i, _mm_set1_epi32(j))) == 0xFFFF;
  }
  static std::int32_t first(X i) { return _mm_cvtsi128_si32(i); }
  static double lane_sum(D a) {
    const __m128d two = _mm_add_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
    return _mm_cvtsd_f64(_mm_add_sd(two, _mm_unpackhi_pd(two, two)));
  }
};
