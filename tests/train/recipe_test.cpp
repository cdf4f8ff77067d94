#include "dmoe/train/recipe.h"

#include <gtest/gtest.h>

#include <fstream>

#include "dmoe/core/error.h"
#include "test_support.h"

namespace {

using dmoe::train::load_recipe;

void write(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

constexpr const char* kRecipe = R"(version: 1
name: two-stage
preset: tiny
model: {action_moe: {routing: trajectory}}
data: {micro_batch: 2, global_batch: 4}
stages:
  - {name: stage1, steps: 10, view_mode: ground_truth, lr: {vlm: 5.0e-5, action: 5.0e-5}, warmup: 2, cycle: 20}
  - {name: stage2, init: "stage:stage1", steps: 5, view_mode: gumbel, teacher_force_skill: false,
     lambda_cam: 5, lambda_act: 5, lr: {vlm: 5.0e-6, action: 5.0e-6}, warmup: 1, cycle: 10, freeze: ["vision_tower.*"]}
presets:
  small: ["data.micro_batch=4", "stages.stage1.steps=100", "model.action.width=64"]
)";

struct RecipeFiles {
  dmoe::test::TempDir dir;
  std::filesystem::path recipe = dir / "r.yaml";
  RecipeFiles(const std::string& text = kRecipe) {
    write(recipe, text);
    write(dir / "model" / "tiny.yaml", "version: 1\n");
    write(dir / "model" / "small.yaml", "version: 1\n");
  }
};

TEST(Recipe, LoadsStagesPresetOverlaysAndSets) {
  RecipeFiles f;
  const auto r = load_recipe(f.recipe);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[1].init, "stage:stage1");
  EXPECT_EQ(r.stages[1].view_mode, "gumbel");
  EXPECT_FALSE(r.stages[1].teacher_force_skill);
  EXPECT_DOUBLE_EQ(r.stages[1].vlm_lr, 5e-6);
  EXPECT_EQ(r.model_config, f.dir / "model" / "tiny.yaml");
  EXPECT_EQ(r.model_overrides, std::vector<std::string>{"action_moe.routing=trajectory"});

  const auto s = load_recipe(f.recipe, {"preset=small", "stages.stage2.lr.vlm=1e-7", "model.vlm.depth=2"});
  EXPECT_EQ(s.preset, "small");
  EXPECT_EQ(s.data.micro_batch, 4);
  EXPECT_EQ(s.stages[0].steps, 100);
  EXPECT_DOUBLE_EQ(s.stages[1].vlm_lr, 1e-7);
  EXPECT_EQ(s.model_overrides,
            (std::vector<std::string>{"action_moe.routing=trajectory", "action.width=64", "vlm.depth=2"}));
  EXPECT_NE(dmoe::train::recipe_hash(r), dmoe::train::recipe_hash(s));
  EXPECT_EQ(dmoe::train::recipe_hash(r), dmoe::train::recipe_hash(load_recipe(f.recipe)));
}

void expect_config_error(const RecipeFiles& f, const std::vector<std::string>& sets, const std::string& key) {
  try {
    load_recipe(f.recipe, sets);
    ADD_FAILURE() << "accepted; expected an error naming " << key;
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kConfig) << e.what();
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

TEST(Recipe, RefusesBadKeysAndValuesNamingThem) {
  RecipeFiles f;
  expect_config_error(f, {"data.micro_btach=3"}, "data.micro_btach");
  expect_config_error(f, {"stages.stage1.view_mode=random"}, "view_mode");
  expect_config_error(f, {"stages.stage1.lr.vlm=nan"}, "lr.vlm");
  expect_config_error(f, {"data.global_batch=3"}, "data.global_batch");
  expect_config_error(f, {"stages.stage2.init=stage:stage9"}, "init");
  expect_config_error(f, {"stages.stage1.warmup=20"}, "warmup");
  expect_config_error(f, {"preset=paper"}, "preset");
  expect_config_error(f, {"stages.stage3.steps=1"}, "stage3");
  RecipeFiles dup(
      std::string(kRecipe).replace(std::string(kRecipe).find("name: stage2"), 12, "name: stage1"));
  expect_config_error(dup, {}, "name");
}

TEST(Recipe, GlobMatchesFreezePatterns) {
  using dmoe::train::glob_match;
  EXPECT_TRUE(glob_match("vision_tower.*", "vision_tower.vision_model.post_layernorm.weight"));
  EXPECT_TRUE(glob_match("*.layers.?.mlp.*", "joint_model.mixtures.vlm.layers.3.mlp.up_proj.weight"));
  EXPECT_FALSE(glob_match("*.layers.?.mlp.*", "joint_model.mixtures.vlm.layers.13.mlp.up_proj.weight"));
  EXPECT_FALSE(glob_match("vision_tower.*", "multi_modal_projector.linear.weight"));
  EXPECT_TRUE(glob_match("*", ""));
}

}  // namespace

namespace {

TEST(Recipe, AnAblationIsItsBaseRecipePlusAssignments) {
  RecipeFiles f;
  write(f.dir / "ablations" / "token.yaml",
        "version: 1\nbase: ../r.yaml\nname: token\nset: [\"model.action_moe.routing=token\", "
        "\"stages.stage2.steps=7\"]\n");
  const auto r = load_recipe(f.dir / "ablations" / "token.yaml");
  EXPECT_EQ(r.name, "token");
  EXPECT_EQ(r.stages[1].steps, 7);
  EXPECT_EQ(r.model_config, f.dir / "model" / "tiny.yaml");
  EXPECT_EQ(r.model_overrides, std::vector<std::string>{"action_moe.routing=token"});
  write(f.dir / "ablations" / "bad.yaml", "version: 1\nbase: ../r.yaml\nstages: []\n");
  try {
    load_recipe(f.dir / "ablations" / "bad.yaml");
    ADD_FAILURE() << "a key beside base/set was accepted";
  } catch (const dmoe::Error& e) {
    EXPECT_NE(std::string(e.what()).find("stages"), std::string::npos) << e.what();
  }
}

}  // namespace
