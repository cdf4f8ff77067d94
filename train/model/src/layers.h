// Internal building blocks of DriveMoE (drivemoe-implementation.md 5.1-5.3): SigLIP, the
// Gemma decoder layer of one mixture, RMSNorm (1 + w), the gated MLP, the MoE MLP, the skill
// and camera routers, the joint attention over several mixtures, RoPE and the sinusoidal
// time embedding. Module and member names are the state-dict names of the spec.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "dmoe/model/config.h"

namespace dmoe::model::detail {

// x * rsqrt(mean(x^2) + eps) * (1 + weight), in float32; weight initialised to 0.
class RmsNormImpl : public torch::nn::Module {
 public:
  RmsNormImpl(int64_t dim, double eps);
  torch::Tensor forward(const torch::Tensor& x) const;
  torch::Tensor weight;

 private:
  double eps_;
};
TORCH_MODULE(RmsNorm);

// down(gelu_tanh(gate(x)) * up(x)), no biases.
class GemmaMlpImpl : public torch::nn::Module {
 public:
  GemmaMlpImpl(int64_t width, int64_t hidden);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear gate_proj{nullptr}, up_proj{nullptr}, down_proj{nullptr};
};
TORCH_MODULE(GemmaMlp);

// y = sum_j shared_j(x) + sum_k weights[:, k] * skill_k(x) over the rows whose mask[:, k] is
// set (the other rows never reach expert k). x [R, A], weights [R, K] float, mask [R, K] bool.
class MoeMlpImpl : public torch::nn::Module {
 public:
  MoeMlpImpl(int64_t width, int64_t hidden, int64_t shared, int64_t skill);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& weights, const torch::Tensor& mask);
  std::vector<GemmaMlp> shared, skill;
};
TORCH_MODULE(MoeMlp);

class GemmaAttentionImpl : public torch::nn::Module {
 public:
  GemmaAttentionImpl(int64_t width, int64_t heads, int64_t kv_heads, int64_t head_dim);
  torch::nn::Linear q_proj{nullptr}, k_proj{nullptr}, v_proj{nullptr}, o_proj{nullptr};
};
TORCH_MODULE(GemmaAttention);

// One mixture's layer: self_attn, mlp (dense: GemmaMlp; MoE: MoeMlp), the two norms.
class DecoderLayerImpl : public torch::nn::Module {
 public:
  DecoderLayerImpl(const ModelConfig& c, int64_t width, int64_t mlp, bool moe);
  GemmaAttention self_attn{nullptr};
  GemmaMlp mlp{nullptr};  // dense layers
  MoeMlp moe{nullptr};    // MoE layers (registered as "mlp")
  RmsNorm input_layernorm{nullptr}, post_attention_layernorm{nullptr};
};
TORCH_MODULE(DecoderLayer);

// "layers": children named by layer index; a mixture may own only some indices.
class LayerStackImpl : public torch::nn::Module {
 public:
  explicit LayerStackImpl(int64_t depth) : layers(static_cast<std::size_t>(depth), nullptr) {}
  void add(int64_t i, DecoderLayer layer);
  std::vector<DecoderLayer> layers;
};
TORCH_MODULE(LayerStack);

// A mixture (vlm, action, proprio): its layers and, for action, the final norm.
class MixtureImpl : public torch::nn::Module {
 public:
  MixtureImpl(const ModelConfig& c, int64_t width, bool final_norm);
  LayerStack layers{nullptr};
  RmsNorm norm{nullptr};
};
TORCH_MODULE(Mixture);

// logits = x W^T / |temperature| over the last dimension.
class SkillRouterImpl : public torch::nn::Module {
 public:
  SkillRouterImpl(int64_t width, int64_t experts);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear router_linear{nullptr};
  torch::Tensor temperature;
};
TORCH_MODULE(SkillRouter);

// nn.MultiheadAttention semantics (packed in_proj, out_proj, biases, no mask, no dropout).
class CrossAttentionImpl : public torch::nn::Module {
 public:
  CrossAttentionImpl(int64_t width, int64_t heads);
  torch::Tensor forward(const torch::Tensor& q, const torch::Tensor& kv);  // [B, Lq, W], [B, Lk, W]
  torch::Tensor in_proj_weight, in_proj_bias;
  torch::nn::Linear out_proj{nullptr};

 private:
  int64_t heads_;
};
TORCH_MODULE(CrossAttention);

// Vision MoE router (5.2): a learned query over [waypoint token; front tokens].
class CameraRouterImpl : public torch::nn::Module {
 public:
  explicit CameraRouterImpl(const ModelConfig& c);
  // front [B, n_img, W] (projected, divided by sqrt(W)), nav [B, 2] -> logits [B, 5].
  torch::Tensor forward(const torch::Tensor& front, const torch::Tensor& nav);
  torch::nn::Sequential waypoint_projector{nullptr};
  torch::Tensor router_query;
  CrossAttention cross_attn{nullptr};
  torch::nn::LayerNorm ln{nullptr};
  torch::nn::Sequential mlp{nullptr};
};
TORCH_MODULE(CameraRouter);

// SigLIP pieces.
class SiglipAttentionImpl : public torch::nn::Module {
 public:
  SiglipAttentionImpl(int64_t width, int64_t heads);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear q_proj{nullptr}, k_proj{nullptr}, v_proj{nullptr}, out_proj{nullptr};

 private:
  int64_t heads_;
};
TORCH_MODULE(SiglipAttention);

class SiglipMlpImpl : public torch::nn::Module {
 public:
  SiglipMlpImpl(int64_t width, int64_t hidden);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(SiglipMlp);

class SiglipLayerImpl : public torch::nn::Module {
 public:
  explicit SiglipLayerImpl(const VisionConfig& v);
  torch::Tensor forward(torch::Tensor x);
  SiglipAttention self_attn{nullptr};
  torch::nn::LayerNorm layer_norm1{nullptr}, layer_norm2{nullptr};
  SiglipMlp mlp{nullptr};
};
TORCH_MODULE(SiglipLayer);

class SiglipEmbeddingsImpl : public torch::nn::Module {
 public:
  explicit SiglipEmbeddingsImpl(const ModelConfig& c);
  torch::Tensor forward(const torch::Tensor& images);  // [N, 3, S, S] -> [N, n_img, V]
  torch::nn::Conv2d patch_embedding{nullptr};
  torch::nn::Embedding position_embedding{nullptr};
};
TORCH_MODULE(SiglipEmbeddings);

// "vision_tower": vision_model.{embeddings, encoder.layers, post_layernorm}.
class VisionTowerImpl : public torch::nn::Module {
 public:
  explicit VisionTowerImpl(const ModelConfig& c);
  torch::Tensor forward(const torch::Tensor& images);  // [N, 3, S, S] -> [N, n_img, V]
  SiglipEmbeddings embeddings{nullptr};
  std::vector<SiglipLayer> layers;
  torch::nn::LayerNorm post_layernorm{nullptr};
};
TORCH_MODULE(VisionTower);

class ProjectorImpl : public torch::nn::Module {
 public:
  ProjectorImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x) { return linear(x); }
  torch::nn::Linear linear{nullptr};
};
TORCH_MODULE(Projector);

// linear_3(silu(linear_2(cat[time_emb, linear_1(a)]))).
class ActionEncoderImpl : public torch::nn::Module {
 public:
  ActionEncoderImpl(int64_t action_dim, int64_t width);
  torch::Tensor forward(const torch::Tensor& a, const torch::Tensor& time_emb);  // [B,H,d], [B,A]
  torch::nn::Linear linear_1{nullptr}, linear_2{nullptr}, linear_3{nullptr};
};
TORCH_MODULE(ActionEncoder);

// [B, dim]: cat(sin(t f), cos(t f)), f_i = exp(-i ln(10000) / (half - 1)).
torch::Tensor sinusoidal_embedding(const torch::Tensor& t, int64_t dim);

// cos and sin [N, head_dim] for 1-based positions (HF Gemma convention).
struct Rope {
  torch::Tensor cos, sin;
};
Rope rope_tables(int64_t first_position, int64_t n, int64_t head_dim, double theta);

// Forward identity; the gradient is multiplied by `scale`.
torch::Tensor scale_gradient(const torch::Tensor& x, double scale);

// One mixture's tokens in a joint attention.
struct AttnStream {
  torch::Tensor x;  // [B, N, width], the layer input (before input_layernorm)
  DecoderLayerImpl* layer;
  const Rope* rope;
  bool query;  // compute its queries and output (else only its keys and values)
};
struct AttnResult {
  std::vector<torch::Tensor> out;   // per stream: o_proj(attention output) [B, N, width], undefined if !query
  std::vector<torch::Tensor> k, v;  // per stream [B, kv_heads, N, head_dim] (k after RoPE)
};
// Keys: past_k / past_v (may be undefined) then every stream's, in order; queries: the
// query streams' tokens, in order. mask_rows [N_query, N_keys] is additive.
AttnResult joint_attention(const std::vector<AttnStream>& streams, const torch::Tensor& past_k,
                           const torch::Tensor& past_v, const torch::Tensor& mask_rows, const ModelConfig& c);

}  // namespace dmoe::model::detail
