// Shared helpers of the model tests: the tiny preset and seeded random inputs.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/model/config.h"
#include "dmoe/model/drivemoe.h"

namespace dmoe::model::test {

inline std::filesystem::path config_dir() {
  return std::filesystem::path(DMOE_SOURCE_DIR) / "train/configs/model";
}

inline ModelConfig preset(const std::string& name, const std::vector<std::string>& overrides = {},
                          const std::vector<std::string>& ablations = {}) {
  std::vector<std::filesystem::path> overlays;
  for (const auto& a : ablations) overlays.push_back(config_dir() / "ablations" / (a + ".yaml"));
  return load_model_config(config_dir() / (name + ".yaml"), overrides, overlays);
}

inline ModelConfig tiny(const std::vector<std::string>& overrides = {}) { return preset("tiny", overrides); }

struct Batch {
  Inputs in;
  torch::Tensor traj;
  Noise noise;
};

inline Batch make_batch(const ModelConfig& c, int64_t B, uint64_t seed, bool gumbel = false) {
  at::Generator g = at::detail::createCPUGenerator(seed);
  Batch b;
  const int64_t S = c.image_size;
  b.in.images = torch::rand({B, kNumImages, 3, S, S}, g) * 2 - 1;
  b.in.state = torch::randn({B, c.cond_steps, c.proprio_dim}, g);
  b.in.nav = torch::randn({B, kNavDim}, g);
  b.in.camera_id = torch::randint(0, kNumCandidates, {B}, g, torch::kLong);
  b.in.skill_id = torch::randint(0, c.action_moe.skill_experts, {B}, g, torch::kLong);
  b.traj = torch::rand({B, c.horizon, c.action_dim}, g) * 2 - 1;
  b.noise = draw_noise(c, B, g, gumbel);
  return b;
}

inline torch::Tensor param(torch::nn::Module& m, const std::string& name) {
  const auto params = m.named_parameters();
  const torch::Tensor* p = params.find(name);
  if (!p) throw std::runtime_error("no parameter " + name);
  return *p;
}

// Sum of |grad| (0 when the gradient is undefined).
inline double grad_abs(torch::nn::Module& m, const std::string& name) {
  const torch::Tensor g = param(m, name).grad();
  return g.defined() ? g.abs().sum().item<double>() : 0.0;
}

}  // namespace dmoe::model::test
