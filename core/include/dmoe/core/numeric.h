// Numeric conversions shared by the readers.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace dmoe {

// A double truncated toward zero into int64, saturating at the range ends and
// NaN -> 0 (a plain static_cast of an out-of-range value is undefined behaviour).
inline std::int64_t truncate_to_int64(double d) {
  if (std::isnan(d)) return 0;
  if (d >= 9223372036854775807.0) return std::numeric_limits<std::int64_t>::max();
  if (d <= -9223372036854775808.0) return std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(d);
}

}  // namespace dmoe
