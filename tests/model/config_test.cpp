// ModelConfig: presets, the strict reader, validation, overrides, overlays, hashing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dmoe/core/error.h"
#include "dmoe/model/config.h"
#include "test_support.h"

namespace dmoe::model {
namespace {

namespace fs = std::filesystem;

fs::path preset(const std::string& name) {
  return fs::path(DMOE_SOURCE_DIR) / "train/configs/model" / (name + ".yaml");
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

// Expects Error(kConfig) whose file is `file` (when given) and field `field`.
template <class F>
void expect_config_error(F&& f, const std::string& file, const std::string& field) {
  try {
    f();
    FAIL() << "no error for " << field;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig) << e.what();
    if (!file.empty()) {
      EXPECT_EQ(e.file(), file) << e.what();
    }
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(ModelConfig, PresetsLoad) {
  const ModelConfig tiny = load_model_config(preset("tiny"));
  EXPECT_EQ(tiny.image_size, 32);
  EXPECT_EQ(tiny.tokens_per_image(), 16);
  EXPECT_EQ(tiny.vlm_valid_length(), 3 * 16 + 2);
  EXPECT_EQ(tiny.action_moe.routing, SkillRouting::kTrajectory);
  const ModelConfig small = load_model_config(preset("small"));
  EXPECT_EQ(small.vlm.width, 128);
  const ModelConfig paper = load_model_config(preset("paper"));
  EXPECT_EQ(paper.tokens_per_image(), 256);
  EXPECT_EQ(paper.vlm_valid_length(), 772);
  EXPECT_EQ(paper.vlm_length(), 788);
  EXPECT_EQ(paper.first_moe_layer(), 14);
  EXPECT_EQ(paper.source, preset("paper").string());
}

TEST(ModelConfig, PaperParameterCount) {
  // SigLIP So400m (~428M) + Gemma-2B with its embedding-free decoder (~1.98B) + the
  // 1024-wide action expert with 4 MoE layers: about 2.9 billion parameters.
  const int64_t n = count_parameters(load_model_config(preset("paper")));
  EXPECT_GT(n, 2'700'000'000);
  EXPECT_LT(n, 3'300'000'000);
}

TEST(ModelConfig, UnknownKeyRefusedNamingFileAndKey) {
  test::TempDir d;
  write(d / "m.yaml", "version: 1\nvlm: {width: 32, widht: 3}\n");
  expect_config_error([&] { load_model_config(d / "m.yaml"); }, (d / "m.yaml").string(), "vlm.widht");
  write(d / "top.yaml", "version: 1\nhorizn: 3\n");
  expect_config_error([&] { load_model_config(d / "top.yaml"); }, (d / "top.yaml").string(), "horizn");
}

TEST(ModelConfig, BadValuesRefused) {
  test::TempDir d;
  const auto bad = [&](const std::string& body, const std::string& field) {
    write(d / "m.yaml", "version: 1\nbase: " + preset("tiny").string() + "\n" + body);
    expect_config_error([&] { load_model_config(d / "m.yaml"); }, "", field);
  };
  bad("flow: {sigma: .nan}\n", "flow.sigma");
  bad("vlm: {rms_eps: -1.0e-6}\n", "vlm.rms_eps");
  bad("vision: {width: -32}\n", "vision.width");
  bad("patch_size: 7\n", "image_size");                 // 32 % 7
  bad("vision: {heads: 3}\n", "vision.width");          // 32 % 3
  bad("vlm: {kv_heads: 3, heads: 2}\n", "vlm.heads");   // kv_heads must divide heads
  bad("action_moe: {top_k: 8}\n", "action_moe.top_k");  // > skill_experts 7
  bad("action_moe: {top_k: 0}\n", "action_moe.top_k");
  bad("action_moe: {moe_layers: 3}\n", "action_moe.moe_layers");  // == depth
  bad("pad_to: 49\n", "pad_to");                                  // < 50
  bad("extra_views: left\n", "extra_views");
  bad("tie_action_proprio: yes\n", "tie_action_proprio");
}

TEST(ModelConfig, MissingVersionRefused) {
  test::TempDir d;
  write(d / "m.yaml", "horizon: 3\n");
  expect_config_error([&] { load_model_config(d / "m.yaml"); }, (d / "m.yaml").string(), "version");
  write(d / "m.yaml", "version: 2\n");
  expect_config_error([&] { load_model_config(d / "m.yaml"); }, (d / "m.yaml").string(), "version");
}

TEST(ModelConfig, OverridesApplyWithTheSameChecks) {
  const ModelConfig c =
      load_model_config(preset("tiny"), {"action_moe.skill_experts=6", "pad_to=120", "extra_views=all"});
  EXPECT_EQ(c.action_moe.skill_experts, 6);
  EXPECT_EQ(c.pad_to, 120);
  EXPECT_EQ(c.extra_views, ExtraViews::kAll);
  expect_config_error([&] { load_model_config(preset("tiny"), {"action_moe.skil_experts=6"}); },
                      "override 'action_moe.skil_experts=6'", "action_moe.skil_experts");
  expect_config_error([&] { load_model_config(preset("tiny"), {"vlm.width=abc"}); },
                      "override 'vlm.width=abc'", "vlm.width");
  expect_config_error([&] { load_model_config(preset("tiny"), {"horizon"}); }, "override 'horizon'", "horizon");
  expect_config_error([&] { load_model_config(preset("tiny"), {"base=x.yaml"}); }, "override 'base=x.yaml'",
                      "base");
  expect_config_error([&] { load_model_config(preset("tiny"), {"action_moe.top_k=9"}); }, "",
                      "action_moe.top_k");
}

TEST(ModelConfig, AblationOverlaysCompose) {
  const fs::path dir = preset("tiny").parent_path() / "ablations";
  const ModelConfig pi0 = load_model_config(preset("tiny"), {}, {dir / "drive_pi0.yaml"});
  EXPECT_EQ(pi0.extra_views, ExtraViews::kNone);
  EXPECT_EQ(pi0.action_moe.routing, SkillRouting::kNone);
  EXPECT_EQ(pi0.image_size, 32);
  const ModelConfig e =
      load_model_config(preset("small"), {"action_moe.top_k=2"}, {dir / "experts_3_6.yaml"});
  EXPECT_EQ(e.action_moe.skill_experts, 6);
  EXPECT_EQ(e.action_moe.top_k, 2);  // overrides come last
  int n = 0;
  for (const auto& f : fs::directory_iterator(dir)) {
    EXPECT_NO_THROW(load_model_config(preset("paper"), {}, {f.path()})) << f.path();
    ++n;
  }
  EXPECT_EQ(n, 11);
  // An overlay names no base.
  test::TempDir d;
  write(d / "o.yaml", "version: 1\nbase: x.yaml\n");
  expect_config_error([&] { load_model_config(preset("tiny"), {}, {d / "o.yaml"}); }, (d / "o.yaml").string(),
                      "base");
}

TEST(ModelConfig, BaseFileExtends) {
  test::TempDir d;
  write(d / "m.yaml", "version: 1\nbase: " + preset("tiny").string() + "\nhorizon: 20\n");
  const ModelConfig c = load_model_config(d / "m.yaml");
  EXPECT_EQ(c.horizon, 20);
  EXPECT_EQ(c.vlm.width, 32);
}

TEST(ModelConfig, HashIsCanonical) {
  const ModelConfig a = load_model_config(preset("tiny"));
  ModelConfig b = a;
  b.source = "elsewhere";
  EXPECT_EQ(config_hash(a), config_hash(b));
  EXPECT_EQ(config_hash(a).size(), 64u);
  b.horizon = 11;
  EXPECT_NE(config_hash(a), config_hash(b));
  const Json j = to_json(a);
  EXPECT_EQ(j["action_moe"]["routing"], "trajectory");
  EXPECT_EQ(j["extra_views"], "routed");
  EXPECT_EQ(j.begin().key(), "version");
}

}  // namespace
}  // namespace dmoe::model
