// The work pool (core/parallel.h): the worker count, parallel_for and
// run_workers.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "dmoe/core/parallel.h"

namespace dmoe {
namespace {

TEST(ResolveWorkers, ZeroIsAllCoresAndTasksCap) {
  EXPECT_EQ(resolve_workers(4, 2), 2);  // never more threads than tasks
  EXPECT_EQ(resolve_workers(4, 0), 1);
  EXPECT_EQ(resolve_workers(3, 100), 3);
  EXPECT_EQ(resolve_workers(3), 3);  // no task limit
  const int all = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(resolve_workers(0), all);
  EXPECT_EQ(resolve_workers(-2), all);
  EXPECT_EQ(resolve_workers(0, 1), 1);
}

TEST(ParallelFor, EveryIndexOnceAndTheFirstErrorWins) {
  std::vector<std::atomic<int>> hits(1000);
  parallel_for(hits.size(), 4, [&](std::size_t i) { ++hits[i]; });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
  parallel_for(0, 4, [&](std::size_t) { FAIL(); });
  std::atomic<int> ran{0};
  EXPECT_THROW(parallel_for(1000, 3,
                            [&](std::size_t i) {
                              ++ran;
                              if (i == 10) throw std::runtime_error("boom");
                            }),
               std::runtime_error);
  // Stops handing out work after the error. With one worker this is exact;
  // with several, the others may finish tiny tasks before they see the flag
  // (asserting ran < 1000 there failed once under load).
  ran = 0;
  EXPECT_THROW(parallel_for(1000, 1,
                            [&](std::size_t i) {
                              ++ran;
                              if (i == 10) throw std::runtime_error("boom");
                            }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 11);
}

TEST(ParallelFor, NoMoreThreadsThanTasks) {
  std::mutex mu;
  std::set<std::thread::id> ids;
  parallel_for(2, 8, [&](std::size_t) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::lock_guard<std::mutex> lock(mu);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_LE(ids.size(), 2u);
}

TEST(RunWorkers, EachWorkerOnceCallerIsWorkerZero) {
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::thread::id> seen(5);
  run_workers(5, [&](int w) { seen[static_cast<std::size_t>(w)] = std::this_thread::get_id(); });
  EXPECT_EQ(seen[0], caller);
  EXPECT_EQ(std::set<std::thread::id>(seen.begin(), seen.end()).size(), 5u);
  int calls = 0;
  run_workers(0, [&](int w) {  // at least one worker: the caller
    EXPECT_EQ(w, 0);
    ++calls;
  });
  EXPECT_EQ(calls, 1);
}

TEST(RunWorkers, RethrowsOnceAllHaveStopped) {
  std::atomic<int> finished{0};
  EXPECT_THROW(run_workers(3,
                           [&](int w) {
                             if (w == 1) throw std::runtime_error("boom");
                             std::this_thread::sleep_for(std::chrono::milliseconds(10));
                             ++finished;
                           }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 2);  // the others ran to their end before the rethrow
}

}  // namespace
}  // namespace dmoe
