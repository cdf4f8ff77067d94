// Stable 64-bit hashes and mixers: the same value on every platform, build and
// run (unlike std::hash), for seeds derived from names and for in-memory hash
// indexes. Not cryptographic (that is sha256.h).
//  - FNV-1a (Fowler, Noll, Vo) over strings and raw bytes, incremental;
//  - splitmix64's step (Steele, Lea, Flood 2014) and MurmurHash3's finaliser;
//  - the two seed combiners the toolkit's outputs depend on.
// Every sequence and hash here is pinned by tests/core/random_test.cpp: the
// synthetic worlds and the shard shuffles are derived from them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string_view>
#include <type_traits>

namespace dmoe {

// The golden-ratio increment of splitmix64 (2^64 / phi).
inline constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;

// One splitmix64 step: advances `state` by the golden gamma and returns the
// mixed value. A full-period generator by itself (SplitMix64 in random.h).
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += kGoldenGamma);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// MurmurHash3's 64-bit finaliser (fmix64): a bijective avalanche of one word.
constexpr std::uint64_t fmix64(std::uint64_t x) noexcept {
  x ^= x >> 33;
  x *= 0xFF51AFD7ED558CCDULL;
  x ^= x >> 33;
  x *= 0xC4CEB9FE1A85EC53ULL;
  x ^= x >> 33;
  return x;
}

// 64-bit FNV-1a. kFnv1aBasis is the standard offset basis. kFnv1aShortBasis
// (the standard one with its last digit dropped) is what the synthetic towns
// have always been seeded with; it stays so that every world stays the same.
inline constexpr std::uint64_t kFnv1aBasis = 0xCBF29CE484222325ULL;  // 14695981039346656037
inline constexpr std::uint64_t kFnv1aShortBasis = 1469598103934665603ULL;
inline constexpr std::uint64_t kFnv1aPrime = 0x100000001B3ULL;

class Fnv1a {
 public:
  constexpr explicit Fnv1a(std::uint64_t basis = kFnv1aBasis) noexcept : h_(basis) {}

  constexpr Fnv1a& add(std::string_view s) noexcept {
    for (char c : s) step(static_cast<unsigned char>(c));
    return *this;
  }
  Fnv1a& add_bytes(const void* data, std::size_t n) noexcept {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) step(b[i]);
    return *this;
  }
  // The object representation of a trivially copyable value (native byte order).
  template <class T>
  Fnv1a& add_object(const T& v) noexcept {
    static_assert(std::is_trivially_copyable_v<T>);
    return add_bytes(&v, sizeof v);
  }
  constexpr std::uint64_t value() const noexcept { return h_; }

 private:
  constexpr void step(unsigned char c) noexcept {
    h_ ^= c;
    h_ *= kFnv1aPrime;
  }
  std::uint64_t h_;
};

constexpr std::uint64_t fnv1a(std::string_view s, std::uint64_t basis = kFnv1aBasis) noexcept {
  return Fnv1a(basis).add(s).value();
}

// Two values into one seed, order mattering: a * gamma + b through two
// splitmix64 steps. The synthetic world's clip, town-layout and actor seeds.
constexpr std::uint64_t seed_from_pair(std::uint64_t a, std::uint64_t b) noexcept {
  std::uint64_t s = a * kGoldenGamma + b;
  splitmix64(s);
  return splitmix64(s);
}

// Any number of values (seed, epoch, rank, a name's fnv1a, ...) into one seed,
// in order: each is folded in boost::hash_combine style and the state stirred
// by a splitmix64 step. The shards' shuffles and augmentation streams.
constexpr std::uint64_t seed_from_parts(std::initializer_list<std::uint64_t> parts) noexcept {
  std::uint64_t state = 0x6A09E667F3BCC908ULL;  // frac(sqrt(2)), SHA-512's first IV word
  for (std::uint64_t p : parts) {
    state ^= p + kGoldenGamma + (state << 6) + (state >> 2);
    std::uint64_t s = state;
    state = splitmix64(s);
  }
  return state;
}

}  // namespace dmoe
