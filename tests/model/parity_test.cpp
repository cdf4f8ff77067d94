// Parity with PyTorch: the same tiny model written independently in Python
// (tests/model/py/drivemoe_ref.py, Debian's python3-torch 1.13 = the same
// library build), loaded with the C++ model's weights, gives the same losses,
// gradients and samples on the same batch and noise (issue 16's acceptance:
// 1e-5). One case per model variant: the routing modes, view modes, padding,
// teacher forcing and the Drive-pi0 baseline.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>
#include <map>

#include "dmoe/model/drivemoe.h"
#include "dmoe/model/losses.h"
#include "dmoe/model/weights.h"
#include "model_fixtures.h"
#include "test_support.h"

namespace dmoe::model {
namespace {

struct Case {
  std::string name;
  std::vector<std::string> overrides;
  ViewMode mode;
  bool teacher_force;
  bool focal = true;
};

// |a - b| <= 1e-5 * max(1, max |b|): absolute 1e-5 for values of order one.
void expect_close(const torch::Tensor& a, const torch::Tensor& b, const std::string& what) {
  ASSERT_EQ(a.sizes(), b.sizes()) << what;
  const double scale = std::max(1.0, b.abs().max().item<double>());
  const double diff = (a.to(torch::kFloat64) - b.to(torch::kFloat64)).abs().max().item<double>();
  EXPECT_LE(diff, 1e-5 * scale) << what << ": max |C++ - Python| = " << diff << " (scale " << scale << ")";
}

void run_case(const Case& c) {
  torch::manual_seed(0);
  std::vector<std::string> ov = c.overrides;
  ov.push_back("camera_router.dropout=0");  // dropout draws differ between the two; the rest is exact
  ModelConfig cfg = test::tiny(ov);
  DriveMoE net(cfg);
  net->reset_parameters(3);
  net->train();
  auto batch = test::make_batch(cfg, 4, 17, c.mode == ViewMode::kGumbel);
  batch.in.skill_id[2] = -1;  // one row without a skill label
  const torch::Tensor sample_x0 =
      torch::randn({4, cfg.horizon, cfg.action_dim}, at::detail::createCPUGenerator(23));
  LossOptions lo;
  lo.view_mode = c.mode;
  lo.teacher_force_skill = c.teacher_force;
  lo.lambda_cam = 10;
  lo.lambda_act = 5;
  lo.focal = c.focal;
  lo.camera_alpha = alpha_from_counts({35105, 8865, 161717, 13671, 5990});
  lo.skill_alpha =
      alpha_from_counts(std::vector<int64_t>(static_cast<std::size_t>(cfg.action_moe.skill_experts), 10));
  LossOutput out = net->loss(batch.in, batch.traj, batch.noise, lo);
  out.total.backward();

  dmoe::test::TempDir dir;
  NamedTensors weights;
  for (const auto& p : net->named_parameters()) weights.emplace_back(p.key(), p.value().detach());
  write_tensors(dir / "weights.safetensors", weights);
  NamedTensors b{{"images", batch.in.images},
                 {"state", batch.in.state},
                 {"nav", batch.in.nav},
                 {"camera_id", batch.in.camera_id},
                 {"skill_id", batch.in.skill_id},
                 {"traj", batch.traj},
                 {"x0", batch.noise.x0},
                 {"t", batch.noise.t},
                 {"camera_alpha", lo.camera_alpha},
                 {"skill_alpha", lo.skill_alpha},
                 {"sample_x0", sample_x0}};
  if (batch.noise.gumbel.defined()) b.emplace_back("gumbel", batch.noise.gumbel);
  write_tensors(dir / "batch.safetensors", b, WriteOptions{std::nullopt, {}});
  { std::ofstream(dir / "config.json") << dump_json(to_json(cfg)); }
  {
    Json o = {{"view_mode", to_string(c.mode)},
              {"teacher_force_skill", c.teacher_force},
              {"lambda_cam", lo.lambda_cam},
              {"lambda_act", lo.lambda_act},
              {"focal", c.focal},
              {"gamma", lo.gamma},
              {"train", true}};
    std::ofstream(dir / "options.json") << dump_json(o);
  }
  const auto r = dmoe::test::run_command(
      std::string(DMOE_PYTHON) + " '" + DMOE_SOURCE_DIR + "/tests/model/py/parity.py' '" +
      (dir / "config.json").string() + "' '" + (dir / "weights.safetensors").string() + "' '" +
      (dir / "batch.safetensors").string() + "' '" + (dir / "options.json").string() + "' '" +
      (dir / "out.safetensors").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::map<std::string, torch::Tensor> py;
  for (auto& [k, v] : read_tensors(dir / "out.safetensors")) py[k] = v;

  expect_close(out.total.detach(), py.at("loss.total"), c.name + " loss.total");
  expect_close(out.fm.detach(), py.at("loss.fm"), c.name + " loss.fm");
  expect_close(out.cam.detach(), py.at("loss.cam"), c.name + " loss.cam");
  expect_close(out.act.detach(), py.at("loss.act"), c.name + " loss.act");
  int compared = 0;
  for (const auto& p : net->named_parameters()) {
    const torch::Tensor g = p.value().grad();
    const auto it = py.find("grad." + p.key());
    const bool cpp_has = g.defined() && g.abs().sum().item<double>() > 0;
    const bool py_has = it != py.end() && it->second.abs().sum().item<double>() > 0;
    EXPECT_EQ(cpp_has, py_has) << c.name << ": " << p.key() << " has a gradient on one side only";
    if (cpp_has && py_has) {
      expect_close(g, it->second, c.name + " grad " + p.key());
      ++compared;
    }
  }
  EXPECT_GT(compared, 20) << c.name;
  net->eval();
  const SampleOutput s = net->sample(batch.in, sample_x0);
  expect_close(s.traj, py.at("sample.traj"), c.name + " sample.traj (C++ KV cache vs Python full forward)");
}

TEST(ParityWithPyTorch, DriveMoETrajectoryRoutingTeacherForced) {
  run_case({"trajectory/gt", {}, ViewMode::kGroundTruth, true});
}
TEST(ParityWithPyTorch, DriveMoERouterDrivenGumbelViewAndTopK) {
  run_case({"trajectory/gumbel", {}, ViewMode::kGumbel, false});
}
TEST(ParityWithPyTorch, TokenLevelRoutingPaddedSequenceCrossEntropy) {
  run_case({"token/argmax", {"action_moe.routing=token", "pad_to=60"}, ViewMode::kArgmax, false, false});
}
TEST(ParityWithPyTorch, DrivePi0Baseline) {
  run_case({"drivepi0", {"extra_views=none", "action_moe.routing=none"}, ViewMode::kGroundTruth, false});
}
TEST(ParityWithPyTorch, AllViewsUntiedProprio) {
  run_case({"all-views",
            {"extra_views=all", "tie_action_proprio=false", "action_moe.top_k=3"},
            ViewMode::kGroundTruth,
            true});
}

}  // namespace
}  // namespace dmoe::model
