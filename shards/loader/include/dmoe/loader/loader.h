// The training loader (library dmoe_loader, LibTorch): batches of the shard
// samples as tensors, on top of SampleStream (sample_stream.h: shard split by
// rank and worker, shuffle buffer, multi-threaded libjpeg-turbo decode with
// DCT scaling + resize, optional DriveMoE augmentation; deterministic by seed
// and epoch).
//
// Batch tensors (B = batch size, V = views, H = horizon):
//   images     float32 [B, V, 3, h, w] in [-1, 1] (DM: /255, (x - 0.5) / 0.5),
//              or uint8 [B, V, h, w, 3] with uint8_images; views in
//              StreamOptions::views order (default: front, front_prev, FL, FR, B, BL, BR)
//   state      float32 [B, 5, 10]   normalized with stats.json when given
//   nav        float32 [B, 2]       (normalized with command_far_x/_y)
//   traj       float32 [B, H, 2]    (normalized with fur_x/_y)
//   camera_id  int64   [B]          0..4 over (FL, FR, B, BL, BR)
//   skill_id   int64   [B, S]       one column per scheme (manifest order), -1 = no label
//   boxes      float32 [B, K, H, 6] zero-padded to the batch's largest K (with_boxes only)
//   keys       "<clip>/<frame>" per row
// The last batch of an epoch may be short unless drop_last.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/shards/sample_stream.h"
#include "dmoe/shards/stats.h"

namespace dmoe::shards {

struct LoaderOptions {
  StreamOptions stream;
  int batch_size = 8;
  bool drop_last = false;
  std::optional<NormStats> stats;  // normalize state / nav / traj
  bool uint8_images = false;
  bool with_boxes = false;

  // Error(kUsage = 64) naming the field: batch_size >= 1 (the stream's fields:
  // StreamOptions::validate(), called by the SampleStream). Loader's
  // constructor calls it.
  void validate() const;
};

struct Batch {
  torch::Tensor images, state, nav, traj, camera_id, skill_id, boxes;
  std::vector<std::string> keys;
  int64_t size() const { return static_cast<int64_t>(keys.size()); }
};

class Loader {
 public:
  explicit Loader(LoaderOptions options);
  ~Loader();
  // Options for a split of a shard folder: its shards from manifest.json and,
  // when present, stats.json for normalization.
  static LoaderOptions for_split(const std::filesystem::path& dir, const std::string& split);

  void set_epoch(std::uint64_t epoch);  // (re)starts streaming; called by the first next() otherwise
  std::optional<Batch> next();

 private:
  class BufferPool;
  torch::Tensor empty(std::vector<int64_t> sizes, torch::ScalarType type);

  LoaderOptions opt_;
  SampleStream stream_;
  std::shared_ptr<BufferPool> pool_;
  bool started_ = false;
  std::vector<StreamSample> rows_;
};

}  // namespace dmoe::shards
