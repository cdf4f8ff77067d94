// Flow matching (drivemoe-implementation.md 5.4): t = 0 is noise, t = 1 is data.
//   psi_t = (1 - (1 - sigma) t) x0 + t x1,  u = x1 - (1 - sigma) x0,
//   t = (1 - sigma)(1 - z), z ~ Beta(alpha, beta); inference: Euler from t = 0 in `steps`
//   steps of 1/steps, then clip to [-clip, clip].
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <functional>

#include "dmoe/model/config.h"

namespace dmoe::model {

// The training noise, drawn outside the model (parity with the Python reference).
struct Noise {
  torch::Tensor x0;            // [B, H, action_dim] ~ N(0, I)
  torch::Tensor t;             // [B] in [0, 1]
  torch::Tensor gumbel;        // [B, 5] Gumbel(0, 1); only for ViewMode::kGumbel (else undefined)
  torch::Tensor router_noise;  // [B, K] N(0, 1); only with action_moe.router_noise > 0 (else undefined)
};

// t has shape [B]; x0, x1 [B, ...].
torch::Tensor psi_t(const torch::Tensor& x0, const torch::Tensor& x1, const torch::Tensor& t, double sigma);
torch::Tensor target_velocity(const torch::Tensor& x0, const torch::Tensor& x1, double sigma);

// z ~ Beta(alpha, beta) [B] (beta == 1: the exact inverse CDF z = U^(1/alpha); else the
// ratio of two Gamma draws), then t = (1 - sigma)(1 - z).
torch::Tensor sample_beta(int64_t batch, double alpha, double beta, at::Generator& gen);
torch::Tensor sample_time(int64_t batch, at::Generator& gen, double alpha = 1.5, double beta = 1.0,
                          double sigma = 0.001);
// Gumbel(0, 1) noise of `shape`: -log(-log U), U in (0, 1).
torch::Tensor sample_gumbel(at::IntArrayRef shape, at::Generator& gen);

// Draws x0, t (from cfg.flow), gumbel when `gumbel`, router_noise when the config has
// action_moe.router_noise > 0, in that order from `gen`.
Noise draw_noise(const ModelConfig& cfg, int64_t batch, at::Generator& gen, bool gumbel);

// x <- x + dt v(x, t) from t = 0, dt = 1/steps (no clipping).
torch::Tensor euler_integrate(const torch::Tensor& x0, int steps,
                              const std::function<torch::Tensor(const torch::Tensor&, double)>& v);
torch::Tensor clip_trajectory(const torch::Tensor& x, double clip);

// Percentile min-max normalisation to [-1, 1] (drivemoe-implementation.md 4):
// z~ = 2 (z - lo) / (hi - lo) - 1 and back, z = (z~ + 1)(hi - lo) / 2 + lo; lo and hi
// broadcast over the last dimension (e.g. [2]: fur_x, fur_y).
torch::Tensor normalize(const torch::Tensor& traj, const torch::Tensor& lo, const torch::Tensor& hi);
torch::Tensor denormalize(const torch::Tensor& traj, const torch::Tensor& lo, const torch::Tensor& hi);

}  // namespace dmoe::model
