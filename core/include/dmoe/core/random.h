// Deterministic pseudo-random numbers. The standard library's engines are
// fixed but its distributions and std::shuffle are implementation-defined, so
// every draw here is spelled out: a seed gives the same sequence on every
// platform and build. Two generators, one set of draws:
//  - SplitMix64 (Steele, Lea, Flood 2014): one 64-bit word of state; the
//    shards' shuffles and augmentation, the audit's sample picks.
//  - Xoshiro256ss, xoshiro256** (Blackman, Vigna 2018) seeded by four
//    splitmix64 steps: the synthetic world.
// Each outcome the toolkit writes (worlds, shard orders, audit samples) comes
// from one of these with one of the draws below, so none of them may change:
// tests/core/random_test.cpp pins their values. Integer draws come in two
// reductions, named apart: below()/shuffle() use Lemire's unbiased
// multiply-shift; the *_modulo draws take next() % n (biased by at most
// n / 2^64), which the synthetic world and the audit were built on.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <numbers>
#include <utility>
#include <vector>

#include "dmoe/core/stable_hash.h"

namespace dmoe {

// The draws shared by the generators (CRTP: G provides next(), 64 random bits).
template <class G>
class RandomDraws {
 public:
  // Uniform in [0, 1) (53 random bits).
  double uniform() { return static_cast<double>(gen().next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  // Standard normal (Box-Muller, one value per call, two draws).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

  // Uniform in [0, n) without bias (Lemire, "Fast random integer generation in
  // an interval", 2019: multiply-shift with rejection); 0 when n == 0.
  std::uint64_t below(std::uint64_t n) {
    __extension__ typedef unsigned __int128 U128;  // -Wpedantic: a GCC extension
    U128 m = static_cast<U128>(gen().next()) * n;
    auto low = static_cast<std::uint64_t>(m);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        m = static_cast<U128>(gen().next()) * n;
        low = static_cast<std::uint64_t>(m);
      }
    }
    return static_cast<std::uint64_t>(m >> 64);
  }
  // Fisher-Yates with below().
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[static_cast<std::size_t>(below(i))]);
  }

  // next() % n; 0 when n == 0.
  std::uint64_t below_modulo(std::uint64_t n) { return n == 0 ? 0 : gen().next() % n; }
  // An integer in [lo, hi_inclusive] by below_modulo.
  int range_modulo(int lo, int hi_inclusive) {
    return lo + static_cast<int>(below_modulo(static_cast<std::uint64_t>(hi_inclusive - lo + 1)));
  }
  // An element of a non-empty container by below_modulo.
  template <class C>
  const auto& pick_modulo(const C& c) {
    return c[static_cast<std::size_t>(below_modulo(std::size(c)))];
  }
  // Fisher-Yates with below_modulo.
  template <class T>
  void shuffle_modulo(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i)
      std::swap(v[i - 1], v[static_cast<std::size_t>(below_modulo(i))]);
  }

  // An independent stream seeded by this one's next word (for sub-systems).
  G fork() { return G(gen().next()); }

 private:
  G& gen() { return static_cast<G&>(*this); }
};

class SplitMix64 : public RandomDraws<SplitMix64> {
 public:
  explicit SplitMix64(std::uint64_t seed = 0) : state_(seed) {}
  std::uint64_t next() { return splitmix64(state_); }

 private:
  std::uint64_t state_;
};

class Xoshiro256ss : public RandomDraws<Xoshiro256ss> {
 public:
  explicit Xoshiro256ss(std::uint64_t seed = 0) {
    for (auto& v : s_) v = splitmix64(seed);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace dmoe
