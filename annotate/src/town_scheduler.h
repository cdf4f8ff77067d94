// Hands clips to the annotate workers so that they load different towns'
// HD maps at the same time instead of waiting for one another: the clips,
// grouped by town, are dealt to the workers as contiguous runs of about equal
// length; a worker takes the next clip of its own run, and once its run is
// empty it takes the last clip of the run with the most clips left (the town
// that run's owner reaches last). With one run per worker the first map each
// worker needs is a different one whenever there are at least as many towns
// as workers. The order of the outputs does not depend on this (every clip
// writes its own files and its own manifest slot).
#pragma once

#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace dmoe::annotate {

class TownScheduler {
 public:
  // `towns[i]` is clip i's town ("" when unknown); `workers` >= 1.
  TownScheduler(const std::vector<std::string>& towns, int workers);
  // The next clip index for `worker` (0-based), or nothing when all are taken.
  std::optional<std::size_t> next(int worker);
  // The order in which clips are grouped (by town, then input order).
  const std::vector<std::size_t>& order() const { return order_; }

 private:
  struct Run {
    std::size_t begin = 0, end = 0;  // positions in order_
  };
  std::vector<std::size_t> order_;
  std::vector<Run> runs_;
  std::mutex mu_;
};

}  // namespace dmoe::annotate
