// The work pool shared by every batch stage (synth, annotate, dataset build
// and verify, audit): one way to count workers and two ways to run them.
//
//   resolve_workers(requested, tasks)  --workers/-j as a thread count
//   parallel_for(n, workers, fn)       fn(i) for every i in [0, n), in no
//                                      particular order
//   run_workers(workers, fn)           fn(w) once on each worker w, for loops
//                                      that pick their own next task (e.g. a
//                                      scheduler that knows which task suits
//                                      which worker)
//
// The caller's thread is worker 0. The first exception is rethrown once every
// thread has stopped (parallel_for stops handing out work after it). Outputs
// must not depend on the order or the worker count: every caller writes
// per-task results into its own slot.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace dmoe {

// Worker threads for a request of `requested` (0 or less: all cores), at most
// `tasks` (SIZE_MAX: no limit), at least 1.
inline int resolve_workers(int requested, std::size_t tasks = SIZE_MAX) {
  const std::size_t w =
      requested > 0 ? static_cast<std::size_t>(requested) : std::max(1u, std::thread::hardware_concurrency());
  return static_cast<int>(std::max<std::size_t>(1, std::min(w, tasks)));
}

// Runs fn(w) for w in [0, max(1, workers)), each on its own thread (w = 0 on
// the caller's).
template <class Fn>
void run_workers(int workers, Fn&& fn) {
  std::exception_ptr error;
  std::mutex mu;
  auto work = [&](int w) {
    try {
      fn(w);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

// Runs fn(i) for every i in [0, n) on min(workers, n) threads.
template <class Fn>
void parallel_for(std::size_t n, int workers, Fn&& fn) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  const std::size_t t =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(1, workers)), std::max<std::size_t>(n, 1));
  run_workers(static_cast<int>(t), [&](int) {
    while (!failed.load(std::memory_order_relaxed)) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        fn(i);
      } catch (...) {
        failed = true;
        throw;
      }
    }
  });
}

}  // namespace dmoe
