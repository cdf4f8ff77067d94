// A bounded multi-producer multi-consumer FIFO between threads (a worker and
// its consumer, a stage and the next):
//   push(v)   waits while the queue is full; false once it is closed (v dropped)
//   pop()     waits while it is empty and open; nullopt once it is closed and
//             drained, so `while (auto v = q.pop())` ends after the last item
//   close()   wakes everyone: pushes fail from then on, pops drain what is left
// try_push / try_pop never wait. One mutex; producers and consumers wait on
// separate condition variables and each change wakes only a party that can
// make progress (one waiter per item or slot, everyone on close()).
//
// Whatever a thread does before close() is visible to one whose pop() then
// returned nullopt (the mutex orders them): a producer may store its error
// and close, the consumer reads the error after the last item.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace dmoe {

template <class T>
class BlockingQueue {
 public:
  static constexpr std::size_t kUnbounded = SIZE_MAX;

  // `capacity`: items held at most (at least 1).
  explicit BlockingQueue(std::size_t capacity = kUnbounded) : capacity_(capacity < 1 ? 1 : capacity) {}
  BlockingQueue(const BlockingQueue&) = delete;
  BlockingQueue& operator=(const BlockingQueue&) = delete;

  bool push(T v) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
      if (closed_) return false;
      items_.push_back(std::move(v));
    }
    not_empty_.notify_one();
    return true;
  }

  // Moves `v` in and returns true when there is room and the queue is open;
  // otherwise leaves `v` as it was.
  bool try_push(T&& v) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (closed_ || items_.size() >= capacity_) return false;
      items_.push_back(std::move(v));
    }
    not_empty_.notify_one();
    return true;
  }

  std::optional<T> pop() {
    std::optional<T> v;
    {
      std::unique_lock<std::mutex> lock(mu_);
      not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
      if (items_.empty()) return std::nullopt;
      v.emplace(std::move(items_.front()));
      items_.pop_front();
    }
    not_full_.notify_one();
    return v;
  }

  // The front item when there is one (closed or not), without waiting.
  std::optional<T> try_pop() {
    std::optional<T> v;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (items_.empty()) return std::nullopt;
      v.emplace(std::move(items_.front()));
      items_.pop_front();
    }
    not_full_.notify_one();
    return v;
  }

  void close() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      closed_ = true;
    }
    not_full_.notify_all();
    not_empty_.notify_all();
  }

  bool closed() const {
    std::lock_guard<std::mutex> lock(mu_);
    return closed_;
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mu_);
    return items_.size();
  }
  std::size_t capacity() const { return capacity_; }

 private:
  const std::size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable not_full_, not_empty_;
  std::deque<T> items_;
  bool closed_ = false;
};

}  // namespace dmoe
