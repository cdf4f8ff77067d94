// `dmoe train`: runs a recipe's stages one after another on a shard folder
// (drivemoe-implementation.md §5.5): two AdamW optimizers (the VLM side and
// the action side), warmup + cosine per group, gradient clipping over all
// trained parameters, accumulation to the global batch, freezing by name,
// data parallel over c10d when launched by torchrun / Slurm, validation on
// the shards' val split, checkpoints with exact resume, metrics.jsonl and the
// curves page. Layout of RUN:
//   config.json               the effective recipe + model config and their hashes
//   metrics.jsonl             one record per log step / validation (metrics.h)
//   checkpoints/step-N/       checkpoint.h (last N + the best by validation loss)
//   stages/<name>/model.safetensors   each stage's final weights (stage:<name> inits)
//   report.html               training curves and expert usage
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/core/progress.h"

namespace dmoe::train {

struct TrainJob {
  std::filesystem::path recipe;
  std::vector<std::string> sets;  // --set key=value
  std::filesystem::path shards;
  std::filesystem::path out;
  bool resume = false;
  ProgressMode progress = ProgressMode::kAuto;

  // Error(kUsage) naming the field: recipe, shards and out given.
  void validate() const;
};

// Runs the job; returns the summary printed on stdout. Errors: Error with
// the sysexits code (78 config, 65 data, 73 an output folder that holds
// something else, 69 a process group that cannot be joined).
Json run_training(const TrainJob& job);

}  // namespace dmoe::train
