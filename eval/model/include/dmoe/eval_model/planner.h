// The model as a planner for one frame, for a closed-loop agent: built from a
// checkpoint (model_checkpoint.h rules), it takes ONE sample's tensors as the
// loader yields them (shards/loader: images [7, 3, S, S] in [-1, 1], state
// [5, 10] and nav [2] normalized with the run's stats.json; a leading batch
// dimension of 1 is accepted too) and returns the waypoints in metres in the
// ego frame (x forward, y right), the chosen view and the routers'
// probabilities. The Euler noise comes from a generator seeded once, so a
// sequence of plan() calls is deterministic.
#pragma once

#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/eval_model/model_checkpoint.h"

namespace dmoe::eval_model {

struct PlannerOptions {
  // stats.json for the de-normalisation; empty: the run's shard folder's
  // (config.json "shards"); Error(kNoInput) when neither exists.
  std::filesystem::path stats;
  int euler_steps = 0;  // 0: the model config's flow.steps
  std::uint64_t seed = 0;
  int threads = 0;  // torch intra-op threads; 0 leaves torch's setting

  // Error(kUsage) naming the field: euler_steps in 0..1000, threads >= 0.
  void validate() const;
};

struct Plan {
  std::vector<std::array<double, 2>> waypoints;  // [H] metres, ego frame; waypoints[0] ~ the current position
  int view = -1;                     // chosen candidate 0..4 (FL, FR, B, BL, BR); -1 without router
  std::vector<double> camera_probs;  // [5] softmax of the camera router (empty without)
  std::vector<double> skill_probs;   // [K] softmax of the skill router at the last Euler step
  std::vector<int> experts;          // the last step's top-k experts (trajectory routing)
};

class Planner {
 public:
  explicit Planner(const std::filesystem::path& checkpoint, PlannerOptions options = {});
  Plan plan(const torch::Tensor& images, const torch::Tensor& state, const torch::Tensor& nav);

  const ModelCheckpoint& checkpoint() const { return ckpt_; }
  int horizon() const { return ckpt_.config.horizon; }

 private:
  PlannerOptions opt_;
  ModelCheckpoint ckpt_;
  TrajectoryScale scale_;
  at::Generator gen_;
};

}  // namespace dmoe::eval_model
