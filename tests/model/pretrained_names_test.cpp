// The pretrained name map on real tensor names of every layout
// (training-reference.md §2 "Prefix changes", §3).
#include "dmoe/model/pretrained.h"

#include <gtest/gtest.h>

namespace dmoe::model {
namespace {

using Kind = PretrainedName::Kind;

void expect_mapped(const std::string& from, const std::string& to) {
  const PretrainedName p = classify_pretrained_name(from);
  EXPECT_EQ(p.kind, Kind::kMapped) << from;
  EXPECT_EQ(p.canonical, to) << from;
  EXPECT_EQ(map_pretrained_name(from), to) << from;
}

void expect_kind(const std::string& name, Kind kind) {
  EXPECT_EQ(classify_pretrained_name(name).kind, kind) << name;
  EXPECT_EQ(map_pretrained_name(name), std::nullopt) << name;
}

const std::string kVlm = "joint_model.mixtures.vlm.layers.";
const std::string kAction = "joint_model.mixtures.action.";

TEST(ModelPretrainedNames, HuggingFaceV4HubLayout) {
  for (const char* same : {"vision_tower.vision_model.embeddings.patch_embedding.weight",
                           "vision_tower.vision_model.embeddings.patch_embedding.bias",
                           "vision_tower.vision_model.embeddings.position_embedding.weight",
                           "vision_tower.vision_model.encoder.layers.26.self_attn.out_proj.bias",
                           "vision_tower.vision_model.encoder.layers.0.self_attn.q_proj.weight",
                           "vision_tower.vision_model.encoder.layers.13.layer_norm2.weight",
                           "vision_tower.vision_model.encoder.layers.0.mlp.fc2.weight",
                           "vision_tower.vision_model.post_layernorm.bias",
                           "multi_modal_projector.linear.weight", "multi_modal_projector.linear.bias"})
    expect_mapped(same, same);
  expect_mapped("language_model.model.layers.17.self_attn.q_proj.weight",
                kVlm + "17.self_attn.q_proj.weight");
  expect_mapped("language_model.model.layers.0.self_attn.k_proj.weight", kVlm + "0.self_attn.k_proj.weight");
  expect_mapped("language_model.model.layers.5.mlp.down_proj.weight", kVlm + "5.mlp.down_proj.weight");
  expect_mapped("language_model.model.layers.3.post_attention_layernorm.weight",
                kVlm + "3.post_attention_layernorm.weight");
  expect_mapped("language_model.model.layers.10.input_layernorm.weight", kVlm + "10.input_layernorm.weight");
  expect_kind("language_model.model.embed_tokens.weight", Kind::kIgnored);
  expect_kind("language_model.model.norm.weight", Kind::kIgnored);
  expect_kind("language_model.lm_head.weight", Kind::kIgnored);
  expect_kind("vision_tower.vision_model.embeddings.position_ids", Kind::kIgnored);
}

TEST(ModelPretrainedNames, NewerTransformersLayouts) {
  // >= 4.52.1: model.{vision_tower, multi_modal_projector, language_model} + lm_head.
  expect_mapped("model.vision_tower.vision_model.embeddings.position_embedding.weight",
                "vision_tower.vision_model.embeddings.position_embedding.weight");
  expect_mapped("model.multi_modal_projector.linear.bias", "multi_modal_projector.linear.bias");
  expect_mapped("model.language_model.layers.0.mlp.gate_proj.weight", kVlm + "0.mlp.gate_proj.weight");
  expect_kind("model.language_model.embed_tokens.weight", Kind::kIgnored);
  expect_kind("model.language_model.norm.weight", Kind::kIgnored);
  expect_kind("lm_head.weight", Kind::kIgnored);
  // >= 5.6.0: no vision_model wrapper.
  expect_mapped("model.vision_tower.encoder.layers.5.layer_norm1.bias",
                "vision_tower.vision_model.encoder.layers.5.layer_norm1.bias");
  expect_mapped("model.vision_tower.embeddings.patch_embedding.bias",
                "vision_tower.vision_model.embeddings.patch_embedding.bias");
  expect_mapped("model.vision_tower.post_layernorm.weight",
                "vision_tower.vision_model.post_layernorm.weight");
}

TEST(ModelPretrainedNames, Pi0OpenpiAndLerobot) {
  for (const std::string top : {"", "model."}) {  // openpi, lerobot >= PR #1910
    const std::string pg = top + "paligemma_with_expert.paligemma.model.";
    const std::string ex = top + "paligemma_with_expert.gemma_expert.";
    expect_mapped(pg + "vision_tower.vision_model.encoder.layers.0.self_attn.k_proj.weight",
                  "vision_tower.vision_model.encoder.layers.0.self_attn.k_proj.weight");
    expect_mapped(pg + "multi_modal_projector.linear.weight", "multi_modal_projector.linear.weight");
    expect_mapped(pg + "language_model.layers.9.mlp.up_proj.weight", kVlm + "9.mlp.up_proj.weight");
    expect_kind(pg + "language_model.embed_tokens.weight", Kind::kIgnored);
    expect_kind(pg + "language_model.norm.weight", Kind::kIgnored);
    expect_kind(top + "paligemma_with_expert.paligemma.lm_head.weight", Kind::kIgnored);
    expect_mapped(ex + "model.layers.13.self_attn.o_proj.weight",
                  kAction + "layers.13.self_attn.o_proj.weight");
    expect_mapped(ex + "model.layers.0.mlp.down_proj.weight", kAction + "layers.0.mlp.down_proj.weight");
    expect_mapped(ex + "model.layers.17.post_attention_layernorm.weight",
                  kAction + "layers.17.post_attention_layernorm.weight");
    expect_mapped(ex + "model.norm.weight", kAction + "norm.weight");
    expect_kind(ex + "lm_head.weight", Kind::kIgnored);
    for (const char* p : {"state_proj.weight", "state_proj.bias", "action_in_proj.weight",
                          "action_in_proj.bias", "action_time_mlp_in.weight", "action_time_mlp_out.bias",
                          "action_out_proj.weight", "time_mlp_in.weight", "time_mlp_out.bias"})
      expect_kind(top + p, Kind::kIgnored);
  }
  // Older lerobot (transformers 4.48 module tree).
  const std::string old = "model.paligemma_with_expert.paligemma.";
  expect_mapped(old + "language_model.model.layers.2.self_attn.v_proj.weight",
                kVlm + "2.self_attn.v_proj.weight");
  expect_mapped(old + "vision_tower.vision_model.post_layernorm.bias",
                "vision_tower.vision_model.post_layernorm.bias");
  expect_mapped(old + "multi_modal_projector.linear.bias", "multi_modal_projector.linear.bias");
  expect_kind(old + "language_model.lm_head.weight", Kind::kIgnored);
  expect_kind(old + "language_model.model.embed_tokens.weight", Kind::kIgnored);
}

TEST(ModelPretrainedNames, UnknownNames) {
  for (const char* name : {
           "",
           "foo.bar",
           "prompt_embeddings",
           "model.",
           "language_model.model.layers.x.self_attn.q_proj.weight",
           "language_model.model.layers.01.mlp.up_proj.weight",    // not a canonical index
           "language_model.model.layers.0.self_attn.q_proj.bias",  // Gemma has no biases
           "language_model.model.layers.0.",
           "language_model.model.layers.0.mlp.fc1.weight",
           "vision_tower.vision_model.head.probe",
           "vision_tower.vision_model.encoder.layers.0.mlp.gate_proj.weight",
           "multi_modal_projector.linear.scale",
           "paligemma_with_expert.other.x",
           "paligemma_with_expert.gemma_expert.model.layers.0.input_layernorm.dense.weight",  // pi0.5 adaRMS
           "joint_model.mixtures.vlm.layers.0.self_attn.q_proj.weight",
       })
    expect_kind(name, Kind::kUnknown);
}

}  // namespace
}  // namespace dmoe::model
