#include "dmoe/shards/rng.h"

namespace dmoe::shards {
namespace {
__extension__ typedef unsigned __int128 U128;  // -Wpedantic: GCC extension
}

Rng::Rng(std::initializer_list<std::uint64_t> parts) : state_(0x6A09E667F3BCC908ull) {
  for (std::uint64_t p : parts) {
    state_ ^= p + 0x9E3779B97F4A7C15ull + (state_ << 6) + (state_ >> 2);
    state_ = next_u64();
  }
}

std::uint64_t Rng::below(std::uint64_t n) {
  // Lemire, "Fast random integer generation in an interval" (2019).
  U128 m = static_cast<U128>(next_u64()) * n;
  std::uint64_t low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<U128>(next_u64()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

std::uint64_t hash64(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace dmoe::shards
