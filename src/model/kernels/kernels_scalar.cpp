// The tracker kernels of kernel_loops.hpp for one step at a time (every CPU, and the tails of the
// others).
#include <cstddef>
#include <cstdint>

#include "model/kernels/kernel_args.hpp"

namespace stplace::kernels::scalar {

#include "model/kernels/lanes_scalar.hpp"

using Lanes = ScalarLanes;
using Doubles = ScalarDoubles;
constexpr SimdPath kPath = SimdPath::scalar;

#include "model/kernels/kernel_loops.hpp"
// After the trackers' kernels: it uses their helpers and ends with the table of both.
#include "model/kernels/device_loops.hpp"

}  // namespace stplace::kernels::scalar

namespace stplace::kernels {

const KernelTable& scalar_kernels() {
  return scalar::kTable;
}

void scalar_earth_limits(const float* inv_r, std::size_t n, const TrackerTest& c, float* cos_limit,
                         float* cos_limit_dark, float* sin_rho, float* cos_rho) {
  for (std::size_t j = 0; j < n; ++j) {
    const auto g =
        scalar::earth_limits<scalar::ScalarLanes>(c.limb_radius, inv_r[j], c.cos_extra, c.sin_extra,
                                                  c.cos_extra_dark, c.sin_extra_dark, c.dark_limb);
    cos_limit[j] = g.lit, cos_limit_dark[j] = g.dark, sin_rho[j] = g.sin_rho,
    cos_rho[j] = g.cos_rho;
  }
}

}  // namespace stplace::kernels
