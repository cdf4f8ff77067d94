// DriveMoE / Drive-pi0 (spec: train/README.md "Model"; drivemoe-implementation.md 5): a
// SigLIP vision tower, a linear projector, learned prompt tokens, a Gemma VLM and a Gemma
// action expert (with proprio tokens) in one block-masked joint attention per layer, the
// Vision MoE camera router and the Action MoE skill experts. Drive-pi0 is the same class
// with extra_views none and action_moe.routing none. CPU float32.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "dmoe/model/config.h"
#include "dmoe/model/flow.h"

namespace dmoe::model {

// The loader's batch (B = batch): images float32 [B, 7, 3, S, S] in [-1, 1] (front,
// front_prev, FL, FR, B, BL, BR), state [B, cond_steps, proprio_dim], nav [B, 2],
// camera_id [B] int64 in 0..4, skill_id [B] int64 in 0..K-1 or -1.
struct Inputs {
  torch::Tensor images, state, nav, camera_id, skill_id;
};

struct LossOptions {
  ViewMode view_mode = ViewMode::kGroundTruth;
  bool teacher_force_skill = false;
  double lambda_cam = 10, lambda_act = 10;
  bool focal = true;  // false: plain cross entropy
  double gamma = 2;
  torch::Tensor camera_alpha, skill_alpha;  // alpha_from_counts (losses.h); undefined: all 1
};

struct LossOutput {
  torch::Tensor total, fm, cam, act;  // cam / act are 0 when the model has no such router
  torch::Tensor cam_logits;           // [B, 5] (routed)
  torch::Tensor skill_logits;         // [B, K] (MoE)
  torch::Tensor view;  // [B] int64: the view whose embedding was added (routed), else undefined
  // p-hat, the mixing weights (0 off the selection): [B, K] (trajectory) or [B, L, H, K] (token).
  torch::Tensor expert_weights;
};

struct SampleOptions {
  int steps = 0;  // 0: flow.steps of the config
  bool use_cache = true;
};

struct SampleOutput {
  torch::Tensor traj;          // [B, H, action_dim], clipped, normalized units
  torch::Tensor cam_logits;    // [B, 5] (routed)
  torch::Tensor view;          // [B] (routed)
  torch::Tensor skill_logits;  // [B, K] of the last step (MoE)
  torch::Tensor experts;       // top-k expert ids of the last step: [B, k] (trajectory), [B, L, H, k] (token)
};

// Per-layer keys and values of the VLM tokens (after RoPE, [B, kv_heads, N_vlm, head_dim])
// and of the proprio tokens, for tests of the attention mask.
struct ForwardTrace {
  std::vector<torch::Tensor> vlm_k, vlm_v, proprio_k, proprio_v;
};

// The additive joint-attention mask [N, N], N = n_vlm + n_proprio + n_action, token order
// vlm (n_vlm_valid valid tokens, then padding), proprio, action; 0 where a query may attend,
// float32 min elsewhere: VLM and padding queries see the valid VLM keys; proprio also sees
// proprio; action sees everything but padding.
torch::Tensor joint_attention_mask(int64_t n_vlm_valid, int64_t n_vlm, int64_t n_proprio, int64_t n_action);

namespace detail {
struct Parts;
}

class DriveMoEImpl : public torch::nn::Module {
 public:
  explicit DriveMoEImpl(ModelConfig cfg);
  ~DriveMoEImpl() override;

  const ModelConfig& config() const { return cfg_; }

  // Training loss; traj [B, H, action_dim] normalized (x1).
  LossOutput loss(const Inputs& in, const torch::Tensor& traj, const Noise& noise, const LossOptions& opt);
  // v_pred [B, H, action_dim] from the joint (uncached) forward at x_t [B, H, action_dim], t [B].
  // gumbel: [B, 5] for ViewMode::kGumbel.
  torch::Tensor velocity(const Inputs& in, const torch::Tensor& x_t, const torch::Tensor& t, ViewMode mode,
                         bool teacher_force_skill, const torch::Tensor& gumbel = {},
                         ForwardTrace* trace = nullptr);
  // Euler sampling from x0 (argmax view), no gradient.
  SampleOutput sample(const Inputs& in, const torch::Tensor& x0, const SampleOptions& opt = {});
  // Deterministic initialisation from `seed` (train/README.md lists the scheme).
  void reset_parameters(uint64_t seed);

 private:
  ModelConfig cfg_;
  std::unique_ptr<detail::Parts> parts_;
};
TORCH_MODULE(DriveMoE);

}  // namespace dmoe::model
