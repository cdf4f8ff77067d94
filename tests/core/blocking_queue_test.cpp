// BlockingQueue (core/blocking_queue.h): FIFO order, the capacity bound,
// close() waking producers and consumers, draining after close.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "dmoe/core/blocking_queue.h"

namespace dmoe {
namespace {

using namespace std::chrono_literals;

TEST(BlockingQueue, FifoThenDrainsAfterClose) {
  BlockingQueue<int> q;
  EXPECT_TRUE(q.push(1));
  EXPECT_TRUE(q.push(2));
  q.close();
  EXPECT_TRUE(q.closed());
  EXPECT_FALSE(q.push(3));  // closed: refused
  EXPECT_EQ(q.pop(), 1);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), std::nullopt);  // closed and empty
  EXPECT_EQ(q.pop(), std::nullopt);
}

TEST(BlockingQueue, TryPushAndTryPopNeverWait) {
  BlockingQueue<std::unique_ptr<int>> q(1);
  EXPECT_EQ(q.capacity(), 1u);
  EXPECT_EQ(q.try_pop(), std::nullopt);
  auto a = std::make_unique<int>(7);
  EXPECT_TRUE(q.try_push(std::move(a)));
  EXPECT_EQ(a, nullptr);
  auto b = std::make_unique<int>(8);
  EXPECT_FALSE(q.try_push(std::move(b)));  // full: b is left as it was
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(*b, 8);
  auto got = q.try_pop();
  ASSERT_TRUE(got && *got);
  EXPECT_EQ(**got, 7);
  q.close();
  EXPECT_FALSE(q.try_push(std::move(b)));  // closed
  EXPECT_NE(b, nullptr);
}

TEST(BlockingQueue, PushWaitsForRoom) {
  BlockingQueue<int> q(2);
  ASSERT_TRUE(q.push(0));
  ASSERT_TRUE(q.push(1));
  std::atomic<bool> pushed{false};
  std::thread producer([&] {
    q.push(2);  // full: waits for the pop below
    pushed = true;
  });
  std::this_thread::sleep_for(30ms);
  EXPECT_FALSE(pushed.load());
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.pop(), 0);
  producer.join();
  EXPECT_TRUE(pushed.load());
  EXPECT_EQ(q.pop(), 1);
  EXPECT_EQ(q.pop(), 2);
}

TEST(BlockingQueue, CloseWakesWaitingProducerAndConsumer) {
  BlockingQueue<int> full(1);
  ASSERT_TRUE(full.push(0));
  std::atomic<int> push_result{-1};
  std::thread producer([&] { push_result = full.push(1) ? 1 : 0; });
  BlockingQueue<int> empty;
  std::atomic<int> pop_result{-1};
  std::thread consumer([&] { pop_result = empty.pop().has_value() ? 1 : 0; });
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(push_result.load(), -1);  // both still waiting
  EXPECT_EQ(pop_result.load(), -1);
  full.close();
  empty.close();
  producer.join();
  consumer.join();
  EXPECT_EQ(push_result.load(), 0);
  EXPECT_EQ(pop_result.load(), 0);
  EXPECT_EQ(full.pop(), 0);  // what was queued before close() is still there
}

TEST(BlockingQueue, ManyProducersManyConsumersEveryItemOnce) {
  constexpr int kProducers = 3, kConsumers = 3, kEach = 2000;
  BlockingQueue<int> q(4);
  std::vector<std::atomic<int>> seen(kProducers * kEach);
  std::vector<std::thread> producers, consumers;
  for (int c = 0; c < kConsumers; ++c)
    consumers.emplace_back([&] {
      while (std::optional<int> v = q.pop()) ++seen[static_cast<std::size_t>(*v)];
    });
  for (int p = 0; p < kProducers; ++p)
    producers.emplace_back([&, p] {
      for (int i = 0; i < kEach; ++i) ASSERT_TRUE(q.push(p * kEach + i));
    });
  for (auto& t : producers) t.join();
  q.close();
  for (auto& t : consumers) t.join();
  for (const auto& s : seen) EXPECT_EQ(s.load(), 1);
}

TEST(BlockingQueue, OneProducerKeepsItsOrder) {
  BlockingQueue<int> q(3);
  std::thread producer([&] {
    for (int i = 0; i < 500; ++i) q.push(i);
    q.close();
  });
  int expect = 0;
  while (std::optional<int> v = q.pop()) EXPECT_EQ(*v, expect++);
  producer.join();
  EXPECT_EQ(expect, 500);
}

}  // namespace
}  // namespace dmoe
