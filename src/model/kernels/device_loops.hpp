// The device kernels (docs/model.md 17), written once over a double-lane traits type D
// (ScalarDoubles in lanes_scalar.hpp says what it provides) and included by each
// kernels_<set>.cpp after kernel_loops.hpp, whose rules hold here: no inline function from
// outside, builtins only.
//
// The devices decide in double precision, the history's floats widened, exactly as the
// scalar form did before the kernels (device_step still is that form), so every path takes
// the same decision at every step. Their sums are of values rounded to multiples of
// kDeviceQuantum by adding and subtracting 2^16 (round to nearest, |v| < 2^16): a tile's
// sum (at most 1024 values near 1) is then exact in double, in whatever order the lanes
// add it.
//
//   radiator:  Sun-free = eclipse | shaded | d . S_B < -sin(margin);
//              F = the table's bilinear interpolation at u = R_E / |r|, c = d . N_B
//   relay:     linked = OR over relays of |u|^2 > 0.5 & d . u >= cos(cone) & !cut
//   panel:     power = 0 in eclipse or shaded, else max(0, d . S_B)

template <class D>
STPLACE_KERNEL_INLINE typename D::D quantized(typename D::D v) {
  const typename D::D magic = D::set1(kDeviceQuantumRound);
  return D::sub(D::add(v, magic), magic);
}

template <class D>
STPLACE_KERNEL_INLINE typename D::D dot_widened(double ax, double ay, double az, const float* x,
                                                const float* y, const float* z, std::size_t k) {
  return D::add(D::add(D::mul(D::set1(ax), D::widen(x + k)), D::mul(D::set1(ay), D::widen(y + k))),
                D::mul(D::set1(az), D::widen(z + k)));
}

STPLACE_KERNEL_INLINE void load_rows(ViewFactorRows& rows, std::int32_t j) {
  rows.j = j;
  rows.at = rows.pairs(static_cast<std::size_t>(j));
}

/// Where the view factor's steps are: the row index, the column index and the weights.
template <class D>
struct TablePoint {
  typename D::X j, i;
  typename D::D wu, wc;
};

template <class D>
STPLACE_KERNEL_INLINE TablePoint<D> table_point(typename D::D cos_phi, typename D::D inv_H) {
  const typename D::D zero = D::set1(0.0), one = D::set1(1.0);
  const typename D::D fu =
      D::mul(D::min(D::max(inv_H, zero), one), D::set1(static_cast<double>(kViewFactorRows)));
  const typename D::D fc = D::mul(D::add(D::min(D::max(cos_phi, D::set1(-1.0)), one), one),
                                  D::set1(0.5 * static_cast<double>(kViewFactorColumns)));
  TablePoint<D> p;
  p.j = D::min_index(D::truncate(fu), static_cast<std::int32_t>(kViewFactorRows) - 1);
  p.i = D::min_index(D::truncate(fc), static_cast<std::int32_t>(kViewFactorColumns) - 1);
  p.wu = D::sub(fu, D::to_double(p.j));
  p.wc = D::sub(fc, D::to_double(p.i));
  return p;
}

template <class D>
STPLACE_KERNEL_INLINE typename D::D table_value(const ViewFactorRows& rows,
                                                const TablePoint<D>& p) {
  typename D::D lo0, hi0, lo1, hi1;  // the cell's corners: four doubles from rows.at + 2i
  D::corners(rows.at, p.i, lo0, hi0, lo1, hi1);
  const typename D::D below = D::add(lo0, D::mul(p.wc, D::sub(lo1, lo0)));
  const typename D::D above = D::add(hi0, D::mul(p.wc, D::sub(hi1, hi0)));
  return D::add(below, D::mul(p.wu, D::sub(above, below)));
}

/// Steps [k, end) in whole vectors of D (k left at the first step not done).
template <class D, bool kViewFactor>
void radiator_steps(const HistoryView& h, std::size_t& k, std::size_t end, const RadiatorTest& t,
                    ViewFactorRows& rows, DeviceTally& tally) {
  const typename D::D below = D::set1(t.sun_free_below), R_E = D::set1(t.earth_radius_m);
  typename D::D sum = D::set1(0.0);
  std::uint64_t good = 0;
  for (; k + D::kWidth <= end; k += D::kWidth) {
    typename D::M free =
        D::mask_or(D::bytes_nonzero(h.eclipse + k),
                   D::lt(dot_widened<D>(t.ax, t.ay, t.az, h.sun_x, h.sun_y, h.sun_z, k), below));
    if (t.shaded) free = D::mask_or(free, D::bytes_nonzero(t.shaded + k));
    good += D::count(free);
    if constexpr (kViewFactor) {
      const TablePoint<D> p =
          table_point<D>(dot_widened<D>(t.ax, t.ay, t.az, h.nadir_x, h.nadir_y, h.nadir_z, k),
                         D::mul(R_E, D::widen(h.inv_radius_per_m + k)));
      if (!D::all_equal(p.j, rows.j)) {
        if (!D::all_equal(p.j, D::first(p.j))) {  // the lanes straddle two rows: one by one
          std::size_t s = k;
          DeviceTally one;
          radiator_steps<ScalarDoubles, true>(h, s, k + D::kWidth, t, rows, one);
          tally.sum += one.sum;  // exact: the order does not matter (its count is `free`'s)
          continue;
        }
        load_rows(rows, D::first(p.j));
      }
      sum = D::add(sum, quantized<D>(table_value<D>(rows, p)));
    }
  }
  tally.good += good;
  tally.sum += D::lane_sum(sum);
}

template <bool kViewFactor>
void radiator_for(const HistoryView& h, std::size_t begin, std::size_t end, const RadiatorTest& t,
                  ViewFactorRows& rows, DeviceTally& tally) {
  std::size_t k = begin;
  radiator_steps<Doubles, kViewFactor>(h, k, end, t, rows, tally);
  radiator_steps<ScalarDoubles, kViewFactor>(h, k, end, t, rows, tally);
}

void radiator(const HistoryView& h, std::size_t begin, std::size_t end, const RadiatorTest& t,
              ViewFactorRows& rows, DeviceTally& tally) {
  if (t.view_factor)
    radiator_for<true>(h, begin, end, t, rows, tally);
  else
    radiator_for<false>(h, begin, end, t, rows, tally);
}

/// A relay test's columns as local copies (through the RelayTest's arrays the compiler
/// loaded every pointer again at every step, the stores to `linked` possibly aliasing them).
struct RelayColumns {
  const float *x[kRelaysPerCall], *y[kRelaysPerCall], *z[kRelaysPerCall];
  const std::uint8_t* cut[kRelaysPerCall];
  std::size_t n;
  explicit RelayColumns(const RelayTest& t) : n(t.relays) {
    for (std::size_t i = 0; i < n; ++i)
      x[i] = t.x[i], y[i] = t.y[i], z[i] = t.z[i], cut[i] = t.cut[i];
  }
};

/// kUnitTest: the |u|^2 > 0.5 test (a hidden relay is stored as zero). With the cone under
/// 90 deg (cos_cone > 0) it is implied, d . 0 = 0 < cos_cone, and left out.
template <class D, bool kUnitTest>
void relay_steps(const HistoryView&, std::size_t begin, std::size_t& k, std::size_t end,
                 const RelayTest& t, std::uint64_t* linked) {
  const typename D::D half = D::set1(0.5), cos_cone = D::set1(t.cos_cone);
  const RelayColumns r(t);
  for (; k + D::kWidth <= end; k += D::kWidth) {
    typename D::M any = D::none();
    for (std::size_t i = 0; i < r.n; ++i) {
      const typename D::D ux = D::widen(r.x[i] + k), uy = D::widen(r.y[i] + k),
                          uz = D::widen(r.z[i] + k);
      const typename D::D along = D::add(
          D::add(D::mul(D::set1(t.ax), ux), D::mul(D::set1(t.ay), uy)), D::mul(D::set1(t.az), uz));
      typename D::M ok = D::ge(along, cos_cone);
      if constexpr (kUnitTest)
        ok = D::mask_and(
            ok, D::gt(D::add(D::add(D::mul(ux, ux), D::mul(uy, uy)), D::mul(uz, uz)), half));
      if (r.cut[i]) ok = D::mask_and(ok, D::mask_not(D::bytes_nonzero(r.cut[i] + k)));
      any = D::mask_or(any, ok);
    }
    const std::size_t j = k - begin;
    linked[j / 64] |= std::uint64_t{D::bits(any)} << (j % 64);
  }
}

/// The relay test in single-precision lanes L (twice the steps of D's), deciding as the
/// double test does: a vector with a lane in the band between sure_not and sure_linked is
/// done again by relay_steps (kernel_args.hpp's RelayTest says why the band suffices). The
/// |u|^2 > 0.5 test decides alike in either precision (u is 0 or within 1e-7 of unit).
/// kRelays > 0: the relay count known at compile time (the loop unrolls, the columns stay
/// in registers); 0: any count up to kRelaysPerCall.
template <class L, bool kUnitTest, std::size_t kRelays>
void relay_steps_float(const HistoryView& h, std::size_t begin, std::size_t& k, std::size_t end,
                       const RelayTest& t, std::uint64_t* linked) {
  const typename L::F half = L::set1(0.5f), sure = L::set1(t.sure_linked),
                      sure_not = L::set1(t.sure_not);
  const typename L::F ax = L::set1(t.fx), ay = L::set1(t.fy), az = L::set1(t.fz);
  const RelayColumns r(t);
  for (; k + L::kWidth <= end; k += L::kWidth) {
    typename L::M any = L::none(), unsure = L::none();
    const std::size_t n = kRelays ? kRelays : r.n;
    if constexpr (L::kPrefetch)  // the relays' columns are not the trackers': not in cache
      if (k % 16 == 0 && k + kPrefetchSteps + 16 <= t.steps)
        for (std::size_t i = 0; i < n; ++i) {
          L::prefetch(r.x[i] + k + kPrefetchSteps), L::prefetch(r.y[i] + k + kPrefetchSteps);
          L::prefetch(r.z[i] + k + kPrefetchSteps);
        }
    for (std::size_t i = 0; i < n; ++i) {
      const typename L::F ux = L::load(r.x[i] + k), uy = L::load(r.y[i] + k),
                          uz = L::load(r.z[i] + k);
      const typename L::F along = dot<L>(ax, ay, az, ux, uy, uz);
      typename L::M open = L::mask_not(L::none());
      if constexpr (kUnitTest) open = L::gt(dot<L>(ux, uy, uz, ux, uy, uz), half);
      if (r.cut[i]) open = L::mask_and(open, L::mask_not(L::bytes_nonzero(r.cut[i] + k)));
      any = L::mask_or(any, L::mask_and(open, L::ge(along, sure)));
      unsure = L::mask_or(
          unsure, L::mask_and(open, L::mask_xor(L::ge(along, sure_not), L::ge(along, sure))));
    }
    const std::size_t j = k - begin;
    if (L::any(unsure)) {  // rare: a relay at the cone's edge
      std::size_t s = k;
      relay_steps<Doubles, kUnitTest>(h, begin, s, k + L::kWidth, t, linked);
      continue;
    }
    linked[j / 64] |= std::uint64_t{L::bits(any)} << (j % 64);
  }
}

template <bool kUnitTest>
void relay_for(const HistoryView& h, std::size_t begin, std::size_t end, const RelayTest& t,
               std::uint64_t* linked) {
  std::size_t k = begin;
  if (t.relays == 1)
    relay_steps_float<Lanes, kUnitTest, 1>(h, begin, k, end, t, linked);
  else if (t.relays == 2)
    relay_steps_float<Lanes, kUnitTest, 2>(h, begin, k, end, t, linked);
  else
    relay_steps_float<Lanes, kUnitTest, 0>(h, begin, k, end, t, linked);
  relay_steps<ScalarDoubles, kUnitTest>(h, begin, k, end, t, linked);
}

void relay(const HistoryView& h, std::size_t begin, std::size_t end, const RelayTest& t,
           std::uint64_t* linked) {
  if (t.cos_cone > 0)
    relay_for<false>(h, begin, end, t, linked);
  else
    relay_for<true>(h, begin, end, t, linked);
}

/// kByMode: the power and the steps by attitude mode as well (the report's table).
template <class D, bool kByMode>
void panel_steps(const HistoryView& h, std::size_t& k, std::size_t end, const PanelTest& t,
                 DeviceTally& tally) {
  const typename D::D zero = D::set1(0.0);
  typename D::D sum = zero, mode_sum[4] = {zero, zero, zero, zero};
  std::uint64_t sunlit = 0, mode_steps[4] = {0, 0, 0, 0};
  for (; k + D::kWidth <= end; k += D::kWidth) {
    const typename D::M dark = D::bytes_nonzero(h.eclipse + k);
    typename D::M none = dark;
    if (t.shaded) none = D::mask_or(none, D::bytes_nonzero(t.shaded + k));
    const typename D::D p = quantized<D>(D::select(
        none, zero, D::max(dot_widened<D>(t.ax, t.ay, t.az, h.sun_x, h.sun_y, h.sun_z, k), zero)));
    sum = D::add(sum, p);
    sunlit += D::count(D::mask_not(dark));
    if constexpr (kByMode)
      for (std::uint8_t m = 0; m < 4; ++m) {
        const typename D::M in = D::bytes_equal(h.mode + k, m);
        mode_sum[m] = D::add(mode_sum[m], D::select(in, p, zero));
        mode_steps[m] += D::count(in);
      }
  }
  tally.sum += D::lane_sum(sum);
  tally.good += sunlit;
  for (int m = 0; m < 4; ++m) {
    tally.mode_sum[m] += D::lane_sum(mode_sum[m]);
    tally.mode_steps[m] += mode_steps[m];
  }
}

void panel(const HistoryView& h, std::size_t begin, std::size_t end, const PanelTest& t,
           DeviceTally& tally) {
  std::size_t k = begin;
  if (t.by_mode) {
    panel_steps<Doubles, true>(h, k, end, t, tally);
    panel_steps<ScalarDoubles, true>(h, k, end, t, tally);
  } else {
    panel_steps<Doubles, false>(h, k, end, t, tally);
    panel_steps<ScalarDoubles, false>(h, k, end, t, tally);
  }
}

// The star test's cube-map cells (docs/model.md 21; stars.hpp says how a direction's cell
// and sub-cell are found): a head's boresight e in J2000 axes at each step, C_JB e from
// the history's nine rows, then its cell and sub-cell, in double lanes by cube_cells' own
// operations, so that every path finds the cell the scalar form finds.
/// kStates: each step's state from StarField::Tables (slot, fine) into state[k], where
/// the sub-cell goes into sub[k] otherwise; the cell into cell[k] either way.
template <class D, bool kStates>
void star_cell_steps(const double* dcm, std::size_t stride, std::size_t& k, std::size_t n,
                     const double* e, const std::uint32_t* slot, const std::uint64_t* fine,
                     std::uint32_t* cell, std::uint32_t* sub, std::uint8_t* state) {
  const typename D::D ex = D::set1(e[0]), ey = D::set1(e[1]), ez = D::set1(e[2]);
  const typename D::D zero = D::set1(0.0), one = D::set1(1.0);
  const typename D::D cells = D::set1(static_cast<double>(kStarCells * kStarSubCells));
  const typename D::D per_face = D::set1(static_cast<double>(kStarCells));
  const typename D::D per_cell = D::set1(static_cast<double>(kStarSubCells));
  const typename D::D to_cell = D::set1(1.0 / static_cast<double>(kStarSubCells));
  const auto index = [&](typename D::D w) {  // fine_index: (w + 1) 0.5 kFine, clamped
    const typename D::D f = D::max(D::mul(D::mul(D::add(w, one), D::set1(0.5)), cells), zero);
    return D::to_double(
        D::min_index(D::truncate(f), static_cast<std::int32_t>(kStarCells * kStarSubCells) - 1));
  };
  for (; k + D::kWidth <= n; k += D::kWidth) {
    const double* p = dcm + k;
    const auto row = [&](std::size_t r) { return D::load(p + r * stride); };
    const typename D::D jx =
        D::add(D::add(D::mul(ex, row(0)), D::mul(ey, row(3))), D::mul(ez, row(6)));
    const typename D::D jy =
        D::add(D::add(D::mul(ex, row(1)), D::mul(ey, row(4))), D::mul(ez, row(7)));
    const typename D::D jz =
        D::add(D::add(D::mul(ex, row(2)), D::mul(ey, row(5))), D::mul(ez, row(8)));
    const typename D::D ax = D::abs(jx), ay = D::abs(jy), az = D::abs(jz);
    const typename D::M on_x = D::mask_and(D::ge(ax, ay), D::ge(ax, az));
    const typename D::M on_y = D::mask_and(D::mask_not(on_x), D::ge(ay, az));
    const typename D::D inv = D::div(one, D::select(on_x, ax, D::select(on_y, ay, az)));
    const typename D::D u = D::mul(D::select(on_x, jy, jx), inv);
    const typename D::D v = D::mul(D::select(D::mask_or(on_x, on_y), jz, jy), inv);
    const auto sign = [&](typename D::D w, double plus) {
      return D::select(D::gt(w, zero), D::set1(plus), D::set1(plus + 1));
    };
    const typename D::D face =
        D::select(on_x, sign(jx, 0), D::select(on_y, sign(jy, 2), sign(jz, 4)));
    const typename D::D fu = index(u), fv = index(v);
    const typename D::D cu = D::to_double(D::truncate(D::mul(fu, to_cell)));
    const typename D::D cv = D::to_double(D::truncate(D::mul(fv, to_cell)));
    const typename D::X c =
        D::truncate(D::add(D::mul(D::add(D::mul(face, per_face), cu), per_face), cv));
    const typename D::X s = D::truncate(D::add(D::mul(D::sub(fu, D::mul(cu, per_cell)), per_cell),
                                               D::sub(fv, D::mul(cv, per_cell))));
    D::store_index(cell + k, c);
    if constexpr (kStates)  // the two look-ups of verdicts_in_cells, in the lanes
      D::store_states(state + k, fine, D::gather_index(slot, c), s);
    else
      D::store_index(sub + k, s);
  }
}

void star_cells(const double* dcm, std::size_t stride, std::size_t steps, const double* e,
                std::uint32_t* cell, std::uint32_t* sub) {
  std::size_t k = 0;
  star_cell_steps<Doubles, false>(dcm, stride, k, steps, e, nullptr, nullptr, cell, sub, nullptr);
  star_cell_steps<ScalarDoubles, false>(dcm, stride, k, steps, e, nullptr, nullptr, cell, sub,
                                        nullptr);
}

void star_states(const double* dcm, std::size_t stride, std::size_t steps, const double* e,
                 const std::uint32_t* slot, const std::uint64_t* fine, std::uint32_t* cell,
                 std::uint8_t* state) {
  std::size_t k = 0;
  star_cell_steps<Doubles, true>(dcm, stride, k, steps, e, slot, fine, cell, nullptr, state);
  star_cell_steps<ScalarDoubles, true>(dcm, stride, k, steps, e, slot, fine, cell, nullptr, state);
}

// Every kernel of this instruction set (kernel_loops.hpp's and these).
const KernelTable kTable{kPath,    placement, at_least_bits, at_most_bits, count_bits, directions,
                         radiator, relay,     panel,         star_cells,   star_states};
