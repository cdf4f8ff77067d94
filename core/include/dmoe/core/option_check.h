// Checks for the validate() of an options struct (BuildConfig, AnnotateOptions,
// AuditOptions, StreamOptions, ...): each throws Error(kUsage = 64) naming the
// option (its CLI spelling, e.g. "--horizon"), so the library and the CLI
// report a bad value the same way. NaN and infinities are refused by every
// floating-point check.
#pragma once

#include <cmath>
#include <string>

#include "dmoe/core/error.h"

namespace dmoe::options {

[[noreturn]] inline void fail(const std::string& option, const std::string& what) {
  throw Error(ExitCode::kUsage, "", option, what);
}

inline void require(bool ok, const std::string& option, const std::string& what) {
  if (!ok) fail(option, what);
}

inline void int_range(const std::string& option, long long v, long long lo, long long hi) {
  if (v < lo || v > hi)
    fail(option,
         "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
}

inline void at_least(const std::string& option, long long v, long long lo) {
  if (v < lo) fail(option, "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
}

// lo < v <= hi, finite (hi: e.g. what fits a float32 or a byte count).
inline void positive(const std::string& option, double v, double hi) {
  if (!std::isfinite(v) || !(v > 0) || v > hi)
    fail(option, "must be a finite number in (0, " + std::to_string(hi) + "], got " + std::to_string(v));
}

// lo <= v <= hi, finite.
inline void finite_range(const std::string& option, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    fail(option, "must be a finite number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                     std::to_string(v));
}

// A job part: 1 <= count, 0 <= index < count.
inline void part(const std::string& count_option, int count, const std::string& index_option, int index) {
  at_least(count_option, count, 1);
  if (index < 0 || index >= count)
    fail(index_option, "must be in [0, " + std::to_string(count) + "), got " + std::to_string(index));
}

}  // namespace dmoe::options
