// `dmoe eval-open-loop` end to end: the tiny DriveMoE recipe trained for a few steps on the
// synthetic shard fixture (as tests/train), evaluated open loop; the figures agree with the
// trainer's own validation record for the same checkpoint, the JSON is deterministic, a
// tampered config hash is refused, and the Planner plans one frame.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "../shards/shard_fixture.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/eval_model/planner.h"
#include "dmoe/loader/loader.h"
#include "dmoe/train/checkpoint.h"
#include "dmoe/train/metrics.h"

namespace dmoe::eval_model {
namespace {
namespace fs = std::filesystem;

struct Trained {
  test::TempDir dir;
  fs::path shards, run;
};

// Built once per binary: shards (64x36 images) and a 4 + 3 step two-stage run whose
// validation covers the val split's first micro-batch of 2.
const Trained& trained() {
  static Trained t;
  static bool once = [&] {
    t.shards = t.dir / "shards";
    t.run = t.dir / "run";
    const auto b = test::build_synth(t.shards, "--resize 64x36");
    EXPECT_EQ(b.exit_code, 0) << b.err;
    const auto r = test::run_dmoe_env(
        "env -u OMP_WAIT_POLICY",
        "train '" + std::string(DMOE_SOURCE_DIR) + "/train/configs/drivemoe.yaml' --shards '" +
            t.shards.string() + "' --out '" + t.run.string() +
            "' --set log.every=1 --set checkpoint.every=2 --set data.micro_batch=2 --set data.global_batch=4"
            " --set data.workers=1 --set validation.every=2 --set validation.batches=1"
            " --set model.camera_router.dropout=0 --set stages.stage1.steps=4 --set stages.stage2.steps=3"
            " --no-progress --compact");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return true;
  }();
  (void)once;
  return t;
}

test::CommandResult eval(const std::string& args) {
  return test::run_dmoe_env("env -u OMP_WAIT_POLICY", "eval-open-loop " + args);
}

Json last_val(const fs::path& run) {
  Json v;
  for (const Json& j : train::read_metrics(run / "metrics.jsonl"))
    if (j["kind"] == "val") v = j;
  return v;
}

TEST(OpenLoop, AgreesWithTheTrainersValidationOfTheSameCheckpoint) {
  const Trained& t = trained();
  const Json val = last_val(t.run);
  ASSERT_TRUE(val.is_object());
  const fs::path ckpt = *train::latest_checkpoint(t.run);
  test::TempDir out;
  // the run's micro-batch (2) and seed are the defaults; the trainer validated one batch
  const auto r = eval("'" + ckpt.string() + "' --shards '" + t.shards.string() + "' --out '" +
                      out.path().string() + "' --limit 2 --pictures 1 --compact");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("horizon 10"), std::string::npos) << r.err;   // H != 20 warns
  EXPECT_NE(r.err.find("| ADE / FDE"), std::string::npos) << r.err;  // the table on stderr
  const Json summary = Json::parse(r.out);
  const Json rep = Json::parse(read_file(out.path() / "open_loop.json"));
  EXPECT_EQ(rep["samples"], 2);
  EXPECT_EQ(rep["checkpoint"]["step"], val["step"]);
  EXPECT_EQ(rep["checkpoint"]["stage"], "stage2");
  const Json& tr = rep["trajectory"];
  EXPECT_EQ(tr["units"], "m");
  EXPECT_NEAR(tr["ade"].get<double>(), val["ade"].get<double>(), 1e-5);
  EXPECT_NEAR(tr["fde"].get<double>(), val["fde"].get<double>(), 1e-5);
  EXPECT_NEAR(tr["fm"].get<double>(), val["fm"].get<double>(), 1e-5);
  EXPECT_NEAR(rep["routers"]["camera"]["accuracy"].get<double>(), val["cam_acc"].get<double>(), 1e-12);
  EXPECT_NEAR(summary["ade"].get<double>(), val["ade"].get<double>(), 1e-5);
  // H = 10 reaches neither 1 s nor 2 s
  for (const char* d : {"uniad", "vad"})
    for (const char* s : {"1s", "2s", "3s"}) EXPECT_TRUE(tr["l2"][d][s].is_null()) << d << s;
  EXPECT_EQ(tr["per_step_l2"].size(), 10u);
  EXPECT_EQ(tr["acc_thres"].size(), 5u);
  for (const auto& [k, v] : tr["acc_thres"].items())
    EXPECT_TRUE(v.get<double>() >= 0 && v.get<double>() <= 1) << k;
  // the per-step L2's mean is the ADE
  double s = 0;
  for (const auto& v : tr["per_step_l2"]) s += v.get<double>();
  EXPECT_NEAR(s / 10, tr["ade"].get<double>(), 1e-9);
  const Json& col = rep["collision"];
  EXPECT_EQ(col["per_step"].size(), 10u);
  EXPECT_GE(col["rate"].get<double>(), 0.0);
  EXPECT_LE(col["rate"].get<double>(), 1.0);
  const Json& cam = rep["routers"]["camera"];
  EXPECT_EQ(cam["confusion"].size(), 5u);
  std::int64_t cells = 0;
  for (const auto& row : cam["confusion"])
    for (const auto& c : row) cells += c.get<std::int64_t>();
  EXPECT_EQ(cells, 2);
  EXPECT_EQ(rep["routers"]["skill"]["classes"].size(), 7u);
  EXPECT_EQ(rep["routers"]["expert_load"]["experts"], 7);
  double load = 0;
  for (const auto& v : rep["routers"]["expert_load"]["overall"]) load += v.get<double>();
  EXPECT_NEAR(load, 2.0, 1e-9);                         // top-2 of 7: two experts per sample
  EXPECT_EQ(rep["breakdowns"]["scenario"].size(), 1u);  // the val split is one ParkingExit clip
  EXPECT_TRUE(rep["breakdowns"]["scenario"].contains("ParkingExit"));
  for (const char* k : {"mean", "p50", "p95"})
    EXPECT_GT(rep["timing"]["latency_ms"][k].get<double>(), 0.0) << k;
  EXPECT_GT(rep["timing"]["peak_rss_mib"].get<double>(), 0.0);
  EXPECT_GT(rep["model"]["parameters"].get<std::int64_t>(), 0);
  EXPECT_EQ(rep["pictures"].size(), 2u);  // one seeded, the worst other one
  const std::string html = read_file(out.path() / "report.html");
  EXPECT_NE(html.find("src=\"data:image/png;base64,"), std::string::npos);
  EXPECT_NE(html.find("skill router"), std::string::npos);
}

TEST(OpenLoop, RunFolderIsDeterministicApartFromTiming) {
  const Trained& t = trained();
  test::TempDir a, b;
  const std::string base =
      "'" + t.run.string() + "' --shards '" + t.shards.string() + "' --pictures 2 --batch 3 --out ";
  const auto ra = eval(base + "'" + a.path().string() + "'");
  const auto rb = eval(base + "'" + b.path().string() + "' --threads 1");
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  Json ja = Json::parse(read_file(a.path() / "open_loop.json")),
       jb = Json::parse(read_file(b.path() / "open_loop.json"));
  EXPECT_EQ(ja["samples"], 8);  // the whole val split (18 frames - horizon 10)
  ja.erase("timing");
  jb.erase("timing");
  // fewer torch threads may round differently in the last bits; the structure and picks match
  EXPECT_EQ(ja["pictures"], jb["pictures"]);
  EXPECT_NEAR(ja["trajectory"]["ade"].get<double>(), jb["trajectory"]["ade"].get<double>(), 1e-5);
  test::TempDir c;
  const auto rc = eval(base + "'" + c.path().string() + "'");
  ASSERT_EQ(rc.exit_code, 0) << rc.err;
  Json jc = Json::parse(read_file(c.path() / "open_loop.json"));
  jc.erase("timing");
  EXPECT_EQ(dump_json(ja), dump_json(jc));
  // the RUN folder resolves to a checkpoint of the run (the best by validation loss)
  EXPECT_EQ(fs::path(ja["checkpoint"]["path"].get<std::string>()).parent_path().filename(), "checkpoints");
}

TEST(OpenLoop, RefusesAConfigWhoseHashDisagreesAndBadOptions) {
  const Trained& t = trained();
  test::TempDir copy;
  const fs::path run = copy / "run";
  fs::create_directories(run / "checkpoints");
  const fs::path ckpt = *train::latest_checkpoint(t.run);
  fs::copy(ckpt, run / "checkpoints" / ckpt.filename(), fs::copy_options::recursive);
  Json cfg = Json::parse(read_file(t.run / "config.json"));
  cfg["model"]["action"]["mlp"] = 48;  // another model than the saved hash says
  write_file_atomic(run / "config.json", dump_json(cfg));
  const auto r = eval("'" + run.string() + "' --shards '" + t.shards.string() + "' --out '" +
                      (copy / "o").string() + "'");
  EXPECT_EQ(r.exit_code, 65) << r.err;
  EXPECT_NE(r.err.find("model_config_hash"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("config.json"), std::string::npos) << r.err;
  const auto usage = eval("'" + t.run.string() + "' --shards '" + t.shards.string() + "' --out '" +
                          (copy / "u").string() + "' --pictures 1000");
  EXPECT_EQ(usage.exit_code, 64) << usage.err;
  const auto missing = eval("'" + (copy / "nothing").string() + "' --shards '" + t.shards.string() +
                            "' --out '" + (copy / "m").string() + "'");
  EXPECT_FALSE(fs::exists(copy / "m"));
  // --out a file
  write_file_atomic(copy / "file", "x");
  const auto file = eval("'" + t.run.string() + "' --shards '" + t.shards.string() + "' --out '" +
                         (copy / "file").string() + "'");
  EXPECT_EQ(file.exit_code, 73) << file.err;
  EXPECT_EQ(missing.exit_code, 66) << missing.err;
}

TEST(OpenLoop, PlannerPlansOneFrameInMetres) {
  const Trained& t = trained();
  torch::set_num_threads(1);
  auto lo = shards::Loader::for_split(t.shards, "val");
  lo.batch_size = 1;
  lo.stream.width = lo.stream.height = 32;  // the tiny preset's image size
  lo.stream.workers = 1;
  shards::Loader loader(lo);
  const auto b = loader.next();
  ASSERT_TRUE(b.has_value());
  PlannerOptions po;
  po.seed = 7;
  Planner p(t.run, po);
  const Plan a = p.plan(b->images[0], b->state[0], b->nav[0]);
  ASSERT_EQ(a.waypoints.size(), 10u);
  EXPECT_GE(a.view, 0);
  EXPECT_LT(a.view, 5);
  ASSERT_EQ(a.skill_probs.size(), 7u);
  double sum = 0;
  for (double v : a.skill_probs) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_EQ(a.experts.size(), 2u);
  for (const auto& w : a.waypoints) EXPECT_TRUE(std::isfinite(w[0]) && std::isfinite(w[1]));
  // the same seed plans the same; a batch of one with its leading dimension too
  Planner q(t.run, po);
  const Plan c = q.plan(b->images, b->state, b->nav);
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) {
    EXPECT_DOUBLE_EQ(a.waypoints[i][0], c.waypoints[i][0]);
    EXPECT_DOUBLE_EQ(a.waypoints[i][1], c.waypoints[i][1]);
  }
  EXPECT_THROW(p.plan(torch::cat({b->images, b->images}), b->state, b->nav), std::exception);
}

}  // namespace
}  // namespace dmoe::eval_model
