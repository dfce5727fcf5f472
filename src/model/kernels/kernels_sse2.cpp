// The tracker kernels of kernel_loops.hpp for SSE2, four steps a vector.
// Only this file is compiled for it (a target pragma, not a flag), so nothing
// else in the program can pick up its instructions; dispatch.cpp calls it only
// where the CPU reports them.
#include <cstddef>
#include <cstdint>

#include <emmintrin.h>

#include "model/kernels/kernel_args.hpp"

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("sse2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("sse2")
#endif

namespace stplace::kernels::sse2 {

#include "model/kernels/lanes_scalar.hpp"
#include "model/kernels/lanes_sse2.hpp"

using Lanes = Sse2Lanes;
using Doubles = Sse2Doubles;
constexpr SimdPath kPath = SimdPath::sse2;

#include "model/kernels/kernel_loops.hpp"
// After the trackers' kernels: it uses their helpers and ends with the table of both.
#include "model/kernels/device_loops.hpp"

}  // namespace stplace::kernels::sse2

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

namespace stplace::kernels {

const KernelTable& sse2_kernels() {
  return sse2::kTable;
}

}  // namespace stplace::kernels
