// A trained model loaded back from a `dmoe train` run (train/README.md "Run
// folder"). CKPT is one of:
//   RUN/checkpoints/step-N/   that checkpoint
//   RUN/stages/<name>/        a stage's final weights
//   RUN/                      its best checkpoint by validation loss
//                             (state.json val_loss), else its latest
// The model config is rebuilt from RUN/config.json exactly as the trainer
// saved it ("model", the effective config after the preset, the overrides and
// the skill scheme's class count) and checked against the hashes beside it:
// Error(kDataErr = 65) naming config.json or model.safetensors and the field
// model_config_hash when config.json's hash or the weights' metadata disagree
// with the rebuilt config. Missing files: Error(kNoInput = 66). The weights
// are loaded strictly; the model is in eval() for inference: argmax view,
// router top-k (DriveMoEImpl::sample).
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/model/config.h"
#include "dmoe/model/drivemoe.h"

namespace dmoe::eval_model {

struct CheckpointInfo {
  std::filesystem::path run, dir, weights;  // RUN, the checkpoint folder, its model.safetensors
  std::int64_t step = -1;                   // from the weights' metadata (-1 when absent)
  std::string stage, view_mode, teacher_force_skill;
  std::string model_config_hash, recipe_hash;
  std::string weights_sha256;
};

struct ModelCheckpoint {
  CheckpointInfo info;
  model::ModelConfig config;
  Json run_config;  // RUN/config.json
  std::string skill_scheme;
  std::vector<std::string> skill_classes;
  std::filesystem::path shards;  // the shard folder the run trained on (config.json "shards")
  model::DriveMoE net{nullptr};

  Json info_json() const;
};

// The checkpoint folder CKPT names (the rules above).
std::filesystem::path resolve_checkpoint(const std::filesystem::path& ckpt);
ModelCheckpoint load_model_checkpoint(const std::filesystem::path& ckpt);

// The fur_x / fur_y percentiles [2] of a shard folder's stats.json (undefined
// tensors without one: trajectories stay in normalized units).
struct TrajectoryScale {
  torch::Tensor lo, hi;
  bool defined() const { return lo.defined(); }
};
TrajectoryScale trajectory_scale(const std::filesystem::path& stats_json);

}  // namespace dmoe::eval_model
