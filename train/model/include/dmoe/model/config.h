// ModelConfig: the sizes and switches of DriveMoE / Drive-pi0 (spec: train/README.md,
// "Model"). Loaded from the versioned YAML presets in train/configs/model/ by the strict
// dmoe::yaml::Reader; every error is Error(kConfig) naming the file and the dotted key.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::model {

inline constexpr int kModelConfigVersion = 1;
inline constexpr int kNumImages = 7;      // front, front_prev, FL, FR, B, BL, BR
inline constexpr int kNumCandidates = 5;  // FL, FR, B, BL, BR (image 2 + c)
inline constexpr int kNavDim = 2;

// Which extra (non-front) view enters the VLM sequence.
enum class ExtraViews { kRouted, kNone, kBack, kAll };
// How the action MoE picks its skill experts (kNone: Drive-pi0's dense action expert).
enum class SkillRouting { kNone, kTrajectory, kToken };
// Runtime: how the routed view is chosen (stage 1, stage 2, inference).
enum class ViewMode { kGroundTruth, kGumbel, kArgmax };

const char* to_string(ExtraViews v);
const char* to_string(SkillRouting r);
const char* to_string(ViewMode m);

struct VisionConfig {  // SigLIP
  int width = 1152;
  int depth = 27;
  int heads = 16;
  int mlp = 4304;
  double ln_eps = 1e-6;
};

struct VlmConfig {  // Gemma
  int width = 2048;
  int depth = 18;
  int heads = 8;
  int kv_heads = 1;
  int head_dim = 256;
  int mlp = 16384;
  double rms_eps = 1e-6;
};

struct ActionConfig {  // the action (and proprio) expert; depth and head layout are the VLM's
  int width = 1024;
  int mlp = 4096;
};

struct CameraRouterConfig {
  int waypoint_hidden = 128;
  int heads = 8;
  int hidden = 1024;
  double dropout = 0.1;
};

struct ActionMoeConfig {
  SkillRouting routing = SkillRouting::kTrajectory;
  int moe_layers = 4;
  int shared_experts = 1;
  int skill_experts = 7;
  int top_k = 3;
  double router_noise = 0.0;
};

struct FlowConfig {
  double sigma = 0.001;
  double beta_alpha = 1.5;
  double beta_beta = 1.0;
  int steps = 10;
  double clip = 1.0;
};

// Defaults are the spec's Config block (the paper sizes).
struct ModelConfig {
  int version = kModelConfigVersion;
  int image_size = 224;
  int patch_size = 14;
  VisionConfig vision;
  VlmConfig vlm;
  ActionConfig action;
  int prompt_tokens = 4;
  int pad_to = 0;
  double rope_theta = 10000.0;
  double attn_softcap = 50.0;
  int proprio_dim = 10;
  int cond_steps = 5;
  int action_dim = 2;
  int horizon = 10;
  bool tie_action_proprio = true;
  ExtraViews extra_views = ExtraViews::kRouted;
  CameraRouterConfig camera_router;
  ActionMoeConfig action_moe;
  FlowConfig flow;
  // Where it was read from (errors name it); not part of the hash.
  std::string source;

  // Throws Error(kConfig, source, field) for the first bad value.
  void validate() const;

  // Derived sizes.
  int64_t tokens_per_image() const;    // (image_size / patch_size)^2
  int64_t images_in_sequence() const;  // 2 (front, front_prev) + the extra views
  int64_t vlm_valid_length() const;    // image tokens + prompt tokens
  int64_t vlm_length() const;          // pad_to, or the valid length without padding
  int64_t moe_layer_count() const;     // 0 with routing none
  int64_t first_moe_layer() const;     // vlm.depth - moe_layer_count()
  bool has_camera_router() const { return extra_views == ExtraViews::kRouted; }
  bool has_view_embeddings() const { return extra_views != ExtraViews::kNone; }
  bool has_moe() const { return action_moe.routing != SkillRouting::kNone; }
};

// Parses `yaml` (a preset; a file with `base: other.yaml` extends that file, relative to
// itself), then applies each of `overlays` in order (files with `version` and any subset of
// the keys, e.g. train/configs/model/ablations/*.yaml; no `base`), then `overrides`
// ("a.b=value", same checks; errors name the override), and validates the result.
ModelConfig load_model_config(const std::filesystem::path& yaml,
                              const std::vector<std::string>& overrides = {},
                              const std::vector<std::filesystem::path>& overlays = {});
// Applies an overlay file onto `c` (validates afterwards).
void apply_overlay(ModelConfig& c, const std::filesystem::path& overlay);
// The same from text (source names it in errors; `base:` is resolved relative to
// base_dir).
ModelConfig parse_model_config(const std::string& text, const std::string& source,
                               const std::vector<std::string>& overrides = {},
                               const std::filesystem::path& base_dir = {});
// Applies "a.b=value" overrides to a config (validates afterwards).
void apply_overrides(ModelConfig& c, const std::vector<std::string>& overrides);

// Canonical JSON (fixed key order, every field; the YAML spelling) for checkpoints.
Json to_json(const ModelConfig& c);
// sha256 hex of the compact canonical JSON.
std::string config_hash(const ModelConfig& c);

// The instantiated model's parameter count, from the formula (no model built).
int64_t count_parameters(const ModelConfig& c);

}  // namespace dmoe::model
