// Fuzz target: the epoch parser. Valid instants must survive a round trip through
// format_epoch to the millisecond.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "stplace/model/environment/time.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const stplace::Epoch e = stplace::parse_epoch(text);
    const stplace::Epoch again = stplace::parse_epoch(stplace::format_epoch(e));
    if (std::abs(again.days_since_j2000 - e.days_since_j2000) * 86400.0 > 1e-3) std::abort();
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
