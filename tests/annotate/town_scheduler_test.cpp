// TownScheduler (annotate/src, internal): every clip handed out exactly once,
// workers start on different towns, stealing takes the far end of a run.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "town_scheduler.h"

namespace dmoe::annotate {
namespace {

std::vector<std::string> five_towns_of_12() {
  std::vector<std::string> towns;
  for (int c = 0; c < 60; ++c) towns.push_back("Town" + std::to_string(3 + (c % 5)));  // interleaved by name
  return towns;
}

TEST(TownScheduler, EveryClipExactlyOnceWhateverTheInterleaving) {
  const auto towns = five_towns_of_12();
  for (int workers : {1, 2, 3, 7}) {
    TownScheduler s(towns, workers);
    std::multiset<std::size_t> seen;
    // Round-robin over the workers, with worker 0 asking twice as often.
    for (bool any = true; any;) {
      any = false;
      for (int w = 0; w < workers; ++w)
        for (int k = 0; k < (w == 0 ? 2 : 1); ++k)
          if (const auto i = s.next(w)) seen.insert(*i), any = true;
    }
    ASSERT_EQ(seen.size(), towns.size()) << workers << " workers";
    for (std::size_t i = 0; i < towns.size(); ++i) EXPECT_EQ(seen.count(i), 1u) << "clip " << i;
    EXPECT_FALSE(s.next(0).has_value());
  }
}

TEST(TownScheduler, TwoWorkersStartOnDifferentTownsAndKeepTheirTown) {
  const auto towns = five_towns_of_12();
  TownScheduler s(towns, 2);
  const std::size_t a = *s.next(0), b = *s.next(1);
  EXPECT_NE(towns[a], towns[b]);
  EXPECT_EQ(towns[a], "Town3");  // run 0 starts at the first town, run 1 in the middle
  // A worker's consecutive clips share a town until the town runs out.
  std::vector<std::string> seq{towns[a]};
  for (int k = 0; k < 11; ++k) seq.push_back(towns[*s.next(0)]);
  for (const auto& t : seq) EXPECT_EQ(t, "Town3");
}

TEST(TownScheduler, AnIdleWorkerStealsTheEndOfTheLongestRun) {
  // Worker 1's run is empty at once (one clip each); then it steals from the
  // back of worker 0's run, i.e. the town worker 0 reaches last.
  const std::vector<std::string> towns{"A", "A", "A", "B", "C", "C"};
  TownScheduler s(towns, 2);
  EXPECT_EQ(towns[*s.next(0)], "A");
  EXPECT_EQ(towns[*s.next(1)], "B");
  EXPECT_EQ(towns[*s.next(1)], "C");  // own run: B, C, C
  EXPECT_EQ(towns[*s.next(1)], "C");
  EXPECT_EQ(*s.next(1), 2u);  // stolen: the last A, from the back of run 0
  EXPECT_EQ(*s.next(0), 1u);
  EXPECT_FALSE(s.next(0).has_value());
  EXPECT_FALSE(s.next(1).has_value());
}

}  // namespace
}  // namespace dmoe::annotate
