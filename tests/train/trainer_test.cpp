// `dmoe train` end to end on the synthetic shard fixture (tiny preset, a few
// steps each): exact resume after a kill, the two stages' chaining and modes,
// accumulation, freezing, a falling loss, data-parallel ranks over uneven
// shards, and the refusals of bad input.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>
#include <map>

#include "../shards/shard_fixture.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/model/safetensors.h"
#include "dmoe/model/weights.h"
#include "dmoe/train/metrics.h"

namespace dmoe::train {
namespace {
namespace fs = std::filesystem;

const fs::path& shards() {
  static test::TempDir dir;
  static const fs::path out = dir / "shards";
  static bool once = [&] {
    const auto r = test::build_synth(out, "--resize 64x36");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return true;
  }();
  (void)once;
  return out;
}

std::string recipe(const std::string& name) {
  return std::string(DMOE_SOURCE_DIR) + "/train/configs/" + name;
}

// Small, fast, deterministic settings on top of the shipped recipe.
const std::string kCommon =
    " --set log.every=1 --set checkpoint.every=2 --set data.micro_batch=2 --set data.global_batch=4 --set "
    "data.workers=1 --set validation.every=2"
    " --set validation.batches=1 --set model.camera_router.dropout=0 --no-progress --compact";
const std::string kFast = kCommon + " --set stages.stage1.steps=4 --set stages.stage2.steps=3";

test::CommandResult train(const std::string& args, const std::string& env = "") {
  return test::run_dmoe_env("env -u OMP_WAIT_POLICY " + env, "train " + args);
}

std::vector<Json> train_records(const fs::path& run) {
  std::vector<Json> out;
  for (const Json& j : read_metrics(run / "metrics.jsonl"))
    if (j["kind"] == "train") out.push_back(j);
  return out;
}

std::map<std::string, torch::Tensor> weights(const fs::path& file) {
  std::map<std::string, torch::Tensor> m;
  for (auto& [k, v] : model::read_tensors(file)) m[k] = v;
  return m;
}

std::string meta(const fs::path& file, const std::string& key) {
  const model::SafetensorsFile f = model::SafetensorsFile::open(file);
  for (const auto& [k, v] : f.metadata())
    if (k == key) return v;
  return "";
}

TEST(Trainer, ResumeAfterAKillGivesTheLossesOfAnUninterruptedRun) {
  test::TempDir dir;
  const std::string base = recipe("drivemoe.yaml") + " --shards '" + shards().string() + "'" + kFast;
  const auto a = train(base + " --out '" + (dir / "a").string() + "'");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  // killed (_Exit(137), as abrupt as kill -9) right after the checkpoints of steps 2 and 6,
  // the second inside stage 2, then resumed each time
  const std::string b = base + " --out '" + (dir / "b").string() + "'";
  EXPECT_EQ(train(b, "DMOE_TRAIN_EXIT_AFTER_STEP=2").exit_code, 137);
  EXPECT_EQ(train(b + " --resume", "DMOE_TRAIN_EXIT_AFTER_STEP=6").exit_code, 137);
  const auto r = train(b + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ra = train_records(dir / "a"), rb = train_records(dir / "b");
  ASSERT_EQ(ra.size(), 7u);
  ASSERT_EQ(rb.size(), ra.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i]["step"], rb[i]["step"]);
    for (const char* k : {"loss", "fm", "cam", "act", "grad_norm"})
      EXPECT_NEAR(ra[i][k].get<double>(), rb[i][k].get<double>(), 1e-6) << k << " at step " << ra[i]["step"];
  }
  const auto wa = weights(dir / "a" / "stages" / "stage2" / "model.safetensors");
  const auto wb = weights(dir / "b" / "stages" / "stage2" / "model.safetensors");
  for (const auto& [k, v] : wa) EXPECT_TRUE(torch::allclose(v, wb.at(k), 0, 1e-6)) << k;
  EXPECT_TRUE(fs::is_regular_file(dir / "b" / "report.html"));
}

TEST(Trainer, StageTwoStartsFromStageOneAndIsRouterDriven) {
  test::TempDir dir;
  const fs::path run = dir / "run";
  const auto r = train(recipe("drivemoe.yaml") + " --shards '" + shards().string() + "' --out '" +
                       run.string() + "'" + kFast);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path s1 = run / "stages" / "stage1" / "model.safetensors";
  const fs::path s2 = run / "stages" / "stage2" / "model.safetensors";
  EXPECT_EQ(meta(s1, "view_mode"), "ground_truth");
  EXPECT_EQ(meta(s1, "teacher_force_skill"), "true");
  EXPECT_EQ(meta(s2, "view_mode"), "gumbel");
  EXPECT_EQ(meta(s2, "teacher_force_skill"), "false");
  const Json summary = Json::parse(r.out);
  EXPECT_EQ(summary["stages"][1]["final"]["stage"], "stage2");
  EXPECT_EQ(summary["omp_wait_policy"], "PASSIVE");  // dmoe-train re-executes itself with it
  // validation: FDE (the last waypoint) bounds neither way but is a distance; the fixture's
  // horizon 10 ends at 0.9 s, so neither L2@1s (index 10) nor L2@2s exists
  const Json& val = summary["stages"][1]["validation"];
  ASSERT_TRUE(val.is_object()) << summary.dump();
  for (const char* k : {"fm", "ade", "fde", "cam_acc", "skill_acc"}) EXPECT_TRUE(val[k].is_number()) << k;
  EXPECT_GE(val["fde"].get<double>(), 0.0);
  for (const char* k : {"l2_1s", "l2_1s_avg", "l2_2s", "l2_2s_avg"}) EXPECT_TRUE(val[k].is_null()) << k;
  const Json cfg = Json::parse(read_file(run / "config.json"));
  EXPECT_EQ(cfg["recipe"]["stages"][1]["init"], "stage:stage1");
  EXPECT_DOUBLE_EQ(cfg["recipe"]["stages"][1]["lr"]["vlm"].get<double>() * 10,
                   cfg["recipe"]["stages"][0]["lr"]["vlm"].get<double>());
  // A stage-2 recipe pointed at stage-2 weights is refused; at stage-1 weights it runs.
  const std::string two = recipe("drivemoe.yaml") + " --shards '" + shards().string() + "'" + kFast +
                          " --set stages.stage1.steps=1 --set stages.stage2.init=";
  const auto bad = train(two + "'" + s2.string() + "' --out '" + (dir / "bad").string() + "'");
  EXPECT_EQ(bad.exit_code, 78) << bad.err;
  EXPECT_NE(bad.err.find("view_mode"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find(s2.string()), std::string::npos) << bad.err;
  const auto good = train(two + "'" + s1.string() + "' --out '" + (dir / "good").string() + "'");
  EXPECT_EQ(good.exit_code, 0) << good.err;
  // Weights of another preset are refused by their config hash.
  const auto other =
      train(two + "'" + s1.string() + "' --set model.action.mlp=48 --out '" + (dir / "other").string() + "'");
  EXPECT_EQ(other.exit_code, 78) << other.err;
  EXPECT_NE(other.err.find("model_config_hash"), std::string::npos) << other.err;
}

TEST(Trainer, AccumulatingFourMicroBatchesEqualsOneBatchOfFour) {
  test::TempDir dir;
  const std::string base = recipe("drivepi0.yaml") + " --shards '" + shards().string() + "'" + kCommon +
                           " --set stages.main.steps=2 --set data.prefetch=false";
  const auto a = train(base + " --set data.micro_batch=1 --out '" + (dir / "a").string() + "'");
  const auto b = train(base + " --set data.micro_batch=4 --out '" + (dir / "b").string() + "'");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto wa = weights(dir / "a" / "stages" / "main" / "model.safetensors");
  const auto wb = weights(dir / "b" / "stages" / "main" / "model.safetensors");
  ASSERT_EQ(wa.size(), wb.size());
  double changed = 0;
  for (const auto& [k, v] : wa) {
    EXPECT_TRUE(torch::allclose(v, wb.at(k), 1e-4, 1e-5))
        << k << ": " << (v - wb.at(k)).abs().max().item<double>();
    changed += v.numel();
  }
  EXPECT_GT(changed, 0);
}

TEST(Trainer, AFrozenGroupDoesNotChange) {
  test::TempDir dir;
  const fs::path run = dir / "run";
  const auto r =
      train(recipe("drivemoe.yaml") + " --shards '" + shards().string() + "' --out '" + run.string() + "'" +
            kFast + " --set 'stages.stage2.freeze=[vision_tower.*, multi_modal_projector.*]'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto w1 = weights(run / "stages" / "stage1" / "model.safetensors");
  const auto w2 = weights(run / "stages" / "stage2" / "model.safetensors");
  int frozen = 0, moved = 0;
  for (const auto& [k, v] : w1) {
    const bool is_frozen = k.rfind("vision_tower.", 0) == 0 || k.rfind("multi_modal_projector.", 0) == 0;
    if (is_frozen) {
      EXPECT_TRUE(torch::equal(v, w2.at(k))) << k;
      ++frozen;
    } else if (!torch::equal(v, w2.at(k))) {
      ++moved;
    }
  }
  EXPECT_GT(frozen, 10);
  EXPECT_GT(moved, 10);
}

TEST(Trainer, TheTinyModelsLossFalls) {
  test::TempDir dir;
  const auto r = train(recipe("drivepi0.yaml") + " --shards '" + shards().string() + "' --out '" +
                       (dir / "run").string() +
                       "' --set stages.main.steps=150 --set log.every=25 --set data.micro_batch=8"
                       " --set data.global_batch=8 --set validation.every=0 --set checkpoint.every=0"
                       " --set data.augment=false --no-progress --compact");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto recs = train_records(dir / "run");
  ASSERT_EQ(recs.size(), 6u);
  const double first = recs.front()["fm"].get<double>(), last = recs.back()["fm"].get<double>();
  EXPECT_LT(last, 0.6 * first) << "FM loss " << first << " -> " << last;
}

TEST(Trainer, TwoRanksOverUnevenShardsFinishTogether) {
  test::TempDir dir;
  const fs::path run = dir / "run";
  const auto r = test::run_command(
      "DMOE_TRAIN='" + (fs::path(DMOE_BINARY).parent_path() / "dmoe-train").string() + "' timeout 120 '" +
      DMOE_SOURCE_DIR + "/scripts/train_ddp.sh' 2 " + recipe("drivemoe.yaml") + " --shards '" +
      shards().string() + "' --out '" + run.string() + "'" + kFast);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const Json summary = Json::parse(r.out);
  EXPECT_EQ(summary["world_size"], 2);
  EXPECT_EQ(train_records(run).size(), 7u);
  EXPECT_TRUE(fs::is_regular_file(run / "stages" / "stage2" / "model.safetensors"));
}

TEST(Trainer, BadInputIsRefusedNamingTheFileAndField) {
  test::TempDir dir;
  const std::string base = recipe("drivemoe.yaml") + " --shards '" + shards().string() + "'" + kFast;
  struct Bad {
    std::string args;
    int code;
    std::string field;
  };
  fs::create_directories(dir / "foreign");
  { std::ofstream(dir / "foreign" / "thesis.tex") << "mine"; }
  for (const Bad& b : std::vector<Bad>{
           {" --set model.horizon=20 --out '" + (dir / "h").string() + "'", 65, "horizon"},
           {" --set skill_scheme=nosuch --out '" + (dir / "s").string() + "'", 65, "schemes"},
           {" --set data.micro_btach=2 --out '" + (dir / "k").string() + "'", 78, "data.micro_btach"},
           {" --set stages.stage1.lr.vlm=nan --out '" + (dir / "n").string() + "'", 78, "lr.vlm"},
           {" --out '" + (dir / "foreign").string() + "'", 73, "not a dmoe training run"},
           {" --out '" + (dir / "none").string() + "' --resume", 66, "config.json"},
       }) {
    const auto r = train(base + b.args);
    EXPECT_EQ(r.exit_code, b.code) << b.args << "\n" << r.err;
    EXPECT_NE(r.err.find(b.field), std::string::npos) << b.args << "\n" << r.err;
  }
  EXPECT_TRUE(fs::is_regular_file(dir / "foreign" / "thesis.tex"));
  // a finished run: rerun refused, resume with another config refused
  const std::string run = " --out '" + (dir / "run").string() + "'";
  ASSERT_EQ(train(base + " --set stages.stage1.steps=1 --set stages.stage2.steps=1" + run).exit_code, 0);
  const auto again = train(base + " --set stages.stage1.steps=1 --set stages.stage2.steps=1" + run);
  EXPECT_EQ(again.exit_code, 73) << again.err;
  const auto other =
      train(base + " --set stages.stage1.steps=2 --set stages.stage2.steps=1" + run + " --resume");
  EXPECT_EQ(other.exit_code, 78) << other.err;
  EXPECT_NE(other.err.find("recipe_hash"), std::string::npos) << other.err;
}

}  // namespace
}  // namespace dmoe::train
