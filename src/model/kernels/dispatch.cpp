// Which instruction set runs the tracker kernels (chosen once at start-up: the best the
// CPU has, at most the one STPLACE_KERNELS names), and the public entry points of
// tracker.hpp over them.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "model/kernels/kernel_args.hpp"
#include "stplace/model/environment/stars.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/tracker.hpp"

namespace stplace {

using kernels::KernelTable;

namespace {

SimdPath cpu_simd_path() {
#if defined(STPLACE_SIMD) && (defined(__x86_64__) || defined(__i386__))
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("popcnt"))
    return SimdPath::avx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt")) return SimdPath::avx2;
  if (__builtin_cpu_supports("sse2")) return SimdPath::sse2;
#endif
  return SimdPath::scalar;
}

// STPLACE_KERNELS caps the paths (CI runs the whole suite a second time with it at
// "scalar", so that the portable kernels see every test without a build of their own). It
// is read once, before main; a value that names no path stops the program with status 2
// rather than run on a path the user did not ask for.
SimdPath environment_cap() {
  const char* value = std::getenv("STPLACE_KERNELS");
  if (value == nullptr || *value == '\0') return SimdPath::avx512;
  if (const std::optional<SimdPath> path = simd_path_named(value)) return *path;
  std::fprintf(stderr,
               "stplace: environment variable STPLACE_KERNELS=\"%s\": expected scalar, sse2, "
               "avx2 or avx512 (the fastest tracker kernels to use), or unset for the best "
               "this CPU has\n",
               value);
  std::exit(2);
}

}  // namespace

SimdPath best_simd_path() {
  static const SimdPath best = std::min(cpu_simd_path(), environment_cap());
  return best;
}

namespace {

const KernelTable& table_for(SimdPath path) {
  switch (path) {
#if defined(STPLACE_SIMD)
    case SimdPath::avx512:
      return kernels::avx512_kernels();
    case SimdPath::avx2:
      return kernels::avx2_kernels();
    case SimdPath::sse2:
      return kernels::sse2_kernels();
#endif
    default:
      return kernels::scalar_kernels();
  }
}

std::atomic<const KernelTable*> g_table{&table_for(best_simd_path())};

const KernelTable& table() {
  return *g_table.load(std::memory_order_relaxed);
}

}  // namespace

SimdPath simd_path() {
  return table().path;
}

SimdPath set_simd_path(SimdPath wanted) {
  const SimdPath best = best_simd_path();
  g_table = &table_for(static_cast<int>(wanted) <= static_cast<int>(best) ? wanted : best);
  return simd_path();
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

std::optional<SimdPath> simd_path_named(std::string_view name) {
  for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512})
    if (simd_path_name(path) == name) return path;
  return std::nullopt;
}

namespace kernels {

const KernelTable& active_kernels() {
  return table();
}

HistoryView view_of(const AttitudeHistory& h) {
  const bool moon = !h.moon_x.empty();
  return {h.sun_x.data(),
          h.sun_y.data(),
          h.sun_z.data(),
          h.nadir_x.data(),
          h.nadir_y.data(),
          h.nadir_z.data(),
          h.inv_radius_per_m.data(),
          h.sun_can_blind.data(),
          h.steps,
          moon ? h.moon_x.data() : nullptr,
          moon ? h.moon_y.data() : nullptr,
          moon ? h.moon_z.data() : nullptr,
          moon ? h.moon_illumination.data() : nullptr,
          h.eclipse.data(),
          reinterpret_cast<const std::uint8_t*>(h.mode.data())};
}

TestsView view_of(const PlacementTests& p) {
  return {p.tests.data(), p.limit_as_previous.data(), p.tests.size(), p.moon, p.moon_phase,
          p.dark_limb};
}

void require_moon(const AttitudeHistory& h, bool moon) {
  if (moon && h.moon_x.empty())
    throw std::invalid_argument(
        "a tracker has a Moon exclusion, but the history was flown without the Moon "
        "(FlightSetup::moon)");
}

void MapTile::fill(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                   const std::uint8_t* gain_mask) {
  steps = end - begin;
  padded = (steps + 15) / 16 * 16;
  moon = test.moon;
  moon_phase = test.moon && test.moon_min_illumination > 0.0f;
  dark_limb = test.dark_limb;
  const float inf = std::numeric_limits<float>::infinity();
  for (std::size_t j = 0; j < padded; ++j) {
    if (j >= steps) {  // neither blinds nor blocks: no Sun, no Moon, an Earth limit never passed
      sx[j] = sy[j] = sz[j] = nx[j] = ny[j] = nz[j] = mx[j] = my[j] = mz[j] = 0.0f;
      cos_limit[j] = cos_limit_dark[j] = inf;
      sin_rho[j] = cos_rho[j] = moon_illumination[j] = 0.0f;
      can_blind[j] = mask[j] = 0;
      continue;
    }
    const std::size_t k = begin + j;
    sx[j] = h.sun_x[k], sy[j] = h.sun_y[k], sz[j] = h.sun_z[k];
    nx[j] = h.nadir_x[k], ny[j] = h.nadir_y[k], nz[j] = h.nadir_z[k];
    const bool with_moon = moon && !h.moon_x.empty();
    mx[j] = with_moon ? h.moon_x[k] : 0.0f, my[j] = with_moon ? h.moon_y[k] : 0.0f;
    mz[j] = with_moon ? h.moon_z[k] : 0.0f;
    moon_illumination[j] = with_moon ? h.moon_illumination[k] : 0.0f;
    can_blind[j] = h.sun_can_blind[k] ? -1 : 0;
    mask[j] = gain_mask && gain_mask[k] ? -1 : 0;
  }
  // The limb of every step by the scalar kernel's own expressions.
  scalar_earth_limits(h.inv_radius_per_m.data() + begin, steps, test, cos_limit, cos_limit_dark,
                      sin_rho, cos_rho);
}

}  // namespace kernels

TrackerCounts evaluate_tracker(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                               const Tracker& tracker, double earth_radius_m, std::uint8_t* sky_out,
                               std::uint8_t* cause_out) {
  const PlacementTests one({&tracker, 1}, earth_radius_m);
  kernels::require_moon(h, one.moon);
  TrackerCounts counts;
  table().placement(kernels::view_of(h), begin, end, kernels::view_of(one), sky_out, &counts, false,
                    nullptr, nullptr, cause_out);
  return counts;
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
    total.moon += c.moon;
  }
  return total;
}

void star_verdicts(const Tracker& tracker, const AttitudeHistory& h, std::size_t begin,
                   std::size_t end, std::uint8_t* rich, TrackerCounts& counts, bool exact,
                   int* stars_out) {
  const StarTest& test = *tracker.stars;
  const StarField& field = *test.field;
  const Vec3 e = tracker.boresight_B;
  const std::size_t stride = h.star_stride;
  std::uint64_t poor = 0;
  if (!exact) {  // the verdicts alone: the cells in lanes, then the tables
    const double axis[3] = {e.x, e.y, e.z};
    const int m = test.min_stars;
    const bool tabled = m >= 1 && m <= StarField::kMaxTabledMinimum;
    const StarField::Tables tables = tabled ? field.tables(m) : StarField::Tables{};
    std::uint32_t cell[kTileSteps], sub[kTileSteps];
    for (std::size_t from = begin; from < end; from += kTileSteps) {
      const std::size_t n = std::min(kTileSteps, end - from);
      const double* dcm = h.star_dcm.data() + from;
      std::uint8_t* out = rich + (from - begin);
      if (tabled) {  // the tables' states in the lanes, then the counts they leave open
        table().star_states(dcm, stride, n, axis, tables.slot, tables.fine, cell, out);
        field.count_open(cell, dcm, stride, n, e, m, out);
      } else {
        table().star_cells(dcm, stride, n, axis, cell, sub);
        field.verdicts_in_cells(cell, sub, dcm, stride, n, e, m, out);
      }
      for (std::size_t k = 0; k < n; ++k) poor += 1u - out[k];
    }
    counts.star_poor += poor;
    return;
  }
  for (std::size_t k = begin; k < end; ++k) {
    const int n = field.count(j2000_direction(h.star_dcm.data() + k, stride, e));
    counts.star_sum += static_cast<std::uint64_t>(n);
    counts.star_min = std::min(counts.star_min, static_cast<std::uint32_t>(n));
    if (stars_out) stars_out[k - begin] = n;
    rich[k - begin] = n >= test.min_stars ? 1 : 0;
    poor += n >= test.min_stars ? 0 : 1;
  }
  counts.star_poor += poor;
}

void set_at_least_bits(const std::uint8_t* coverage, std::size_t from, std::size_t to,
                       std::size_t T, std::uint64_t* at_least) {
  table().at_least_bits(coverage, from, to, T, at_least);
}

void evaluate_trackers(const AttitudeHistory& h, std::size_t begin, std::size_t end,
                       const PlacementTests& placement, std::uint8_t* coverage,
                       TrackerCounts* counts, bool sky_only, std::uint64_t* at_least,
                       std::uint64_t* sky_bits) {
  const std::size_t T = placement.tests.size();
  if (T > kMaxTrackers)
    throw std::invalid_argument("evaluate_trackers: " + std::to_string(T) + " trackers, at most " +
                                std::to_string(kMaxTrackers));
  if (at_least) std::fill(at_least, at_least + T * kTileWords, std::uint64_t{0});
  if (sky_bits) std::fill(sky_bits, sky_bits + T * kTileWords, std::uint64_t{0});
  kernels::require_moon(h, placement.moon);
  table().placement(kernels::view_of(h), begin, end, kernels::view_of(placement), coverage, counts,
                    sky_only, at_least, sky_bits, nullptr);
}

std::uint64_t count_bits(const std::uint64_t* words, std::size_t n) {
  return table().count_bits(words, n);
}

void set_at_most_bits(const float* x, std::size_t n, double limit, std::uint64_t* bits) {
  // The largest float not above `limit`: for a float x, x <= limit exactly when
  // x <= that float, so the single-precision test decides as the double one.
  float f = static_cast<float>(limit);
  if (static_cast<double>(f) > limit)
    f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  std::fill(bits, bits + (n + 63) / 64, std::uint64_t{0});
  table().at_most_bits(x, n, f, bits);
}

void evaluate_directions(const AttitudeHistory& h, const Tracker& tracker, double earth_radius_m,
                         const Directions& d, const std::uint8_t* mask,
                         const DirectionTallies& tallies) {
  const TrackerTest c(tracker, earth_radius_m);
  kernels::require_moon(h, c.moon);
  // Steps in lanes, several directions at a time in registers: each tile of the
  // history is read from L1 once per block of directions, and the counts stay in
  // registers for the whole tile (compute-bound, not memory-bound).
  auto tile = std::make_unique<kernels::MapTile>(c);
  const kernels::DirectionCounts out{tallies.sky, tallies.sun, tallies.earth, tallies.masked,
                                     tallies.moon};
  for (std::size_t begin = 0; begin < h.steps; begin += kTileSteps) {
    const std::size_t end = std::min(h.steps, begin + kTileSteps);
    tile->fill(h, begin, end, mask);
    table().directions(*tile, mask != nullptr, d.x.data(), d.y.data(), d.z.data(), d.x.size(), out);
  }
}

}  // namespace stplace
