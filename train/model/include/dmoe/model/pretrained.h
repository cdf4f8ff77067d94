// Tensor names of pretrained checkpoints -> the model spec's parameter names
// (training-reference.md §2 "Prefix changes", §3 "tensor names" and "Name
// mapping a loader needs"). Torch-free; weights.h load_pretrained uses it.
//
//   PaliGemma, any transformers layout ([model.] and [vision_model.] optional):
//     [model.]vision_tower.[vision_model.]X      -> vision_tower.vision_model.X
//     [model.]multi_modal_projector.X            -> multi_modal_projector.X
//     language_model.model.layers.N.X,
//     model.language_model.layers.N.X            -> joint_model.mixtures.vlm.layers.N.X
//     ...embed_tokens.weight, ...norm.weight,
//     language_model.lm_head.*, lm_head.*        -> ignored (learned prompt embeddings
//                                                   replace the vocabulary; no VLM final norm)
//   pi0 (openpi; lerobot adds "model."), VLM part: [model.]paligemma_with_expert.paligemma.
//     followed by any PaliGemma name above (old and new lerobot layouts);
//   pi0 action expert: [model.]paligemma_with_expert.gemma_expert.
//     model.layers.N.X                           -> joint_model.mixtures.action.layers.N.X
//     model.norm.weight                          -> joint_model.mixtures.action.norm.weight
//     lm_head.*, model.embed_tokens.*            -> ignored
//   pi0's state_proj, action_in_proj, action_time_mlp_{in,out}, action_out_proj,
//   time_mlp_{in,out} (pi0.5)                    -> ignored (other shapes and time
//                                                   features; upstream DriveMoE does not
//                                                   transfer them either)
// X must be a known leaf: the SigLIP ones under embeddings. / encoder.layers.N. /
// post_layernorm., the projector's linear.{weight,bias}, Gemma's
// self_attn.{q,k,v,o}_proj.weight, mlp.{gate,up,down}_proj.weight,
// {input,post_attention}_layernorm.weight. Anything else is unknown.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace dmoe::model {

struct PretrainedName {
  enum class Kind {
    kMapped,   // `canonical` is the model's parameter name
    kIgnored,  // known, deliberately not loaded
    kUnknown,  // not a name of a known layout
  };
  Kind kind = Kind::kUnknown;
  std::string canonical;
};

PretrainedName classify_pretrained_name(std::string_view name);
// The model's name for a pretrained tensor; nullopt when ignored or unknown.
std::optional<std::string> map_pretrained_name(std::string_view name);

}  // namespace dmoe::model
