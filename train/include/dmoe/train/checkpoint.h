// Training checkpoints (RUN/checkpoints/step-<9 digits>/), written only by
// rank 0, atomically: the files go to a temp folder beside it (each fsynced)
// which is then renamed, so a checkpoint folder is either whole or absent.
//   model.safetensors      the weights (float32; Python opens it with numpy alone),
//                          metadata: stage, view_mode, teacher_force_skill,
//                          model_config_hash, recipe_hash
//   optimizer.safetensors  each AdamW group's moments and step counts:
//                          "<group>/<param>.exp_avg", ".exp_avg_sq", ".step" (I64)
//   rng.safetensors        generator states (U8): the noise stream and torch's default
//   state.json             stage, stage_index, step (global), stage_step, data
//                          position (epoch, index), val_loss, best_val_loss, hashes
// Retention keeps the last N and the best by validation loss.
#pragma once

#include <torch/optim/adamw.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/model/weights.h"

namespace dmoe::train {

// One AdamW and the names of its parameters, in its group order.
struct OptimizerSlot {
  std::string name;  // "vlm", "action"
  torch::optim::AdamW* optimizer = nullptr;
  std::vector<std::string> param_names;
};

model::NamedTensors optimizer_tensors(const std::vector<OptimizerSlot>& slots);
// Puts saved moments back (by parameter name); Error(kDataErr, file, tensor)
// when a trained parameter has no saved state of the right shape.
void restore_optimizers(const std::vector<OptimizerSlot>& slots, const model::NamedTensors& saved,
                        const std::string& source);

struct CheckpointFiles {
  model::NamedTensors weights;
  model::Metadata weight_metadata;
  model::NamedTensors optimizer;
  model::NamedTensors rng;
  Json state;
};

// Writes RUN/checkpoints/step-<step>/ and applies the retention; returns its path.
std::filesystem::path save_checkpoint(const std::filesystem::path& run, std::int64_t step,
                                      const CheckpointFiles& files, int keep_last);
// The checkpoint folders of a run, by step (complete ones only: state.json present).
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& run);
std::optional<std::filesystem::path> latest_checkpoint(const std::filesystem::path& run);
Json read_checkpoint_state(const std::filesystem::path& checkpoint);

}  // namespace dmoe::train
