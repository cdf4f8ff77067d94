// A training recipe (train/configs/*.yaml, versioned): the model preset and
// its overrides, the data settings, and the stages run one after another
// (DriveMoE: stage 1 teacher-forced, stage 2 router-driven, initialised from
// stage 1; Drive-pi0: one stage). Facts: drivemoe-implementation.md §5.5.
//
// Loading order: the file; then `presets.<preset>` (a list of "key=value"
// assignments; `preset` from --set wins over the file's); then every --set
// (core/yaml_reader.h set_path: stages are addressed by name, e.g.
// stages.stage2.lr.vlm=1e-6; "model.<key>=v" goes to the model config).
// Then the strict typed read: an unknown key or a bad value is
// Error(kConfig = 78) naming the file and the dotted key.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::train {

struct StageConfig {
  std::string name;
  // "" (the model's own initialisation), "stage:<name>" (the final weights of
  // an earlier stage of this recipe) or a safetensors path (pretrained
  // PaliGemma / a checkpoint's model.safetensors).
  std::string init;
  std::int64_t steps = 100;                // optimizer steps
  std::string view_mode = "ground_truth";  // ground_truth | gumbel | argmax
  bool teacher_force_skill = true;         // GT-skill experts (the paper's stage 1)
  double lambda_cam = 10, lambda_act = 10;
  std::string loss = "focal";  // focal | ce
  double gamma = 2;
  double vlm_lr = 5e-5, action_lr = 5e-5;  // the two AdamW groups (§5.5)
  double weight_decay = 0;
  std::int64_t warmup = 200, cycle = 45000;
  double min_lr = 1e-8;
  double clip = 1.0;                // gradient-norm clip over all trained parameters; 0 = off
  std::vector<std::string> freeze;  // parameter-name globs ('*' any run, '?' one char)
};

struct DataConfig {
  int micro_batch = 8;   // samples per forward/backward on one rank
  int global_batch = 8;  // samples per optimizer step over all ranks (= micro × accumulation × world)
  int workers = 2;       // decode threads per rank
  int shuffle_buffer = 256;
  bool augment = true;   // the DriveMoE augmentation (always on upstream, §4)
  bool prefetch = true;  // decode the next batch while the step runs
  std::string train_split = "train", val_split = "val";
};

struct Recipe {
  std::filesystem::path source;  // the recipe file
  int version = 1;
  std::string name;
  std::string preset = "tiny";               // train/configs/model/<preset>.yaml
  std::filesystem::path model_config;        // resolved preset file
  std::vector<std::string> model_overrides;  // "key=value" for the model config
  std::string skill_scheme = "drivemoe7";
  std::uint64_t seed = 42;
  int threads = 0;  // torch intra-op threads; 0 = all cores
  DataConfig data;
  int log_every = 10;
  int validate_every = 100, validate_batches = 4;  // 0 = no validation
  int checkpoint_every = 200, keep_last = 2;
  std::vector<StageConfig> stages;

  // Error(kConfig, source, field): every value in range, stage names unique,
  // "stage:<name>" init naming an earlier stage, global_batch a multiple of
  // micro_batch. The world size is checked by the trainer.
  void validate() const;
};

Recipe load_recipe(const std::filesystem::path& file, const std::vector<std::string>& sets = {});
// The effective recipe (after presets and --set) as JSON, and its SHA-256.
Json recipe_json(const Recipe& r);
std::string recipe_hash(const Recipe& r);
// The seed of one of a run's random streams: (recipe seed, a, b, c) mixed by
// fmix64 (core/stable_hash.h). The trainer's streams: stage si's data (si, 0, 0),
// noise (si, 0, 1), torch's default generator (si, rank + 1, 2) and the
// validation noise (kValidationStream, 0, 0), which `dmoe eval-open-loop`
// reproduces.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c);
inline constexpr std::uint64_t kValidationStream = 0x7a1;
// Glob match for freeze patterns.
bool glob_match(std::string_view pattern, std::string_view name);

}  // namespace dmoe::train
