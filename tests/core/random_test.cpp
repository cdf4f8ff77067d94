// The generators, draws, hashes and mixers of core/random.h and
// core/stable_hash.h, pinned to the values the toolkit's outputs were made
// with: the synthetic worlds, the shard orders and the audit's samples follow
// from exactly these sequences.
#include "dmoe/core/random.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dmoe/core/stable_hash.h"

namespace dmoe {
namespace {

TEST(StableHash, Fnv1aReferenceValuesAndIncrementalBytes) {
  // The published FNV-1a 64 test vectors (standard offset basis).
  EXPECT_EQ(fnv1a(""), 0xCBF29CE484222325ULL);
  EXPECT_EQ(fnv1a("a"), 0xAF63DC4C8601EC8CULL);
  EXPECT_EQ(fnv1a("foobar"), 0x85944171F73967E8ULL);
  EXPECT_EQ(fnv1a("clips/train"), 0x07D01F42EE7013D9ULL);  // a shard-shuffle seed part
  // The short basis the synthetic towns are seeded with.
  EXPECT_EQ(fnv1a("Town01", kFnv1aShortBasis), 0x5679661462852CB4ULL);
  // Incremental: strings, bytes and objects in pieces hash like the whole.
  Fnv1a h;
  h.add("foo").add_bytes("ba", 2).add_object('r');
  EXPECT_EQ(h.value(), fnv1a("foobar"));
  static_assert(fnv1a("a") == 0xAF63DC4C8601EC8CULL);  // usable at compile time
}

TEST(StableHash, Mixers) {
  std::uint64_t s = 0;
  EXPECT_EQ(splitmix64(s), 0xE220A8397B1DCDAFULL);  // the published first output for state 0
  EXPECT_EQ(s, kGoldenGamma);
  EXPECT_EQ(fmix64(0), 0u);
  EXPECT_EQ(fmix64(12345), 0x17D2ABFBF90BAEF9ULL);
  EXPECT_EQ(seed_from_pair(1, 2), 0x987BBCBFDD7E532FULL);
  EXPECT_EQ(seed_from_pair(123, 0xC11F5EED), 0xBEF606415C47AFF6ULL);
  EXPECT_NE(seed_from_pair(1, 2), seed_from_pair(2, 1));
  EXPECT_EQ(SplitMix64(seed_from_parts({1, 2})).next(), 0x42AC9F9E911DED0FULL);
  EXPECT_NE(seed_from_parts({1, 2}), seed_from_parts({2, 1}));
}

TEST(Random, Xoshiro256ssSequenceAndDraws) {
  Xoshiro256ss x(42);
  EXPECT_EQ(x.next(), 0x15780B2E0C2EC716ULL);
  EXPECT_EQ(x.next(), 0x6104D9866D113A7EULL);
  EXPECT_EQ(x.next(), 0xAE17533239E499A1ULL);
  Xoshiro256ss y(7);
  EXPECT_EQ(y.below_modulo(13), 6u);
  EXPECT_EQ(y.range_modulo(1, 48), 3);
  EXPECT_EQ(y.uniform(), 0.83962746187641979);
  EXPECT_DOUBLE_EQ(y.normal(), 2.8126144793753416);  // libm: within 4 ulp
  EXPECT_FALSE(y.chance(0.5));
  Xoshiro256ss z(7);
  EXPECT_EQ(z.fork().next(), 0x214C58958CA2A8A5ULL);
  EXPECT_EQ(Xoshiro256ss(3).below_modulo(0), 0u);
  const std::array<int, 3> c = {10, 20, 30};
  Xoshiro256ss p(1), q(1);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(p.pick_modulo(c), c[q.below_modulo(c.size())]);
}

TEST(Random, SplitMix64SequenceUnbiasedBelowAndShuffles) {
  SplitMix64 r(0);
  EXPECT_EQ(r.next(), 0xE220A8397B1DCDAFULL);
  SplitMix64 b(99);
  const std::vector<std::uint64_t> got = {b.below(1000), b.below(1000), b.below(1000), b.below(1000),
                                          b.below(1000)};
  EXPECT_EQ(got, (std::vector<std::uint64_t>{261, 31, 834, 102, 170}));
  std::vector<int> v = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  SplitMix64(seed_from_parts({1, 2})).shuffle(v);
  EXPECT_EQ(v, (std::vector<int>{9, 5, 7, 3, 0, 4, 8, 6, 1, 2}));
  // The audit's sample order: Fisher-Yates with the modulo reduction.
  std::vector<std::size_t> w = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  SplitMix64(5).shuffle_modulo(w);
  EXPECT_EQ(w, (std::vector<std::size_t>{3, 6, 0, 4, 5, 1, 2, 9, 7, 8}));
  // below() is unbiased.
  std::array<int, 5> hist{};
  SplitMix64 h(9);
  for (int i = 0; i < 50000; ++i) ++hist[h.below(5)];
  for (int n : hist) EXPECT_NEAR(n, 10000, 500);
  EXPECT_EQ(SplitMix64(1).below(1), 0u);
}

}  // namespace
}  // namespace dmoe
