// The tracker kernels (stplace/model/kernels/kernels.hpp): every instruction set makes the
// scalar path's decision at every step, and the environment caps the path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "flight_fixture.hpp"
#include "stplace/model/kernels/kernels.hpp"

using namespace stplace;
using stplace::testing::circular_setup;
using stplace::testing::nadir_only;

// Every SIMD path (scalar, SSE2 four steps a lane, AVX2 eight, AVX-512 sixteen) and the scalar
// tails make the same decisions: every step evaluated alone (tail only)
// against whole tiles, for trackers with different and with shared Earth
// limits; the fused placement kernel's c_k against the sum of the
// single-tracker flags; the map kernel's counts against the tracker kernel's.
// The at-least bit rows from c_k bytes on a range that starts and ends
// mid-word (the SIMD kernels' tails start there), on every path.
TEST(Kernels, AtLeastBitsFromCoverageMatchTheirDefinition) {
  std::vector<std::uint8_t> coverage(kTileSteps);
  for (std::size_t j = 0; j < kTileSteps; ++j)
    coverage[j] = static_cast<std::uint8_t>((j * 7 + j / 13) % 5);
  const SimdPath best = simd_path();
  for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
    if (set_simd_path(path) != path) continue;
    for (std::size_t from : {std::size_t{0}, std::size_t{5}, std::size_t{56}}) {
      const std::size_t to = kTileSteps - 3;
      std::vector<std::uint64_t> bits(4 * kTileWords, 0);
      set_at_least_bits(coverage.data(), from, to, 4, bits.data());
      for (std::size_t m = 1; m <= 4; ++m)
        for (std::size_t j = 0; j < kTileSteps; ++j)
          ASSERT_EQ((bits[(m - 1) * kTileWords + j / 64] >> (j % 64)) & 1u,
                    j >= from && j < to && coverage[j] >= m)
              << simd_path_name(path) << " from " << from << " m " << m << " j " << j;
    }
  }
  set_simd_path(best);
}

// STPLACE_KERNELS caps the path the kernels start on (CI runs the whole suite again with
// it at "scalar"): under it, this test fails unless the dispatch honoured it.
TEST(Kernels, TheEnvironmentCapsTheKernels) {
  const char* wanted = std::getenv("STPLACE_KERNELS");
  if (wanted == nullptr || *wanted == '\0')
    GTEST_SKIP() << "STPLACE_KERNELS is not set (CI's scalar stage sets it)";
  const std::optional<SimdPath> cap = simd_path_named(wanted);
  ASSERT_TRUE(cap) << wanted;
  EXPECT_LE(best_simd_path(), *cap);
  EXPECT_EQ(simd_path(), best_simd_path());
  EXPECT_LE(set_simd_path(SimdPath::avx512), *cap) << "set_simd_path went past the cap";
  set_simd_path(best_simd_path());
  if (*cap == SimdPath::scalar) {
    EXPECT_EQ(simd_path(), SimdPath::scalar);
  }
}

// Which paths this CPU runs, said out loud: a path the CPU has is never skipped, and
// the test's output names the ones it could not run (and why).
TEST(Kernels, EverySimdPathTheCpuHasIsRunAndTheRestAreNamed) {
  const SimdPath best = best_simd_path();
  std::string skipped;
  for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
    const bool has = static_cast<int>(path) <= static_cast<int>(best);
    EXPECT_EQ(set_simd_path(path) == path, has) << simd_path_name(path);
    if (!has)
      skipped += std::string(skipped.empty() ? "" : ", ") + std::string(simd_path_name(path));
  }
  set_simd_path(best);
  if (!skipped.empty()) {
    std::cout << "[ SKIPPED  ] SIMD paths this CPU (or build) lacks: " << skipped << "\n";
    RecordProperty("skipped_simd_paths", skipped);
  }
}

TEST(Kernels, EverySimdPathMakesTheSameDecisionAtEveryStep) {
  FlightSetup f = circular_setup(500, 97.4, 30);
  f.duration_s = 86400;
  f.step_s = 7;  // K = 12343: not a multiple of 8, tiles end mid-vector
  const AttitudeHistory h = build_history(f, 0);
  const double R = f.constants.earth_radius_m;
  std::vector<Tracker> trackers = {
      {"a", boresight_from_az_el(-90 * kDeg, 20 * kDeg), 35 * kDeg, 20 * kDeg, 0},
      {"b", boresight_from_az_el(30 * kDeg, -10 * kDeg), 35 * kDeg, 20 * kDeg, 0},
      {"c", boresight_from_az_el(170 * kDeg, 60 * kDeg), 45 * kDeg, 25 * kDeg, 50e3}};
  const SimdPath best = simd_path();
  std::vector<std::vector<std::uint8_t>> reference;  // the scalar path's flags
  for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
    if (set_simd_path(path) != path) continue;  // this CPU lacks it
    SCOPED_TRACE(std::string(simd_path_name(path)));
    std::vector<std::vector<std::uint8_t>> rows(3, std::vector<std::uint8_t>(h.steps));
    std::size_t changes = 0;
    for (std::size_t t = 0; t < 3; ++t) {
      evaluate_tracker(h, trackers[t], R, rows[t].data());
      for (std::size_t k = 0; k < h.steps; ++k) {
        std::uint8_t alone = 9;
        evaluate_tracker(h, k, k + 1, trackers[t], R, &alone);
        ASSERT_EQ(alone, rows[t][k]) << "tracker " << t << " step " << k;
        changes += k > 0 && rows[t][k] != rows[t][k - 1];
      }
    }
    EXPECT_GT(changes, 100u);  // the trackers do switch between sky and blind
    if (reference.empty()) reference = rows;
    EXPECT_EQ(rows, reference);
    std::vector<std::uint8_t> coverage(kTileSteps);
    std::vector<TrackerCounts> counts(3);
    const PlacementTests placement(trackers, R);
    std::vector<std::uint64_t> at_least(3 * kTileWords);
    for (std::size_t begin = 0; begin < h.steps; begin += kTileSteps) {
      const std::size_t end = std::min(h.steps, begin + kTileSteps);
      evaluate_trackers(h, begin, end, placement, coverage.data(), counts.data());
      for (std::size_t k = begin; k < end; ++k)
        ASSERT_EQ(coverage[k - begin], rows[0][k] + rows[1][k] + rows[2][k]) << "step " << k;
      // The same c_k as bit rows (the buffer starts dirty: the kernel must clear it).
      std::fill(at_least.begin(), at_least.end(), ~std::uint64_t{0});
      TrackerCounts again[3];
      evaluate_trackers(h, begin, end, placement, coverage.data(), again, true, at_least.data());
      for (std::size_t m = 1; m <= 3; ++m)
        for (std::size_t j = 0; j < kTileSteps; ++j) {
          const bool bit = (at_least[(m - 1) * kTileWords + j / 64] >> (j % 64)) & 1u;
          const std::size_t k = begin + j;
          const bool want = k < end && rows[0][k] + rows[1][k] + rows[2][k] >= static_cast<int>(m);
          ASSERT_EQ(bit, want) << "m " << m << " step " << k;
        }
    }
    // The map kernel with the first tracker's exclusion angles, on the three boresights
    // and four more (seven: the AVX2 pairs' and the AVX-512 fours' last, partial group) and a
    // gain mask.
    std::vector<Vec3> directions;
    for (const Tracker& t : trackers) directions.push_back(t.boresight_B);
    for (int i = 0; i < 4; ++i)
      directions.push_back(boresight_from_az_el((-150 + 75 * i) * kDeg, (10 - 25 * i) * kDeg));
    std::vector<float> dx, dy, dz;
    for (const Vec3& e : directions) {
      dx.push_back(static_cast<float>(e.x));
      dy.push_back(static_cast<float>(e.y));
      dz.push_back(static_cast<float>(e.z));
    }
    const std::size_t D = directions.size();
    std::vector<std::uint8_t> mask(h.steps);
    for (std::size_t k = 0; k < h.steps; ++k) mask[k] = (k / 100) % 2;
    std::vector<std::uint32_t> sky(D), sun(D), earth(D), masked(D);
    Tracker exclusion = trackers[0];
    evaluate_directions(h, exclusion, R, {dx, dy, dz}, mask.data(),
                        {sky.data(), sun.data(), earth.data(), masked.data()});
    std::vector<std::uint32_t> sky_nm(D), sun_nm(D), earth_nm(D), masked_nm(D);  // no gain mask
    evaluate_directions(h, exclusion, R, {dx, dy, dz}, nullptr,
                        {sky_nm.data(), sun_nm.data(), earth_nm.data(), masked_nm.data()});
    EXPECT_EQ(sky_nm, sky);
    EXPECT_EQ(sun_nm, sun);
    EXPECT_EQ(earth_nm, earth);
    EXPECT_EQ(masked_nm, std::vector<std::uint32_t>(D, 0));
    for (std::size_t d = 0; d < D; ++d) {
      exclusion.boresight_B = directions[d];
      std::vector<std::uint8_t> flags(h.steps);
      const TrackerCounts alone = evaluate_tracker(h, exclusion, R, flags.data());
      std::uint32_t in_mask = 0;
      for (std::size_t k = 0; k < h.steps; ++k) in_mask += flags[k] & mask[k];
      EXPECT_EQ(sky[d], alone.sky);
      EXPECT_EQ(sun[d], alone.sun);
      EXPECT_EQ(earth[d], alone.earth);
      EXPECT_EQ(masked[d], in_mask);
    }
    for (std::size_t t = 0; t < 3; ++t) {
      const TrackerCounts alone = evaluate_tracker(h, trackers[t], R, nullptr);
      EXPECT_EQ(counts[t].sky, alone.sky);
      EXPECT_EQ(counts[t].sun, alone.sun);
      EXPECT_EQ(counts[t].earth, alone.earth);
    }
  }
  set_simd_path(best);
}

// The fused kernel for any tracker count up to kMaxTrackers (the fixed counts 1-4 have
// their own instantiations; 7 and 64 run the general one), on every path: each
// tracker's counts equal its own single-tracker counts, and c_k their sum. The kernels
// once kept room for 64 trackers without saying so; now the limit is one constant,
// and more is refused, not truncated.
TEST(Kernels, FusedKernelHoldsUpToTheTrackerLimit) {
  FlightSetup f = circular_setup(500, 97.4, 30);
  f.duration_s = 3 * 5677;
  f.step_s = 9;
  const AttitudeHistory h = build_history(f, 0);
  const double R = f.constants.earth_radius_m;
  for (std::size_t n : {std::size_t{7}, kMaxTrackers}) {
    std::vector<Tracker> trackers;
    const auto N = static_cast<double>(n);
    for (std::size_t t = 0; t < n; ++t) {
      const auto T = static_cast<double>(t), mixed = static_cast<double>((t * 37) % n);
      Tracker tracker;
      tracker.name = std::string("t") + std::to_string(t);
      tracker.boresight_B =
          boresight_from_az_el((-180.0 + 360.0 * T / N) * kDeg, (-60.0 + 150.0 * mixed / N) * kDeg);
      tracker.sun_exclusion_rad = (20.0 + static_cast<double>(t % 3) * 10) * kDeg;
      tracker.earth_exclusion_rad = (10.0 + static_cast<double>(t % 2) * 10) * kDeg;
      trackers.push_back(tracker);
    }
    std::vector<TrackerCounts> alone;
    std::vector<std::vector<std::uint8_t>> flags(n, std::vector<std::uint8_t>(h.steps));
    for (std::size_t t = 0; t < n; ++t)
      alone.push_back(evaluate_tracker(h, trackers[t], R, flags[t].data()));
    const PlacementTests placement(trackers, R);
    const SimdPath best = simd_path();
    for (SimdPath path : {SimdPath::scalar, SimdPath::sse2, SimdPath::avx2, SimdPath::avx512}) {
      if (set_simd_path(path) != path) continue;
      std::vector<TrackerCounts> counts(n);
      std::vector<std::uint8_t> coverage(kTileSteps);
      for (std::size_t begin = 0; begin < h.steps; begin += kTileSteps) {
        const std::size_t end = std::min(h.steps, begin + kTileSteps);
        evaluate_trackers(h, begin, end, placement, coverage.data(), counts.data());
        for (std::size_t k = begin; k < end; ++k) {
          std::size_t sum = 0;
          for (std::size_t t = 0; t < n; ++t) sum += flags[t][k];
          ASSERT_EQ(coverage[k - begin], sum) << simd_path_name(path) << " step " << k;
        }
      }
      for (std::size_t t = 0; t < n; ++t) {
        EXPECT_EQ(counts[t].sky, alone[t].sky) << simd_path_name(path) << " tracker " << t;
        EXPECT_EQ(counts[t].sun, alone[t].sun);
        EXPECT_EQ(counts[t].earth, alone[t].earth);
      }
    }
    set_simd_path(best);
  }
  std::vector<Tracker> too_many(kMaxTrackers + 1);
  const PlacementTests placement(too_many, R);
  std::vector<std::uint8_t> coverage(kTileSteps);
  std::vector<TrackerCounts> counts(too_many.size());
  EXPECT_THROW(evaluate_trackers(h, 0, 16, placement, coverage.data(), counts.data()),
               std::invalid_argument);
}
