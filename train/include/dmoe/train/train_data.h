// The trainer's view of a shard folder (on top of dmoe_loader):
//  - the skill column chosen by scheme name (manifest "schemes"), its classes,
//    and the camera / skill class counts of the train split (focal-loss alpha);
//  - a fixed number of micro-batches per epoch, equal on every rank: the
//    smallest rank's share of that epoch's shard assignment divided by the
//    micro-batch (a rank with more samples drops its tail), so no rank ever
//    waits on a collective that the others will not join;
//  - an exact position (epoch, micro-batch index) to resume from;
//  - prefetch: the next batch is collated on a background thread while the
//    step runs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "dmoe/loader/loader.h"

namespace dmoe::train {

struct ShardFacts {
  std::filesystem::path dir;
  int horizon = 0;
  std::string scheme;
  int scheme_column = -1;
  std::vector<std::string> classes;         // of the scheme
  std::vector<std::int64_t> camera_counts;  // 5, train split
  std::vector<std::int64_t> skill_counts;   // per class, train split
  std::uint64_t train_samples = 0, val_samples = 0;
};
// Error(kDataErr, DIR/manifest.json, "schemes") when the scheme is absent.
ShardFacts read_shard_facts(const std::filesystem::path& dir, const std::string& scheme);

struct DataOptions {
  std::filesystem::path dir;
  std::string split = "train";
  std::string scheme = "drivemoe7";
  int micro_batch = 8;
  int rank = 0, world_size = 1;
  int workers = 2;
  int shuffle_buffer = 256;
  std::uint64_t seed = 0;
  int image_size = 224;
  bool augment = true;
  bool prefetch = true;
  bool shuffle = true;  // false for validation: file order
};

// A batch with the scheme's skill column: skill_id [B] (-1 = no label).
struct TrainBatch {
  shards::Batch batch;
  torch::Tensor skill_id;
  std::uint64_t epoch = 0;
  std::int64_t index = 0;  // micro-batch index within the epoch
};

class TrainData {
 public:
  TrainData(DataOptions options, const ShardFacts& facts);
  ~TrainData();
  TrainData(const TrainData&) = delete;
  TrainData& operator=(const TrainData&) = delete;

  // Micro-batches in `epoch` on every rank (>= 1; Error(kDataErr) when the
  // smallest rank's share is below one micro-batch).
  std::int64_t batches_in_epoch(std::uint64_t epoch) const;
  // The next micro-batch; after the epoch's last one the next epoch starts.
  TrainBatch next();
  // Positions the stream so that next() returns micro-batch `index` of `epoch`
  // (the skipped samples are read, not returned: the order stays exact).
  void seek(std::uint64_t epoch, std::int64_t index);
  // Where next() will read: (epoch, index).
  std::uint64_t epoch() const { return epoch_; }
  std::int64_t index() const { return index_; }
  const DataOptions& options() const { return opt_; }
  // stats.json of the shard folder (state / nav / traj are normalized with it), if any.
  const std::optional<shards::NormStats>& stats() const { return stats_; }

 private:
  TrainBatch fetch();
  void restart(std::uint64_t epoch);

  DataOptions opt_;
  int column_ = -1;
  std::vector<std::uint64_t> shard_samples_;
  std::optional<shards::NormStats> stats_;
  std::unique_ptr<shards::Loader> loader_;
  std::uint64_t epoch_ = 0;
  std::int64_t index_ = 0;
  std::uint64_t loader_epoch_ = ~std::uint64_t{0};
  std::int64_t loader_index_ = 0;
  std::future<TrainBatch> pending_;
};

}  // namespace dmoe::train
