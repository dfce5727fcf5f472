// The tracker kernels of kernel_loops.hpp for AVX-512 (F, BW, VL), sixteen steps a vector.
// Only this file is compiled for it (a target pragma, not a flag), so nothing
// else in the program can pick up its instructions; dispatch.cpp calls it only
// where the CPU reports them.
#include <cstddef>
#include <cstdint>

#include <immintrin.h>

#include "model/kernels/kernel_args.hpp"

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512bw,avx512vl,popcnt"))), \
                             apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512vl,popcnt")
#endif
// GCC 12's AVX-512 min/max intrinsics start from an "undefined" vector that
// -Wmaybe-uninitialized reports falsely (the value is never read).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace stplace::kernels::avx512 {

#include "model/kernels/lanes_avx512.hpp"
#include "model/kernels/lanes_scalar.hpp"

using Lanes = Avx512Lanes;
using Doubles = Avx512Doubles;
constexpr SimdPath kPath = SimdPath::avx512;

#include "model/kernels/kernel_loops.hpp"
// After the trackers' kernels: it uses their helpers and ends with the table of both.
#include "model/kernels/device_loops.hpp"

}  // namespace stplace::kernels::avx512

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

namespace stplace::kernels {

const KernelTable& avx512_kernels() {
  return avx512::kTable;
}

}  // namespace stplace::kernels
