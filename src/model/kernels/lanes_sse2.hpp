// The lane traits of SSE2 (part of every x86-64): four steps a vector. See
// lanes_scalar.hpp for what each operation means.
struct Sse2Lanes {
  static constexpr std::size_t kWidth = 4;
  static constexpr std::size_t kMapDirections = 2;
  static constexpr bool kPopcountPlacement = false;
  static constexpr bool kPrefetch = false;
  using F = __m128;
  using M = __m128;  // all-ones or all-zero lanes
  using I = __m128i;

  static F load(const float* p) { return _mm_loadu_ps(p); }
  static F load_aligned(const float* p) { return _mm_load_ps(p); }
  static F set1(float x) { return _mm_set1_ps(x); }
  static F add(F a, F b) { return _mm_add_ps(a, b); }
  static F sub(F a, F b) { return _mm_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm_mul_ps(a, b); }
  static F min(F a, F b) { return _mm_min_ps(a, b); }
  static F max(F a, F b) { return _mm_max_ps(a, b); }
  static F sqrt(F a) { return _mm_sqrt_ps(a); }

  static M ge_where(M gate, F a, F b) { return _mm_and_ps(gate, _mm_cmpge_ps(a, b)); }
  static F select(M m, F a, F b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); }
  static M ge(F a, F b) { return _mm_cmpge_ps(a, b); }
  static M none() { return _mm_setzero_ps(); }
  static M gt(F a, F b) { return _mm_cmpgt_ps(a, b); }
  static M mask_or(M a, M b) { return _mm_or_ps(a, b); }
  static M mask_and(M a, M b) { return _mm_and_ps(a, b); }
  static M mask_xor(M a, M b) { return _mm_xor_ps(a, b); }
  static M mask_not(M a) { return _mm_xor_ps(a, _mm_castsi128_ps(_mm_set1_epi32(-1))); }
  static M bytes_nonzero(const std::uint8_t* p) {
    std::int32_t four;
    __builtin_memcpy(&four, p, 4);
    const __m128i zero = _mm_setzero_si128();
    const __m128i lanes =
        _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(four), zero), zero);
    return _mm_castsi128_ps(_mm_cmpgt_epi32(lanes, zero));  // bytes are 0 or 1
  }
  static M ints_nonzero(const std::int32_t* p) {  // the ints are 0 or -1: their own mask
    return _mm_castsi128_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(p)));
  }
  static bool any(M m) { return _mm_movemask_ps(m) != 0; }
  static std::uint32_t bits(M m) { return static_cast<std::uint32_t>(_mm_movemask_ps(m)); }
  static std::uint32_t count(M m) {  // no POPCNT in baseline x86-64: a 4-bit table
    return (0x4332322132212110ULL >> (4 * bits(m))) & 0xFu;
  }

  static I izero() { return _mm_setzero_si128(); }
  static I add_where(I c, M m) { return _mm_sub_epi32(c, _mm_castps_si128(m)); }
  static I load_bytes(const std::uint8_t* p) {
    std::int32_t four;
    __builtin_memcpy(&four, p, 4);
    const __m128i zero = _mm_setzero_si128();
    return _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(four), zero), zero);
  }
  static void store_bytes(std::uint8_t* p, I c) {
    const __m128i zero = _mm_setzero_si128();
    const std::int32_t four = _mm_cvtsi128_si32(_mm_packus_epi16(_mm_packs_epi32(c, zero), zero));
    __builtin_memcpy(p, &four, 4);
  }
  static std::uint32_t bits_above(I c, std::uint32_t m) {
    return static_cast<std::uint32_t>(
        _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(c, _mm_set1_epi32(static_cast<int>(m))))));
  }

  static std::uint64_t lane_sum(I c) {
    alignas(16) std::int32_t x[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(x), c);
    return static_cast<std::uint64_t>(x[0]) + static_cast<std::uint64_t>(x[1]) +
           static_cast<std::uint64_t>(x[2]) + static_cast<std::uint64_t>(x[3]);
  }

  static void prefetch(const void*) {}
};

// The device kernels' double lanes on SSE2: two steps a vector (see ScalarDoubles).
struct Sse2Doubles {
  static constexpr std::size_t kWidth = 2;
  using D = __m128d;
  using M = __m128d;  // all-ones or all-zero lanes
  using X = __m128i;  // two 32-bit indices in the low half

  static D widen(const float* p) {
    return _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))));
  }
  static D load(const double* p) { return _mm_loadu_pd(p); }
  static D div(D a, D b) { return _mm_div_pd(a, b); }
  static D abs(D a) { return _mm_andnot_pd(_mm_set1_pd(-0.0), a); }
  static void store_index(std::uint32_t* p, X i) {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(p), i);
  }
  static X gather_index(const std::uint32_t* table, X i) {
    alignas(16) std::uint32_t at[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(at), i);
    return _mm_set_epi32(0, 0, static_cast<int>(table[at[1]]), static_cast<int>(table[at[0]]));
  }
  static void store_states(std::uint8_t* out, const std::uint64_t* words, X slot, X sub) {
    alignas(16) std::uint32_t sl[4], su[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(sl), slot);
    _mm_store_si128(reinterpret_cast<__m128i*>(su), sub);
    for (int j = 0; j < 2; ++j)
      out[j] = static_cast<std::uint8_t>(
          (words[2 * static_cast<std::size_t>(sl[j]) + su[j] / 32] >> (2 * (su[j] % 32))) & 3u);
  }
  static D set1(double x) { return _mm_set1_pd(x); }
  static D add(D a, D b) { return _mm_add_pd(a, b); }
  static D sub(D a, D b) { return _mm_sub_pd(a, b); }
  static D mul(D a, D b) { return _mm_mul_pd(a, b); }
  static D min(D a, D b) { return _mm_min_pd(a, b); }
  static D max(D a, D b) { return _mm_max_pd(a, b); }

  static M lt(D a, D b) { return _mm_cmplt_pd(a, b); }
  static M ge(D a, D b) { return _mm_cmpge_pd(a, b); }
  static M gt(D a, D b) { return _mm_cmpgt_pd(a, b); }
  static M none() { return _mm_setzero_pd(); }
  static M mask_or(M a, M b) { return _mm_or_pd(a, b); }
  static M mask_and(M a, M b) { return _mm_and_pd(a, b); }
  static M mask_not(M a) { return _mm_xor_pd(a, _mm_castsi128_pd(_mm_set1_epi32(-1))); }
  static M bytes_nonzero(const std::uint8_t* p) {
    return _mm_castsi128_pd(
        _mm_set_epi64x(-static_cast<long long>(p[1] != 0), -static_cast<long long>(p[0] != 0)));
  }
  static M bytes_equal(const std::uint8_t* p, std::uint8_t v) {
    return _mm_castsi128_pd(
        _mm_set_epi64x(-static_cast<long long>(p[1] == v), -static_cast<long long>(p[0] == v)));
  }
  static D select(M m, D a, D b) { return _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b)); }
  static std::uint32_t bits(M m) { return static_cast<std::uint32_t>(_mm_movemask_pd(m)); }
  static std::uint32_t count(M m) {
    const std::uint32_t b = bits(m);
    return (b & 1u) + (b >> 1);
  }

  static X truncate(D a) { return _mm_cvttpd_epi32(a); }
  static X min_index(X a, std::int32_t b) {  // no pminsd before SSE4.1
    const __m128i bb = _mm_set1_epi32(b), above = _mm_cmpgt_epi32(a, bb);
    return _mm_or_si128(_mm_and_si128(above, bb), _mm_andnot_si128(above, a));
  }
  static D to_double(X i) { return _mm_cvtepi32_pd(i); }
  static void corners(const double* at, X i, D& a, D& b, D& c, D& d) {
    const double* p0 = at + 2 * _mm_cvtsi128_si32(i);
    const double* p1 = at + 2 * _mm_cvtsi128_si32(_mm_shuffle_epi32(i, 1));
    const __m128d ab0 = _mm_loadu_pd(p0), cd0 = _mm_loadu_pd(p0 + 2);
    const __m128d ab1 = _mm_loadu_pd(p1), cd1 = _mm_loadu_pd(p1 + 2);
    a = _mm_unpacklo_pd(ab0, ab1), b = _mm_unpackhi_pd(ab0, ab1);
    c = _mm_unpacklo_pd(cd0, cd1), d = _mm_unpackhi_pd(cd0, cd1);
  }
  static bool all_equal(X i, std::int32_t j) {
    return (_mm_movemask_epi8(_mm_cmpeq_epi32(i, _mm_set1_epi32(j))) & 0xFF) == 0xFF;
  }
  static std::int32_t first(X i) { return _mm_cvtsi128_si32(i); }
  static double lane_sum(D a) { return _mm_cvtsd_f64(_mm_add_sd(a, _mm_unpackhi_pd(a, a))); }
};
