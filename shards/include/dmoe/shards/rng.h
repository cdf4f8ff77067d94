// Deterministic random numbers for shuffles and augmentation. The standard
// library's distributions and std::shuffle are implementation-defined, so
// every draw here is spelled out: the same seed gives the same sequence on
// every platform and build.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string_view>
#include <utility>
#include <vector>

namespace dmoe::shards {

// SplitMix64 (Steele, Lea, Flood 2014): a full-period 64-bit generator.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  // Seeds from several parts (seed, epoch, rank, ...) by hashing them in order.
  Rng(std::initializer_list<std::uint64_t> parts);

  std::uint64_t next_u64() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) without modulo bias (Lemire's multiply-shift with rejection); n > 0.
  std::uint64_t below(std::uint64_t n);
  // Uniform double in [0, 1) (53 random bits).
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Fisher-Yates shuffle.
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) {
      const std::size_t j = static_cast<std::size_t>(below(i));
      std::swap(v[i - 1], v[j]);
    }
  }

 private:
  std::uint64_t state_;
};

// 64-bit FNV-1a of a string, for mixing names (keys, clip names) into seeds.
std::uint64_t hash64(std::string_view s);

}  // namespace dmoe::shards
