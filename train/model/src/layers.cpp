// Building blocks of DriveMoE (drivemoe-implementation.md 5.1-5.3).
#include "layers.h"

#include <cmath>
#include <string>

namespace dmoe::model::detail {
namespace {

namespace nn = torch::nn;

nn::Linear linear(int64_t in, int64_t out, bool bias) {
  return nn::Linear(nn::LinearOptions(in, out).bias(bias));
}

torch::Tensor gelu_tanh(const torch::Tensor& x) { return torch::gelu(x, "tanh"); }

// [B, N, h * d] -> [B, h, N, d].
torch::Tensor split_heads(const torch::Tensor& x, int64_t heads) {
  return x.view({x.size(0), x.size(1), heads, x.size(2) / heads}).transpose(1, 2);
}
// [B, h, N, d] -> [B, N, h * d].
torch::Tensor merge_heads(const torch::Tensor& x) {
  return x.transpose(1, 2).reshape({x.size(0), x.size(2), x.size(1) * x.size(3)});
}

torch::Tensor rotate_half(const torch::Tensor& x) {
  const int64_t h = x.size(-1) / 2;
  return torch::cat({-x.narrow(-1, h, h), x.narrow(-1, 0, h)}, -1);
}

torch::Tensor apply_rope(const torch::Tensor& x, const Rope& r) { return x * r.cos + rotate_half(x) * r.sin; }

}  // namespace

RmsNormImpl::RmsNormImpl(int64_t dim, double eps) : eps_(eps) {
  weight = register_parameter("weight", torch::zeros({dim}));
}

torch::Tensor RmsNormImpl::forward(const torch::Tensor& x) const {
  const torch::Tensor xf = x.to(torch::kFloat32);
  const torch::Tensor n = xf * torch::rsqrt(xf.pow(2).mean(-1, true) + eps_);
  return (n * (1 + weight.to(torch::kFloat32))).to(x.scalar_type());
}

GemmaMlpImpl::GemmaMlpImpl(int64_t width, int64_t hidden) {
  gate_proj = register_module("gate_proj", linear(width, hidden, false));
  up_proj = register_module("up_proj", linear(width, hidden, false));
  down_proj = register_module("down_proj", linear(hidden, width, false));
}

torch::Tensor GemmaMlpImpl::forward(const torch::Tensor& x) {
  return down_proj(gelu_tanh(gate_proj(x)) * up_proj(x));
}

MoeMlpImpl::MoeMlpImpl(int64_t width, int64_t hidden, int64_t n_shared, int64_t n_skill) {
  auto s = register_module("shared_experts", std::make_shared<nn::Module>());
  for (int64_t j = 0; j < n_shared; ++j)
    shared.push_back(s->register_module(std::to_string(j), GemmaMlp(width, hidden)));
  auto k = register_module("skill_experts", std::make_shared<nn::Module>());
  for (int64_t j = 0; j < n_skill; ++j)
    skill.push_back(k->register_module(std::to_string(j), GemmaMlp(width, hidden)));
}

torch::Tensor MoeMlpImpl::forward(const torch::Tensor& x, const torch::Tensor& weights,
                                  const torch::Tensor& mask) {
  torch::Tensor y = torch::zeros_like(x);
  for (auto& e : shared) y = y + e->forward(x);
  for (std::size_t k = 0; k < skill.size(); ++k) {
    const torch::Tensor rows = mask.select(1, static_cast<int64_t>(k)).nonzero().squeeze(1);
    if (rows.numel() == 0) continue;
    const torch::Tensor w = weights.select(1, static_cast<int64_t>(k)).index_select(0, rows).unsqueeze(1);
    y = y.index_add(0, rows, skill[k]->forward(x.index_select(0, rows)) * w.to(x.scalar_type()));
  }
  return y;
}

GemmaAttentionImpl::GemmaAttentionImpl(int64_t width, int64_t heads, int64_t kv_heads, int64_t head_dim) {
  q_proj = register_module("q_proj", linear(width, heads * head_dim, false));
  k_proj = register_module("k_proj", linear(width, kv_heads * head_dim, false));
  v_proj = register_module("v_proj", linear(width, kv_heads * head_dim, false));
  o_proj = register_module("o_proj", linear(heads * head_dim, width, false));
}

DecoderLayerImpl::DecoderLayerImpl(const ModelConfig& c, int64_t width, int64_t hidden, bool is_moe) {
  self_attn =
      register_module("self_attn", GemmaAttention(width, c.vlm.heads, c.vlm.kv_heads, c.vlm.head_dim));
  if (is_moe) {
    moe = register_module("mlp",
                          MoeMlp(width, hidden, c.action_moe.shared_experts, c.action_moe.skill_experts));
  } else {
    mlp = register_module("mlp", GemmaMlp(width, hidden));
  }
  input_layernorm = register_module("input_layernorm", RmsNorm(width, c.vlm.rms_eps));
  post_attention_layernorm = register_module("post_attention_layernorm", RmsNorm(width, c.vlm.rms_eps));
}

void LayerStackImpl::add(int64_t i, DecoderLayer layer) {
  layers[static_cast<std::size_t>(i)] = register_module(std::to_string(i), std::move(layer));
}

MixtureImpl::MixtureImpl(const ModelConfig& c, int64_t width, bool final_norm) {
  layers = register_module("layers", LayerStack(c.vlm.depth));
  if (final_norm) norm = register_module("norm", RmsNorm(width, c.vlm.rms_eps));
}

SkillRouterImpl::SkillRouterImpl(int64_t width, int64_t experts) {
  router_linear = register_module("router_linear", linear(width, experts, false));
  temperature = register_parameter("temperature", torch::ones({1}));
}

torch::Tensor SkillRouterImpl::forward(const torch::Tensor& x) {
  return router_linear(x) / temperature.abs();
}

CrossAttentionImpl::CrossAttentionImpl(int64_t width, int64_t heads) : heads_(heads) {
  in_proj_weight = register_parameter("in_proj_weight", torch::empty({3 * width, width}));
  in_proj_bias = register_parameter("in_proj_bias", torch::zeros({3 * width}));
  out_proj = register_module("out_proj", linear(width, width, true));
}

torch::Tensor CrossAttentionImpl::forward(const torch::Tensor& q, const torch::Tensor& kv) {
  const int64_t w = q.size(-1);
  const auto wq = in_proj_weight.narrow(0, 0, w), wk = in_proj_weight.narrow(0, w, w),
             wv = in_proj_weight.narrow(0, 2 * w, w);
  const auto bq = in_proj_bias.narrow(0, 0, w), bk = in_proj_bias.narrow(0, w, w),
             bv = in_proj_bias.narrow(0, 2 * w, w);
  const torch::Tensor qh = split_heads(torch::nn::functional::linear(q, wq, bq), heads_);
  const torch::Tensor kh = split_heads(torch::nn::functional::linear(kv, wk, bk), heads_);
  const torch::Tensor vh = split_heads(torch::nn::functional::linear(kv, wv, bv), heads_);
  const double scale = 1.0 / std::sqrt(static_cast<double>(w / heads_));
  const torch::Tensor p = torch::softmax(torch::matmul(qh, kh.transpose(-2, -1)) * scale, -1);
  return out_proj(merge_heads(torch::matmul(p, vh)));
}

CameraRouterImpl::CameraRouterImpl(const ModelConfig& c) {
  const int64_t W = c.vlm.width, wh = c.camera_router.waypoint_hidden, ch = c.camera_router.hidden;
  waypoint_projector = register_module(
      "waypoint_projector", nn::Sequential(linear(kNavDim, wh, true), nn::ReLU(), linear(wh, W, true)));
  router_query = register_parameter("router_query", torch::randn({1, 1, W}));
  cross_attn = register_module("cross_attn", CrossAttention(W, c.camera_router.heads));
  ln = register_module("ln", nn::LayerNorm(nn::LayerNormOptions({W}).eps(1e-5)));
  mlp = register_module("mlp",
                        nn::Sequential(linear(W, ch, true), nn::ReLU(), nn::Dropout(c.camera_router.dropout),
                                       linear(ch, kNumCandidates, true)));
}

torch::Tensor CameraRouterImpl::forward(const torch::Tensor& front, const torch::Tensor& nav) {
  const int64_t B = front.size(0);
  const torch::Tensor wp = waypoint_projector->forward(nav.to(front.scalar_type())).unsqueeze(1);
  const torch::Tensor kv = torch::cat({wp, front}, 1);
  const torch::Tensor q = router_query.expand({B, 1, router_query.size(2)});
  const torch::Tensor o = cross_attn(q, kv).squeeze(1);
  return mlp->forward(ln(o));
}

SiglipAttentionImpl::SiglipAttentionImpl(int64_t width, int64_t heads) : heads_(heads) {
  q_proj = register_module("q_proj", linear(width, width, true));
  k_proj = register_module("k_proj", linear(width, width, true));
  v_proj = register_module("v_proj", linear(width, width, true));
  out_proj = register_module("out_proj", linear(width, width, true));
}

torch::Tensor SiglipAttentionImpl::forward(const torch::Tensor& x) {
  const int64_t w = x.size(-1);
  const torch::Tensor y =
      torch::nn::functional::linear(x, torch::cat({q_proj->weight, k_proj->weight, v_proj->weight}),
                                    torch::cat({q_proj->bias, k_proj->bias, v_proj->bias}));
  const torch::Tensor q = split_heads(y.narrow(-1, 0, w), heads_),
                      k = split_heads(y.narrow(-1, w, w), heads_),
                      v = split_heads(y.narrow(-1, 2 * w, w), heads_);
  const double scale = 1.0 / std::sqrt(static_cast<double>(w / heads_));
  const torch::Tensor p = torch::softmax(torch::matmul(q * scale, k.transpose(-2, -1)), -1);
  return out_proj(merge_heads(torch::matmul(p, v)));
}

SiglipMlpImpl::SiglipMlpImpl(int64_t width, int64_t hidden) {
  fc1 = register_module("fc1", linear(width, hidden, true));
  fc2 = register_module("fc2", linear(hidden, width, true));
}

torch::Tensor SiglipMlpImpl::forward(const torch::Tensor& x) { return fc2(gelu_tanh(fc1(x))); }

SiglipLayerImpl::SiglipLayerImpl(const VisionConfig& v) {
  self_attn = register_module("self_attn", SiglipAttention(v.width, v.heads));
  layer_norm1 = register_module("layer_norm1", nn::LayerNorm(nn::LayerNormOptions({v.width}).eps(v.ln_eps)));
  mlp = register_module("mlp", SiglipMlp(v.width, v.mlp));
  layer_norm2 = register_module("layer_norm2", nn::LayerNorm(nn::LayerNormOptions({v.width}).eps(v.ln_eps)));
}

torch::Tensor SiglipLayerImpl::forward(torch::Tensor x) {
  x = x + self_attn(layer_norm1(x));
  return x + mlp(layer_norm2(x));
}

SiglipEmbeddingsImpl::SiglipEmbeddingsImpl(const ModelConfig& c) {
  const int64_t V = c.vision.width;
  patch_embedding = register_module(
      "patch_embedding", nn::Conv2d(nn::Conv2dOptions(3, V, c.patch_size).stride(c.patch_size).bias(true)));
  position_embedding = register_module("position_embedding", nn::Embedding(c.tokens_per_image(), V));
}

torch::Tensor SiglipEmbeddingsImpl::forward(const torch::Tensor& images) {
  const torch::Tensor p = patch_embedding(images);  // [N, V, g, g]
  return p.flatten(2).transpose(1, 2) + position_embedding->weight;
}

VisionTowerImpl::VisionTowerImpl(const ModelConfig& c) {
  auto vision_model = register_module("vision_model", std::make_shared<nn::Module>());
  embeddings = vision_model->register_module("embeddings", SiglipEmbeddings(c));
  auto encoder = vision_model->register_module("encoder", std::make_shared<nn::Module>());
  auto list = encoder->register_module("layers", std::make_shared<nn::Module>());
  for (int i = 0; i < c.vision.depth; ++i)
    layers.push_back(list->register_module(std::to_string(i), SiglipLayer(c.vision)));
  post_layernorm = vision_model->register_module(
      "post_layernorm", nn::LayerNorm(nn::LayerNormOptions({c.vision.width}).eps(c.vision.ln_eps)));
}

torch::Tensor VisionTowerImpl::forward(const torch::Tensor& images) {
  torch::Tensor x = embeddings(images);
  for (auto& l : layers) x = l(x);
  return post_layernorm(x);
}

ProjectorImpl::ProjectorImpl(int64_t in, int64_t out) {
  linear = register_module("linear", detail::linear(in, out, true));
}

ActionEncoderImpl::ActionEncoderImpl(int64_t action_dim, int64_t width) {
  linear_1 = register_module("linear_1", linear(action_dim, width, true));
  linear_2 = register_module("linear_2", linear(2 * width, width, true));
  linear_3 = register_module("linear_3", linear(width, width, true));
}

torch::Tensor ActionEncoderImpl::forward(const torch::Tensor& a, const torch::Tensor& time_emb) {
  const torch::Tensor ae = linear_1(a);
  const torch::Tensor te = time_emb.unsqueeze(1).expand({ae.size(0), ae.size(1), time_emb.size(1)});
  return linear_3(torch::silu(linear_2(torch::cat({te, ae}, -1))));
}

torch::Tensor sinusoidal_embedding(const torch::Tensor& t, int64_t dim) {
  const int64_t half = dim / 2;
  const torch::Tensor f =
      torch::exp(torch::arange(half, torch::kFloat32) * (-std::log(10000.0) / static_cast<double>(half - 1)));
  const torch::Tensor a = t.to(torch::kFloat32).unsqueeze(1) * f.unsqueeze(0);
  return torch::cat({torch::sin(a), torch::cos(a)}, -1);
}

Rope rope_tables(int64_t first_position, int64_t n, int64_t head_dim, double theta) {
  const torch::Tensor j = torch::arange(head_dim / 2, torch::kFloat32);
  const torch::Tensor inv_freq = torch::pow(theta, -2.0 * j / static_cast<double>(head_dim));
  const torch::Tensor pos = torch::arange(first_position, first_position + n, torch::kFloat32);
  const torch::Tensor angle = pos.unsqueeze(1) * inv_freq.unsqueeze(0);
  const torch::Tensor emb = torch::cat({angle, angle}, -1);
  return {torch::cos(emb), torch::sin(emb)};
}

torch::Tensor scale_gradient(const torch::Tensor& x, double scale) {
  const torch::Tensor d = x.detach();
  return d + (x - d) * scale;
}

AttnResult joint_attention(const std::vector<AttnStream>& streams, const torch::Tensor& past_k,
                           const torch::Tensor& past_v, const torch::Tensor& mask_rows,
                           const ModelConfig& c) {
  const int64_t heads = c.vlm.heads, kv = c.vlm.kv_heads, hd = c.vlm.head_dim;
  AttnResult r;
  std::vector<torch::Tensor> qs, ks, vs;
  if (past_k.defined()) {
    ks.push_back(past_k);
    vs.push_back(past_v);
  }
  for (const AttnStream& s : streams) {
    GemmaAttentionImpl& a = *s.layer->self_attn;
    const torch::Tensor xn = s.layer->input_layernorm(s.x);
    // One matmul for q (query streams), k and v: the weights' rows concatenated.
    const int64_t nq = s.query ? heads * hd : 0, nkv = kv * hd;
    const torch::Tensor w = s.query ? torch::cat({a.q_proj->weight, a.k_proj->weight, a.v_proj->weight})
                                    : torch::cat({a.k_proj->weight, a.v_proj->weight});
    const torch::Tensor y = torch::nn::functional::linear(xn, w);
    r.k.push_back(apply_rope(split_heads(y.narrow(-1, nq, nkv), kv), *s.rope));
    r.v.push_back(split_heads(y.narrow(-1, nq + nkv, nkv), kv));
    ks.push_back(r.k.back());
    vs.push_back(r.v.back());
    if (s.query) qs.push_back(apply_rope(split_heads(y.narrow(-1, 0, nq), heads), *s.rope));
  }
  r.out.resize(streams.size());
  if (qs.empty()) return r;
  // Grouped-query attention without repeating K/V: the g = heads / kv query heads of one
  // K/V head are rows of one matmul ([B, kv, g * Nq, hd], heads are grouped consecutively
  // as in repeat_interleave). The 1/sqrt(hd) scale (and 1/softcap) is applied to q, the
  // smaller tensor, tanh runs in place (matmul does not save its output) and cap * tanh(.) + mask
  // is one add.
  const int64_t B = qs.front().size(0), g = heads / kv;
  const torch::Tensor k = torch::cat(ks, 2), v = torch::cat(vs, 2);
  const int64_t nk = k.size(2);
  const double cap = c.attn_softcap;
  const double qscale = (1.0 / std::sqrt(static_cast<double>(hd))) / (cap > 0 ? cap : 1.0);
  const torch::Tensor q = torch::cat(qs, 2) * qscale;  // [B, heads, Nq, hd]
  const int64_t nq = q.size(2);
  torch::Tensor raw = torch::matmul(q.reshape({B, kv, g * nq, hd}), k.transpose(-2, -1));
  if (cap > 0) raw.tanh_();
  raw = raw.view({B, heads, nq, nk});
  const torch::Tensor scores = cap > 0 ? torch::add(mask_rows, raw, cap) : torch::add(raw, mask_rows);
  const torch::Tensor p = torch::softmax(scores, -1).to(v.scalar_type());
  const torch::Tensor o = torch::matmul(p.reshape({B, kv, g * nq, nk}), v).view({B, heads, nq, hd});
  int64_t at = 0;
  for (std::size_t i = 0; i < streams.size(); ++i) {
    if (!streams[i].query) continue;
    const int64_t n = streams[i].x.size(1);
    r.out[i] = streams[i].layer->self_attn->o_proj(merge_heads(o.narrow(2, at, n)));
    at += n;
  }
  return r;
}

}  // namespace dmoe::model::detail
