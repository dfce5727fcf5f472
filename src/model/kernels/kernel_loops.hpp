// The tracker kernels, each written once over a lane-traits type L
// (lanes_scalar.hpp says what L provides). kernels_<set>.cpp includes this file
// inside a namespace of its own after its instruction set's traits and
// instantiates it with them; every loop ends with the same template on
// ScalarLanes for the steps that do not fill a vector.
//
// Nothing here may call an inline function from outside (not even std::min):
// a file compiled for AVX-512 would emit its own copy, and the linker could
// hand that copy to code that runs on a CPU without AVX-512. Hence the
// builtins, and the plain arrays of kernel_args.hpp.
//
// The test of one tracker at one step (docs/model.md sections 7, 11, 12), the only
// place it is written:
//   Sun-blinded:    e . S_B >= cos s, where the Sun can blind (not hidden by eclipse)
//   Earth-blocked:  e . N_B >  cos(rho_E + extra) = cos rho_E cos extra - sin rho_E sin extra,
//                   sin rho_E = min(1, (R_E + h_a) / |r|), extra the lit or the dark limb's
//   Moon-blinded:   e . m_B >= cos q, m_B zero in the history where the Moon cannot blind,
//                   and its illumination >= the tracker's minimum
//   sees sky:       none of them.
// kMoon and kDark switch the Moon and the dark limb on at compile time: without
// them the kernels are what they were before those exclusions existed.

// The helpers of the kernels' loops must be inlined into them (a StepLanes of AVX2
// vectors is 352 bytes: GCC's heuristics would rather pass it through memory).
#define STPLACE_KERNEL_INLINE [[gnu::always_inline]] inline

inline constexpr std::size_t kPrefetchSteps = 512;  ///< 2 KiB ahead in each float array

/// One vector of steps: the Sun, nadir and Moon in body axes, where the Sun can blind,
/// the Moon's illumination, and n . S (for the lit-limb test).
template <class L>
struct StepLanes {
  typename L::F sx, sy, sz, nx, ny, nz;
  typename L::M can_blind;
  typename L::F mx, my, mz, moon_illumination, n_dot_s;
};

template <class L>
STPLACE_KERNEL_INLINE typename L::F dot(typename L::F ex, typename L::F ey, typename L::F ez,
                                        typename L::F x, typename L::F y, typename L::F z) {
  return L::add(L::add(L::mul(ex, x), L::mul(ey, y)), L::mul(ez, z));
}

template <class L, bool kMoon, bool kDark, bool kMoonPhase>
STPLACE_KERNEL_INLINE StepLanes<L> load_step(const HistoryView& h, std::size_t k) {
  StepLanes<L> s{L::load(h.sun_x + k),
                 L::load(h.sun_y + k),
                 L::load(h.sun_z + k),
                 L::load(h.nadir_x + k),
                 L::load(h.nadir_y + k),
                 L::load(h.nadir_z + k),
                 L::bytes_nonzero(h.sun_can_blind + k),
                 {},
                 {},
                 {},
                 {},
                 {}};
  if constexpr (kMoon) {
    s.mx = L::load(h.moon_x + k), s.my = L::load(h.moon_y + k), s.mz = L::load(h.moon_z + k);
    if constexpr (kMoonPhase) s.moon_illumination = L::load(h.moon_illumination + k);
  }
  if constexpr (kDark) s.n_dot_s = dot<L>(s.nx, s.ny, s.nz, s.sx, s.sy, s.sz);
  return s;
}

template <class L, bool kMoon, bool kDark, bool kMoonPhase>
STPLACE_KERNEL_INLINE StepLanes<L> load_step(const MapTile& t, std::size_t j) {
  StepLanes<L> s{L::load_aligned(t.sx + j),
                 L::load_aligned(t.sy + j),
                 L::load_aligned(t.sz + j),
                 L::load_aligned(t.nx + j),
                 L::load_aligned(t.ny + j),
                 L::load_aligned(t.nz + j),
                 L::ints_nonzero(t.can_blind + j),
                 {},
                 {},
                 {},
                 {},
                 {}};
  if constexpr (kMoon) {
    s.mx = L::load_aligned(t.mx + j), s.my = L::load_aligned(t.my + j);
    s.mz = L::load_aligned(t.mz + j);
    if constexpr (kMoonPhase) s.moon_illumination = L::load_aligned(t.moon_illumination + j);
  }
  if constexpr (kDark) s.n_dot_s = dot<L>(s.nx, s.ny, s.nz, s.sx, s.sy, s.sz);
  return s;
}

/// The Earth's limb from the satellite for one limb radius: sin and cos of rho_E, and
/// cos(rho_E + extra) for the lit and the dark limb.
template <class L>
struct EarthLimits {
  typename L::F sin_rho, cos_rho, lit, dark;
};

template <class L>
STPLACE_KERNEL_INLINE EarthLimits<L> earth_limits(typename L::F limb_radius_m,
                                                  typename L::F inv_radius_per_m,
                                                  typename L::F cos_extra, typename L::F sin_extra,
                                                  typename L::F cos_extra_dark,
                                                  typename L::F sin_extra_dark, bool dark) {
  const typename L::F one = L::set1(1.0f), zero = L::set1(0.0f);
  EarthLimits<L> g;
  g.sin_rho = L::min(L::mul(limb_radius_m, inv_radius_per_m), one);
  g.cos_rho = L::sqrt(L::max(L::sub(one, L::mul(g.sin_rho, g.sin_rho)), zero));
  g.lit = L::sub(L::mul(g.cos_rho, cos_extra), L::mul(g.sin_rho, sin_extra));
  g.dark =
      dark ? L::sub(L::mul(g.cos_rho, cos_extra_dark), L::mul(g.sin_rho, sin_extra_dark)) : g.lit;
  return g;
}

/// One tracker's constants in every lane.
template <class L>
struct TestLanes {
  typename L::F ex, ey, ez, cos_sun, cos_extra, sin_extra, limb_radius;
  typename L::F cos_extra_dark, sin_extra_dark, cos_moon, moon_min_illumination;
  bool limit_as_previous;
};

/// One tracker's constants as floats (TrackerTest's, without its constructor).
struct TestFloats {
  float ex, ey, ez, cos_sun, cos_extra, sin_extra, limb_radius;
  float cos_extra_dark, sin_extra_dark, cos_moon, moon_min_illumination;
};

template <class L, class Test>
STPLACE_KERNEL_INLINE TestLanes<L> lanes_of(const Test& c, std::uint8_t limit_as_previous) {
  return {L::set1(c.ex),
          L::set1(c.ey),
          L::set1(c.ez),
          L::set1(c.cos_sun),
          L::set1(c.cos_extra),
          L::set1(c.sin_extra),
          L::set1(c.limb_radius),
          L::set1(c.cos_extra_dark),
          L::set1(c.sin_extra_dark),
          L::set1(c.cos_moon),
          L::set1(c.moon_min_illumination),
          limit_as_previous != 0};
}

template <class L>
struct Verdict {
  typename L::M blinded, blocked, moon;
  template <bool kMoon>
  STPLACE_KERNEL_INLINE typename L::M clear() const {
    const typename L::M blind = L::mask_or(blinded, blocked);
    if constexpr (kMoon) return L::mask_not(L::mask_or(blind, moon));
    return L::mask_not(blind);
  }
};

/// The tracker test (the comment at the top) for the tracker c at the steps s, the
/// limb geometry g of its limb radius. The limb point nearest e is lit when
/// P . S > 0, P = -R_a n + d u (docs/model.md 12); divided by |r| and multiplied by
/// |e - (e . n) n| (>= 0) that is cos rho (e.S - (e.n)(n.S)) > sin rho (n.S) |e - (e.n) n|.
template <class L, bool kMoon, bool kDark, bool kMoonPhase>
STPLACE_KERNEL_INLINE Verdict<L> sky_test(const TestLanes<L>& c, const StepLanes<L>& s,
                                          const EarthLimits<L>& g) {
  const typename L::F to_sun = dot<L>(c.ex, c.ey, c.ez, s.sx, s.sy, s.sz);
  const typename L::F to_nadir = dot<L>(c.ex, c.ey, c.ez, s.nx, s.ny, s.nz);
  Verdict<L> v{L::ge_where(s.can_blind, to_sun, c.cos_sun), L::gt(to_nadir, g.lit), L::none()};
  if constexpr (kDark) {
    // Blocked by the lit limb's limit, and by the dark one's: where they agree the limb
    // does not matter. Only vectors with a lane between the two limits work out which
    // limb is nearest (most have none); the decisions are the same either way.
    const typename L::M by_dark = L::gt(to_nadir, g.dark);
    if (L::any(L::mask_xor(v.blocked, by_dark))) {
      const typename L::F across =
          L::sqrt(L::max(L::sub(L::set1(1.0f), L::mul(to_nadir, to_nadir)), L::set1(0.0f)));
      const typename L::M lit =
          L::gt(L::mul(g.cos_rho, L::sub(to_sun, L::mul(to_nadir, s.n_dot_s))),
                L::mul(L::mul(g.sin_rho, s.n_dot_s), across));
      v.blocked = L::mask_or(L::mask_and(lit, v.blocked), L::mask_and(L::mask_not(lit), by_dark));
    }
  }
  if constexpr (kMoon) {
    const typename L::F to_moon = dot<L>(c.ex, c.ey, c.ez, s.mx, s.my, s.mz);
    if constexpr (kMoonPhase)
      v.moon =
          L::ge_where(L::ge(s.moon_illumination, c.moon_min_illumination), to_moon, c.cos_moon);
    else
      v.moon = L::ge(to_moon, c.cos_moon);
  }
  return v;
}

/// Counts of a mask's set lanes, kept in vector lanes (one add a vector).
template <class L>
struct LaneCounter {
  typename L::I lanes;
  // Not a default member initialiser: an implicit constructor would be compiled
  // without the file's target pragma.
  LaneCounter() : lanes(L::izero()) {}
  void add(typename L::M m) { lanes = L::add_where(lanes, m); }
  std::uint64_t total() const { return L::lane_sum(lanes); }
};

/// The same by popcount (where comparisons land in mask registers).
template <class L>
struct PopCounter {
  std::uint64_t n = 0;
  void add(typename L::M m) { n += L::count(m); }
  std::uint64_t total() const { return n; }
};

template <class L>
using PlacementCounter =
    typename Choose<L::kPopcountPlacement, PopCounter<L>, LaneCounter<L>>::type;

template <class L>
STPLACE_KERNEL_INLINE void prefetch_ahead(const HistoryView& h, std::size_t k) {
  const std::size_t p = k + kPrefetchSteps;
  if (p + 16 > h.steps) return;
  const float* arrays[] = {h.sun_x + p,   h.sun_y + p,   h.sun_z + p,           h.nadir_x + p,
                           h.nadir_y + p, h.nadir_z + p, h.inv_radius_per_m + p};
  for (const float* a : arrays) L::prefetch(a);
  if (p % 64 == 0) L::prefetch(h.sun_can_blind + p);
}

/// Steps [k, end) of the tile that starts at `begin`, whole vectors of L only;
/// k is left at the first step not done. kTrackers > 0: the tracker count known
/// at compile time (the loop unrolls and the trackers' constants stay in
/// registers); 0: any count up to kMaxTrackers.
/// The features a pass evaluates: switched on at compile time, so that a placement
/// without the Moon or the dark limb runs exactly the code it ran before they existed.
template <bool kMoonOn, bool kDarkOn, bool kMoonPhaseOn>
struct Features {
  static constexpr bool kMoon = kMoonOn, kDark = kDarkOn, kMoonPhase = kMoonPhaseOn;
};

/// Steps [k, end) of the tile that starts at `begin`, whole vectors of L only;
/// k is left at the first step not done. kTrackers > 0: the tracker count known
/// at compile time (the loop unrolls and the trackers' constants stay in
/// registers); 0: any count up to kMaxTrackers. The history's pointers and the
/// trackers' constants are local copies: the byte stores into coverage could
/// otherwise alias them, and the compiler would reload them at every step.
template <class L, class X, std::size_t kTrackers, bool kSkyOnly, bool kCauses>
void placement_steps(const HistoryView& history, std::size_t begin, std::size_t& k, std::size_t end,
                     const TestsView& p, std::uint8_t* coverage, TrackerCounts* counts,
                     std::uint64_t* at_least, std::uint64_t* sky_bits, std::uint8_t* causes) {
  constexpr std::size_t kMax = kTrackers ? kTrackers : kMaxTrackers;
  const std::size_t T = kTrackers ? kTrackers : p.count;
  const HistoryView h = history;
  // Fixed counts keep every tracker's lanes; any count keeps the floats and broadcasts.
  using Constants = typename Choose<kTrackers != 0, TestLanes<L>, TestFloats>::type;
  Constants tests[kMax];
  std::uint8_t same[kMax];
  for (std::size_t t = 0; t < T; ++t) {
    const TrackerTest& c = p.tests[t];
    same[t] = p.limit_as_previous[t];
    if constexpr (kTrackers != 0)
      tests[t] = lanes_of<L>(c, same[t]);
    else
      tests[t] = {c.ex,
                  c.ey,
                  c.ez,
                  c.cos_sun,
                  c.cos_extra,
                  c.sin_extra,
                  c.limb_radius,
                  c.cos_extra_dark,
                  c.sin_extra_dark,
                  c.cos_moon,
                  c.moon_min_illumination};
  }
  PlacementCounter<L> sun_n[kMax], earth_n[kMax], sky_n[kMax], moon_n[X::kMoon ? kMax : 1];
  for (; k + L::kWidth <= end; k += L::kWidth) {
    if constexpr (L::kPrefetch)
      if (k % 16 == 0) prefetch_ahead<L>(h, k);
    const StepLanes<L> s = load_step<L, X::kMoon, X::kDark, X::kMoonPhase>(h, k);
    const typename L::F inv_r = L::load(h.inv_radius_per_m + k);
    typename L::I c_k = L::izero();
    EarthLimits<L> g{};
    for (std::size_t t = 0; t < T; ++t) {
      TestLanes<L> c;
      if constexpr (kTrackers != 0)
        c = tests[t];
      else
        c = lanes_of<L>(tests[t], same[t]);
      if (t == 0 || !c.limit_as_previous)  // t == 0: known when the loop unrolls
        g = earth_limits<L>(c.limb_radius, inv_r, c.cos_extra, c.sin_extra, c.cos_extra_dark,
                            c.sin_extra_dark, X::kDark);
      const Verdict<L> v = sky_test<L, X::kMoon, X::kDark, X::kMoonPhase>(c, s, g);
      const typename L::M clear = v.template clear<X::kMoon>();
      if constexpr (!kSkyOnly) {
        sun_n[t].add(v.blinded);
        earth_n[t].add(v.blocked);
        if constexpr (X::kMoon) moon_n[t].add(v.moon);
      }
      sky_n[t].add(clear);
      c_k = L::add_where(c_k, clear);
      if (sky_bits)  // bit j % 64 of word j / 64 of row t: tracker t sees sky
        sky_bits[t * kTileWords + (k - begin) / 64] |= std::uint64_t{L::bits(clear)}
                                                       << ((k - begin) % 64);
      if constexpr (kCauses) {  // one tracker: 1 Sun-blinded | 2 Earth-blocked | 4 Moon-blinded
        typename L::I cause = L::add_where(L::izero(), v.blinded);
        cause = L::add_where(L::add_where(cause, v.blocked), v.blocked);
        if constexpr (X::kMoon)
          for (int i = 0; i < 4; ++i) cause = L::add_where(cause, v.moon);
        L::store_bytes(causes + (k - begin), cause);
      }
    }
    const std::size_t j = k - begin;
    L::store_bytes(coverage + j, c_k);
    if (at_least)  // bit j % 64 of word j / 64 of row m: c_k > m - 1
      for (std::size_t m = 0; m < T; ++m)
        at_least[m * kTileWords + j / 64] |=
            std::uint64_t{L::bits_above(c_k, static_cast<std::uint32_t>(m))} << (j % 64);
  }
  for (std::size_t t = 0; t < T; ++t) {
    counts[t].sun += sun_n[t].total();
    counts[t].earth += earth_n[t].total();
    counts[t].sky += sky_n[t].total();
    if constexpr (X::kMoon) counts[t].moon += moon_n[t].total();
  }
}

template <class X, std::size_t kTrackers, bool kSkyOnly, bool kCauses>
void placement_for(const HistoryView& h, std::size_t begin, std::size_t end, const TestsView& p,
                   std::uint8_t* coverage, TrackerCounts* counts, std::uint64_t* at_least,
                   std::uint64_t* sky_bits, std::uint8_t* causes) {
  std::size_t k = begin;
  placement_steps<Lanes, X, kTrackers, kSkyOnly, kCauses>(h, begin, k, end, p, coverage, counts,
                                                          at_least, sky_bits, causes);
  placement_steps<ScalarLanes, X, kTrackers, kSkyOnly, kCauses>(h, begin, k, end, p, coverage,
                                                                counts, at_least, sky_bits, causes);
}

template <class X, bool kSkyOnly>
void placement_with(const HistoryView& h, std::size_t begin, std::size_t end, const TestsView& p,
                    std::uint8_t* coverage, TrackerCounts* counts, std::uint64_t* at_least,
                    std::uint64_t* sky_bits, std::uint8_t* causes) {
  if (causes)  // only for one tracker (evaluate_tracker)
    return placement_for<X, 1, false, true>(h, begin, end, p, coverage, counts, at_least, sky_bits,
                                            causes);
  switch (p.count) {
    case 1:
      return placement_for<X, 1, kSkyOnly, false>(h, begin, end, p, coverage, counts, at_least,
                                                  sky_bits, nullptr);
    case 2:
      return placement_for<X, 2, kSkyOnly, false>(h, begin, end, p, coverage, counts, at_least,
                                                  sky_bits, nullptr);
    case 3:
      return placement_for<X, 3, kSkyOnly, false>(h, begin, end, p, coverage, counts, at_least,
                                                  sky_bits, nullptr);
    case 4:
      return placement_for<X, 4, kSkyOnly, false>(h, begin, end, p, coverage, counts, at_least,
                                                  sky_bits, nullptr);
    default:
      return placement_for<X, 0, kSkyOnly, false>(h, begin, end, p, coverage, counts, at_least,
                                                  sky_bits, nullptr);
  }
}

template <class X>
void placement_features(const HistoryView& h, std::size_t begin, std::size_t end,
                        const TestsView& p, std::uint8_t* coverage, TrackerCounts* counts,
                        bool sky_only, std::uint64_t* at_least, std::uint64_t* sky_bits,
                        std::uint8_t* causes) {
  if (sky_only)
    placement_with<X, true>(h, begin, end, p, coverage, counts, at_least, sky_bits, causes);
  else
    placement_with<X, false>(h, begin, end, p, coverage, counts, at_least, sky_bits, causes);
}

void placement(const HistoryView& h, std::size_t begin, std::size_t end, const TestsView& p,
               std::uint8_t* coverage, TrackerCounts* counts, bool sky_only,
               std::uint64_t* at_least, std::uint64_t* sky_bits, std::uint8_t* causes) {
  if (!p.moon && !p.dark_limb)
    return placement_features<Features<false, false, false>>(h, begin, end, p, coverage, counts,
                                                             sky_only, at_least, sky_bits, causes);
  if (!p.moon)
    return placement_features<Features<false, true, false>>(h, begin, end, p, coverage, counts,
                                                            sky_only, at_least, sky_bits, causes);
  if (p.moon_phase)  // rare: a tracker with a least Moon illumination; every feature on
    return placement_features<Features<true, true, true>>(h, begin, end, p, coverage, counts,
                                                          sky_only, at_least, sky_bits, causes);
  if (!p.dark_limb)
    return placement_features<Features<true, false, false>>(h, begin, end, p, coverage, counts,
                                                            sky_only, at_least, sky_bits, causes);
  placement_features<Features<true, true, false>>(h, begin, end, p, coverage, counts, sky_only,
                                                  at_least, sky_bits, causes);
}

template <class L>
void at_most_steps(const float* x, std::size_t& j, std::size_t n, float limit,
                   std::uint64_t* bits) {
  const typename L::F lim = L::set1(limit);
  for (; j + L::kWidth <= n; j += L::kWidth)
    bits[j / 64] |= std::uint64_t{L::bits(L::ge(lim, L::load(x + j)))} << (j % 64);
}

std::uint64_t count_bits(const std::uint64_t* words, std::size_t n) {
  std::uint64_t total = 0;
  for (std::size_t w = 0; w < n; ++w)
    total += static_cast<std::uint64_t>(__builtin_popcountll(words[w]));
  return total;
}

void at_most_bits(const float* x, std::size_t n, float limit, std::uint64_t* bits) {
  std::size_t j = 0;
  at_most_steps<Lanes>(x, j, n, limit, bits);
  at_most_steps<ScalarLanes>(x, j, n, limit, bits);
}

template <class L>
void at_least_steps(const std::uint8_t* coverage, std::size_t& j, std::size_t to, std::size_t T,
                    std::uint64_t* at_least) {
  for (; j + L::kWidth <= to; j += L::kWidth) {
    const typename L::I c = L::load_bytes(coverage + j);
    for (std::size_t m = 0; m < T; ++m)
      at_least[m * kTileWords + j / 64] |=
          std::uint64_t{L::bits_above(c, static_cast<std::uint32_t>(m))} << (j % 64);
  }
}

void at_least_bits(const std::uint8_t* coverage, std::size_t from, std::size_t to, std::size_t T,
                   std::uint64_t* at_least) {
  std::size_t j = from;
  const std::size_t aligned = (from + Lanes::kWidth - 1) / Lanes::kWidth * Lanes::kWidth;
  at_least_steps<ScalarLanes>(coverage, j, aligned < to ? aligned : to, T, at_least);
  at_least_steps<Lanes>(coverage, j, to, T, at_least);
  at_least_steps<ScalarLanes>(coverage, j, to, T, at_least);
}

/// Directions d .. d + kMapDirections - 1 over one map tile (a direction past
/// the end repeats the last one and is not kept): each tile load serves them all.
template <class L, class X, bool kMasked>
void directions_block(const MapTile& t, const float* dir_x, const float* dir_y, const float* dir_z,
                      std::size_t d, std::size_t D, const DirectionCounts& out) {
  constexpr std::size_t kAt = L::kMapDirections;
  TestLanes<L> c[kAt];
  LaneCounter<L> sun[kAt], earth[kAt], blind[kAt], masked[kAt], moon[X::kMoon ? kAt : 1];
  for (std::size_t i = 0; i < kAt; ++i) {
    const std::size_t e = d + i < D ? d + i : D - 1;
    c[i] = lanes_of<L>(t.test, 0);
    c[i].ex = L::set1(dir_x[e]), c[i].ey = L::set1(dir_y[e]), c[i].ez = L::set1(dir_z[e]);
  }
  for (std::size_t j = 0; j < t.padded; j += L::kWidth) {
    const StepLanes<L> s = load_step<L, X::kMoon, X::kDark, X::kMoonPhase>(t, j);
    const EarthLimits<L> g{
        L::load_aligned(t.sin_rho + j), L::load_aligned(t.cos_rho + j),
        L::load_aligned(t.cos_limit + j),
        X::kDark ? L::load_aligned(t.cos_limit_dark + j) : L::load_aligned(t.cos_limit + j)};
    typename L::M in_mask{};
    if constexpr (kMasked) in_mask = L::ints_nonzero(t.mask + j);
    for (std::size_t i = 0; i < kAt; ++i) {
      const Verdict<L> v = sky_test<L, X::kMoon, X::kDark, X::kMoonPhase>(c[i], s, g);
      sun[i].add(v.blinded);
      earth[i].add(v.blocked);
      blind[i].add(L::mask_not(v.template clear<X::kMoon>()));
      if constexpr (X::kMoon) moon[i].add(v.moon);
      if constexpr (kMasked) masked[i].add(L::mask_and(v.template clear<X::kMoon>(), in_mask));
    }
  }
  const auto n = static_cast<std::uint32_t>(t.steps);
  for (std::size_t i = 0; i < kAt && d + i < D; ++i) {
    out.sun[d + i] += static_cast<std::uint32_t>(sun[i].total());
    out.earth[d + i] += static_cast<std::uint32_t>(earth[i].total());
    out.sky[d + i] += n - static_cast<std::uint32_t>(blind[i].total());
    if constexpr (kMasked) out.masked[d + i] += static_cast<std::uint32_t>(masked[i].total());
    if constexpr (X::kMoon)
      if (out.moon) out.moon[d + i] += static_cast<std::uint32_t>(moon[i].total());
  }
}

template <class X, bool kMasked>
void directions_for(const MapTile& t, const float* dir_x, const float* dir_y, const float* dir_z,
                    std::size_t D, const DirectionCounts& out) {
  for (std::size_t d = 0; d < D; d += Lanes::kMapDirections)
    directions_block<Lanes, X, kMasked>(t, dir_x, dir_y, dir_z, d, D, out);
}

template <class X>
void directions_with(const MapTile& t, bool with_mask, const float* dir_x, const float* dir_y,
                     const float* dir_z, std::size_t D, const DirectionCounts& out) {
  if (with_mask)
    directions_for<X, true>(t, dir_x, dir_y, dir_z, D, out);
  else
    directions_for<X, false>(t, dir_x, dir_y, dir_z, D, out);
}

void directions(const MapTile& t, bool with_mask, const float* dir_x, const float* dir_y,
                const float* dir_z, std::size_t D, const DirectionCounts& out) {
  if (!t.moon && !t.dark_limb)
    return directions_with<Features<false, false, false>>(t, with_mask, dir_x, dir_y, dir_z, D,
                                                          out);
  // The map of one tracker's exclusions: every feature it has, in one instantiation.
  directions_with<Features<true, true, true>>(t, with_mask, dir_x, dir_y, dir_z, D, out);
}
