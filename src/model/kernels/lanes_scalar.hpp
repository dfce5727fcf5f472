// The lane traits of one step at a time: the reference form of every kernel,
// the tail of every vector loop, and the whole of the portable build. Included
// inside the namespace of the instruction set whose file includes it (see
// kernel_loops.hpp), so each file's copy is its own code.
//
// A lane-traits type L gives the kernels of kernel_loops.hpp their vocabulary:
//   F   kWidth single-precision lanes      M   a mask of kWidth lanes
//   I   kWidth 32-bit integer lanes (c_k)
//   load, load_aligned, set1, add, sub, mul, min, max, sqrt     F arithmetic
//   ge_where(gate, a, b) = gate & (a >= b), ge, gt, mask_or, mask_and, mask_not, none  masks
//   select(m, a, b) = m ? a : b
//   bytes_nonzero (bytes 0 or 1), ints_nonzero (ints 0 or -1)    masks from memory
//   bits (one bit a lane), count (popcount)
//   izero, add_where(c, m) = c + (m ? 1 : 0), load_bytes, store_bytes, bits_above(c, m),
//   lane_sum
//   kWidth, kMapDirections (directions the map kernel keeps in registers),
//   kPrefetch, kPopcountPlacement (count the placement pass by popcount, not in lanes)
// min(a, b) is a < b ? a : b and max(a, b) is a > b ? a : b: what x86's minps
// and maxps compute, so every path rounds and picks exactly alike.

struct ScalarLanes {
  static constexpr std::size_t kWidth = 1;
  static constexpr std::size_t kMapDirections = 1;  ///< directions the map keeps in registers
  static constexpr bool kPrefetch = false;
  static constexpr bool kPopcountPlacement = false;
  using F = float;
  using M = bool;
  using I = std::uint32_t;

  static F load(const float* p) { return *p; }
  static F load_aligned(const float* p) { return *p; }
  static F set1(float x) { return x; }
  static F add(F a, F b) { return a + b; }
  static F sub(F a, F b) { return a - b; }
  static F mul(F a, F b) { return a * b; }
  static F min(F a, F b) { return a < b ? a : b; }
  static F max(F a, F b) { return a > b ? a : b; }
  static F sqrt(F a) { return __builtin_sqrtf(a); }

  static M ge_where(M gate, F a, F b) { return gate & (a >= b); }  // no branch: vectorisable
  static F select(M m, F a, F b) { return m ? a : b; }
  static M ge(F a, F b) { return a >= b; }
  static M none() { return false; }
  static M gt(F a, F b) { return a > b; }
  static M mask_or(M a, M b) { return a | b; }
  static M mask_and(M a, M b) { return a & b; }
  static M mask_xor(M a, M b) { return a != b; }
  static M mask_not(M a) { return !a; }
  static M bytes_nonzero(const std::uint8_t* p) { return *p != 0; }
  static M ints_nonzero(const std::int32_t* p) { return *p != 0; }
  static bool any(M m) { return m; }
  static std::uint32_t bits(M m) { return m ? 1u : 0u; }
  static std::uint32_t count(M m) { return static_cast<std::uint32_t>(m); }

  static I izero() { return 0; }
  static I add_where(I c, M m) { return c + static_cast<I>(m); }
  static I load_bytes(const std::uint8_t* p) { return *p; }
  static void store_bytes(std::uint8_t* p, I c) { *p = static_cast<std::uint8_t>(c); }
  static std::uint32_t bits_above(I c, std::uint32_t m) { return c > m ? 1u : 0u; }
  static std::uint64_t lane_sum(I c) { return c; }

  static void prefetch(const void*) {}
};

/// std::conditional without the standard library (kernel_loops.hpp says why).
template <bool kFirst, class A, class B>
struct Choose {
  using type = A;
};
template <class A, class B>
struct Choose<false, A, B> {
  using type = B;
};

// The double-precision lanes of the device kernels (device_loops.hpp), one step at a time:
//   D   kWidth double lanes       M   a mask of them       X   kWidth 32-bit index lanes
//   widen (kWidth floats to doubles), load, set1, add, sub, mul, div, min, max, abs
//   lt, ge, gt, mask_or, mask_and, mask_not, bytes_nonzero (bytes 0 or 1),
//   bytes_equal (bytes == v)                                            masks
//   select(m, a, b) = m ? a : b; bits (a bit a lane), count (popcount)
//   truncate (toward zero, of values in [0, 2^31)), min_index, to_double, corners (four doubles
//   at base + 2i a lane, transposed),
//   all_equal(i, j) (every lane is j), first (lane 0), store_index, gather_index (a table
//   of 32-bit values at i), store_states (2-bit states from a table of words), lane_sum
// min and max as ScalarLanes' (minpd and maxpd), so every path rounds and picks alike.
struct ScalarDoubles {
  static constexpr std::size_t kWidth = 1;
  using D = double;
  using M = bool;
  using X = std::int32_t;

  static D widen(const float* p) { return static_cast<double>(*p); }
  static D load(const double* p) { return *p; }
  static D div(D a, D b) { return a / b; }
  static D abs(D a) { return __builtin_fabs(a); }
  static void store_index(std::uint32_t* p, X i) { *p = static_cast<std::uint32_t>(i); }
  static X gather_index(const std::uint32_t* table, X i) {
    return static_cast<X>(table[static_cast<std::uint32_t>(i)]);
  }
  /// out[lane] = (words[2 slot + sub / 32] >> 2 (sub % 32)) & 3: a 2-bit state a lane.
  static void store_states(std::uint8_t* out, const std::uint64_t* words, X slot, X sub) {
    const auto s = static_cast<std::uint32_t>(sub);
    const std::uint64_t w =
        words[2 * static_cast<std::size_t>(static_cast<std::uint32_t>(slot)) + s / 32];
    *out = static_cast<std::uint8_t>((w >> (2 * (s % 32))) & 3u);
  }
  static D set1(double x) { return x; }
  static D add(D a, D b) { return a + b; }
  static D sub(D a, D b) { return a - b; }
  static D mul(D a, D b) { return a * b; }
  static D min(D a, D b) { return a < b ? a : b; }
  static D max(D a, D b) { return a > b ? a : b; }

  static M lt(D a, D b) { return a < b; }
  static M ge(D a, D b) { return a >= b; }
  static M gt(D a, D b) { return a > b; }
  static M none() { return false; }
  static M mask_or(M a, M b) { return a | b; }
  static M mask_and(M a, M b) { return a & b; }
  static M mask_not(M a) { return !a; }
  static M bytes_nonzero(const std::uint8_t* p) { return *p != 0; }
  static M bytes_equal(const std::uint8_t* p, std::uint8_t v) { return *p == v; }
  static D select(M m, D a, D b) { return m ? a : b; }
  static std::uint32_t bits(M m) { return m ? 1u : 0u; }
  static std::uint32_t count(M m) { return m ? 1u : 0u; }

  static X truncate(D a) { return static_cast<std::int32_t>(a); }
  static X min_index(X a, std::int32_t b) { return a < b ? a : b; }
  static D to_double(X i) { return static_cast<double>(i); }
  /// The four doubles at at + 2i (ViewFactorRows' cell corners), lane by lane.
  static void corners(const double* at, X i, D& a, D& b, D& c, D& d) {
    const double* p = at + 2 * i;
    a = p[0], b = p[1], c = p[2], d = p[3];
  }
  static bool all_equal(X i, std::int32_t j) { return i == j; }
  static std::int32_t first(X i) { return i; }
  static double lane_sum(D a) { return a; }
};
