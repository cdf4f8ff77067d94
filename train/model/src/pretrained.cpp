// Pretrained tensor names -> the model spec's names (see pretrained.h for the
// table; sources: training-reference.md §2, §3).
#include "dmoe/model/pretrained.h"

#include <array>

namespace dmoe::model {

namespace {

using Kind = PretrainedName::Kind;

bool eat(std::string_view& s, std::string_view prefix) {
  if (!s.starts_with(prefix)) return false;
  s.remove_prefix(prefix.size());
  return true;
}

// "N." at the front of s (a layer index): consumes it and returns "N".
std::optional<std::string_view> eat_index(std::string_view& s) {
  std::size_t i = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
  if (i == 0 || i >= s.size() || s[i] != '.' || (i > 1 && s[0] == '0')) return std::nullopt;
  const std::string_view n = s.substr(0, i);
  s.remove_prefix(i + 1);
  return n;
}

template <std::size_t N>
bool one_of(std::string_view s, const std::array<std::string_view, N>& set) {
  for (std::string_view x : set)
    if (s == x) return true;
  return false;
}

PretrainedName mapped(std::string canonical) { return {Kind::kMapped, std::move(canonical)}; }
PretrainedName ignored() { return {Kind::kIgnored, {}}; }
PretrainedName unknown() { return {}; }

// Gemma decoder layer leaves (no biases anywhere in Gemma).
constexpr std::array<std::string_view, 9> kGemmaLeaves{
    "self_attn.q_proj.weight", "self_attn.k_proj.weight", "self_attn.v_proj.weight",
    "self_attn.o_proj.weight", "mlp.gate_proj.weight",    "mlp.up_proj.weight",
    "mlp.down_proj.weight",    "input_layernorm.weight",  "post_attention_layernorm.weight"};

// SigLIP encoder layer leaves.
constexpr std::array<std::string_view, 16> kSiglipLayerLeaves{"self_attn.q_proj.weight",
                                                              "self_attn.q_proj.bias",
                                                              "self_attn.k_proj.weight",
                                                              "self_attn.k_proj.bias",
                                                              "self_attn.v_proj.weight",
                                                              "self_attn.v_proj.bias",
                                                              "self_attn.out_proj.weight",
                                                              "self_attn.out_proj.bias",
                                                              "layer_norm1.weight",
                                                              "layer_norm1.bias",
                                                              "layer_norm2.weight",
                                                              "layer_norm2.bias",
                                                              "mlp.fc1.weight",
                                                              "mlp.fc1.bias",
                                                              "mlp.fc2.weight",
                                                              "mlp.fc2.bias"};

constexpr std::array<std::string_view, 5> kSiglipOtherLeaves{
    "embeddings.patch_embedding.weight", "embeddings.patch_embedding.bias",
    "embeddings.position_embedding.weight", "post_layernorm.weight", "post_layernorm.bias"};

// Gemma layers "layers.N.X" under `to` (".layers." is appended).
PretrainedName gemma_layer(std::string_view rest, std::string_view to) {
  if (!eat(rest, "layers.")) return unknown();
  const auto n = eat_index(rest);
  if (!n || !one_of(rest, kGemmaLeaves)) return unknown();
  return mapped(std::string(to) + ".layers." + std::string(*n) + "." + std::string(rest));
}

// A SigLIP name after "vision_tower." and the optional "vision_model.".
PretrainedName siglip(std::string_view rest) {
  const std::string full = "vision_tower.vision_model." + std::string(rest);
  if (one_of(rest, kSiglipOtherLeaves)) return mapped(full);
  if (rest == "embeddings.position_ids") return ignored();  // a non-persistent buffer some files carry
  if (!eat(rest, "encoder.layers.")) return unknown();
  const auto n = eat_index(rest);
  if (!n || !one_of(rest, kSiglipLayerLeaves)) return unknown();
  return mapped(full);
}

// The Gemma language model after "language_model.model." / "model.language_model.".
PretrainedName vlm(std::string_view rest) {
  if (rest == "embed_tokens.weight" || rest == "norm.weight") return ignored();
  return gemma_layer(rest, "joint_model.mixtures.vlm");
}

// Any PaliGemma layout (also the part after pi0's "paligemma.").
PretrainedName paligemma(std::string_view s) {
  std::string_view r = s;
  if (eat(r, "language_model.model.")) return vlm(r);
  r = s;
  if (eat(r, "model.language_model.")) return vlm(r);
  r = s;
  if (eat(r, "language_model.lm_head.") || eat(r, "lm_head.")) return ignored();
  r = s;
  eat(r, "model.");
  if (eat(r, "vision_tower.")) {
    eat(r, "vision_model.");
    return siglip(r);
  }
  if (eat(r, "multi_modal_projector.")) {
    if (r == "linear.weight" || r == "linear.bias") return mapped("multi_modal_projector." + std::string(r));
    return unknown();
  }
  return unknown();
}

// pi0's action expert after "gemma_expert.".
PretrainedName expert(std::string_view r) {
  if (eat(r, "lm_head.")) return ignored();
  if (!eat(r, "model.")) return unknown();
  if (r == "norm.weight") return mapped("joint_model.mixtures.action.norm.weight");
  if (r == "embed_tokens.weight") return ignored();
  return gemma_layer(r, "joint_model.mixtures.action");
}

constexpr std::array<std::string_view, 7> kPi0Projections{
    "state_proj.",      "action_in_proj.", "action_time_mlp_in.", "action_time_mlp_out.",
    "action_out_proj.", "time_mlp_in.",    "time_mlp_out."};

}  // namespace

PretrainedName classify_pretrained_name(std::string_view name) {
  std::string_view r = name;
  eat(r, "model.");  // lerobot
  if (eat(r, "paligemma_with_expert.")) {
    if (eat(r, "paligemma.")) return paligemma(r);
    if (eat(r, "gemma_expert.")) return expert(r);
    return unknown();
  }
  for (std::string_view p : kPi0Projections)
    if (r.starts_with(p)) return ignored();
  return paligemma(name);
}

std::optional<std::string> map_pretrained_name(std::string_view name) {
  PretrainedName p = classify_pretrained_name(name);
  if (p.kind != Kind::kMapped) return std::nullopt;
  return std::move(p.canonical);
}

}  // namespace dmoe::model
