// `dmoe eval-open-loop`: a trained checkpoint on a shard split, open loop
// (drivemoe-implementation.md §6.1). Per sample: the Euler sample of the
// trajectory (argmax view, router top-k) with the trainer's validation noise
// protocol (model/validation.h; noise stream seed = stream_seed(seed,
// kValidationStream, 0, 0), recipe.h), the metrics of model/trajectory_metrics.h
// in metres, the collision of the predicted trajectory with boxes.npy
// (collision.h), both routers' classification reports (classification.h), the
// expert load per ground-truth skill, breakdowns per skill class and per
// scenario type; latency of the model's sample() alone, peak RSS, parameters.
//
// Samples are read in the trainer's validation order (the loader without
// shuffle or augmentation, the run's data.workers decode threads), so with the
// run's micro-batch and seed (the defaults) the first validation.batches
// batches see exactly the noise the trainer's validation saw.
// Determinism: the same checkpoint, shards, split, --batch, --seed, --limit and
// --euler-steps give the same open_loop.json except its `timing` object.
// Torch-free interface.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "dmoe/core/ordered_json.h"

namespace dmoe::eval_model {

struct OpenLoopOptions {
  std::filesystem::path checkpoint;  // CKPT (model_checkpoint.h)
  std::filesystem::path shards;      // a `dmoe dataset build` folder of the checkpoint's horizon and scheme
  std::filesystem::path out;         // open_loop.json, report.html
  std::string split = "val";
  int batch = 0;                      // 0: the run's data.micro_batch
  int threads = 0;                    // torch intra-op threads; 0: all cores
  std::optional<std::uint64_t> seed;  // noise and picture seed; default: the run's recipe seed
  int euler_steps = 0;                // 0: the model config's flow.steps (10 in every preset)
  int pictures = 4;                   // seeded frames, then as many other worst-FDE frames, in report.html
  std::int64_t limit = 0;             // at most this many samples; 0: the whole split

  // Error(kUsage = 64) naming the option: CKPT, --shards, --out given; --batch
  // in 0..4096; --threads >= 0; --euler-steps in 0..1000; --pictures in
  // 0..100; --limit >= 0; --split not empty.
  void validate() const;
};

struct OpenLoopResult {
  Json report;   // open_loop.json
  Json summary;  // the stdout summary
  std::string table;
};

OpenLoopResult run_open_loop(const OpenLoopOptions& options);

}  // namespace dmoe::eval_model
