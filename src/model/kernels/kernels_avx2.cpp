// The tracker kernels of kernel_loops.hpp for AVX2, eight steps a vector.
// Only this file is compiled for it (a target pragma, not a flag), so nothing
// else in the program can pick up its instructions; dispatch.cpp calls it only
// where the CPU reports them.
#include <cstddef>
#include <cstdint>

#include <immintrin.h>

#include "model/kernels/kernel_args.hpp"

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,popcnt"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,popcnt")
#endif
// GCC 12's gather intrinsics start from an "undefined" vector that -Wmaybe-uninitialized
// reports falsely (every lane is gathered).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace stplace::kernels::avx2 {

#include "model/kernels/lanes_avx2.hpp"
#include "model/kernels/lanes_scalar.hpp"

using Lanes = Avx2Lanes;
using Doubles = Avx2Doubles;
constexpr SimdPath kPath = SimdPath::avx2;

#include "model/kernels/kernel_loops.hpp"
// After the trackers' kernels: it uses their helpers and ends with the table of both.
#include "model/kernels/device_loops.hpp"

}  // namespace stplace::kernels::avx2

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

namespace stplace::kernels {

const KernelTable& avx2_kernels() {
  return avx2::kTable;
}

}  // namespace stplace::kernels
