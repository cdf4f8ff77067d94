// Data-parallel training over c10d (LibTorch 1.13 has no C++ DDP module):
// a TCPStore at MASTER_ADDR:MASTER_PORT (rank 0 serves it) and a Gloo process
// group on CPU. The recipe of training-reference.md §5 "Manual data-parallel
// recipe": parameters broadcast from rank 0 at the start; after the last
// micro-batch of a step, every trainable parameter's gradient is defined
// (zero-filled when unused: MoE experts outside the top-k get none), the
// gradients are flattened into ~25 MiB buckets in one fixed order (by name),
// all-reduced with SUM (Gloo refuses AVG) and divided by the world size.
// With world_size 1 every call is a no-op.
#pragma once

#include <torch/types.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dmoe/train/launch_env.h"

namespace dmoe::train {

class DataParallel {
 public:
  // Connects to the job's store and builds the process group (blocks until
  // every rank has joined; Error(kUnavailable) after `timeout_s`).
  explicit DataParallel(const LaunchEnv& env, double timeout_s = 300);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const { return rank_; }
  int world_size() const { return world_; }

  // Rank 0's values into every rank's tensors (in place).
  void broadcast(const std::vector<torch::Tensor>& tensors);
  // Mean of every rank's gradient, in place; undefined gradients become zeros
  // first so that every rank sends the same buckets.
  void average_gradients(const std::vector<torch::Tensor>& params);
  // Every rank's copy of `t` (same shape and dtype on every rank), by rank.
  std::vector<torch::Tensor> all_gather(const torch::Tensor& t);
  // Sum of a few scalars over ranks (metrics).
  std::vector<double> sum(const std::vector<double>& values);
  void barrier();

 private:
  struct Group;
  int rank_ = 0, world_ = 1;
  std::unique_ptr<Group> group_;
};

}  // namespace dmoe::train
