// DriveMoE / Drive-pi0 on the tiny preset: parameter names and counts, the attention mask,
// expert and view routing, the KV cache, and that the model can fit one batch.
#include <gtest/gtest.h>

#include <set>

#include "dmoe/core/error.h"
#include "dmoe/model/drivemoe.h"
#include "dmoe/model/losses.h"
#include "model_fixtures.h"

namespace dmoe::model {
namespace {

using test::grad_abs;
using test::make_batch;
using test::param;
using test::tiny;

class DriveMoETest : public ::testing::Test {
 protected:
  // One thread: at these tiny shapes OpenMP's spinning threads cost more than they give
  // (10x slower with 2 threads on a loaded 2-core machine).
  void SetUp() override { torch::set_num_threads(1); }
};

int64_t numel(torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

const char* const kAblations[] = {"drive_pi0",     "views_none",   "views_all",   "views_back",
                                  "routing_token", "experts_1_5",  "experts_1_6", "experts_3_6",
                                  "experts_5_6",   "experts_1_13", "experts_1_44"};

TEST_F(DriveMoETest, ParameterNamesAreTheSpecs) {
  DriveMoE m(tiny());
  const auto params = m->named_parameters();
  const std::vector<std::pair<std::string, std::vector<int64_t>>> expected = {
      {"vision_tower.vision_model.embeddings.patch_embedding.weight", {32, 3, 8, 8}},
      {"vision_tower.vision_model.embeddings.patch_embedding.bias", {32}},
      {"vision_tower.vision_model.embeddings.position_embedding.weight", {16, 32}},
      {"vision_tower.vision_model.encoder.layers.1.self_attn.q_proj.bias", {32}},
      {"vision_tower.vision_model.encoder.layers.1.self_attn.out_proj.weight", {32, 32}},
      {"vision_tower.vision_model.encoder.layers.0.layer_norm2.bias", {32}},
      {"vision_tower.vision_model.encoder.layers.0.mlp.fc1.weight", {64, 32}},
      {"vision_tower.vision_model.post_layernorm.weight", {32}},
      {"multi_modal_projector.linear.weight", {32, 32}},
      {"prompt_embeddings", {2, 32}},
      {"joint_model.mixtures.vlm.layers.2.self_attn.q_proj.weight", {32, 32}},
      {"joint_model.mixtures.vlm.layers.2.self_attn.k_proj.weight", {16, 32}},
      {"joint_model.mixtures.vlm.layers.2.self_attn.o_proj.weight", {32, 32}},
      {"joint_model.mixtures.vlm.layers.2.mlp.down_proj.weight", {32, 64}},
      {"joint_model.mixtures.vlm.layers.0.input_layernorm.weight", {32}},
      {"joint_model.mixtures.action.layers.0.self_attn.q_proj.weight", {32, 16}},
      {"joint_model.mixtures.action.layers.0.self_attn.v_proj.weight", {16, 16}},
      {"joint_model.mixtures.action.layers.1.mlp.gate_proj.weight", {32, 16}},
      {"joint_model.mixtures.action.layers.2.mlp.shared_experts.0.up_proj.weight", {32, 16}},
      {"joint_model.mixtures.action.layers.2.mlp.skill_experts.6.down_proj.weight", {16, 32}},
      {"joint_model.mixtures.action.layers.2.post_attention_layernorm.weight", {16}},
      {"joint_model.mixtures.action.norm.weight", {16}},
      {"joint_model.mixtures.proprio.layers.2.mlp.gate_proj.weight", {32, 16}},
      {"joint_model.mixtures.proprio.layers.2.self_attn.o_proj.weight", {16, 32}},
      {"joint_model.action_router.router_linear.weight", {7, 16}},
      {"joint_model.action_router.temperature", {1}},
      {"action_encoder.linear_1.weight", {16, 2}},
      {"action_encoder.linear_2.weight", {16, 32}},
      {"action_encoder.linear_3.bias", {16}},
      {"proprio_encoder.weight", {16, 10}},
      {"action_decoder.weight", {2, 16}},
      {"camera_router.waypoint_projector.0.weight", {8, 2}},
      {"camera_router.waypoint_projector.2.weight", {32, 8}},
      {"camera_router.router_query", {1, 1, 32}},
      {"camera_router.cross_attn.in_proj_weight", {96, 32}},
      {"camera_router.cross_attn.in_proj_bias", {96}},
      {"camera_router.cross_attn.out_proj.weight", {32, 32}},
      {"camera_router.ln.weight", {32}},
      {"camera_router.mlp.0.weight", {16, 32}},
      {"camera_router.mlp.3.weight", {5, 16}},
      {"camera_router.mlp.3.bias", {5}},
      {"view_embeddings.weight", {5, 32}},
  };
  for (const auto& [name, shape] : expected) {
    const torch::Tensor* p = params.find(name);
    ASSERT_NE(p, nullptr) << name;
    EXPECT_EQ(p->sizes().vec(), shape) << name;
  }
  // Tied proprio layers are the action layers (not registered twice); Gemma has no biases.
  std::set<const void*> storage;
  for (const auto& kv : params) {
    EXPECT_EQ(kv.key().find("proprio.layers.0"), std::string::npos) << kv.key();
    EXPECT_EQ(kv.key().find("proprio.layers.1"), std::string::npos) << kv.key();
    if (kv.key().find("joint_model") == 0) {
      EXPECT_EQ(kv.key().find("bias"), std::string::npos) << kv.key();
    }
    EXPECT_TRUE(storage.insert(kv.value().data_ptr()).second) << kv.key() << " shares storage";
  }
  // Initialisation: RMSNorm weights 0 (scale 1 + w), temperature 1; deterministic per seed.
  EXPECT_EQ(param(*m, "joint_model.mixtures.action.norm.weight").abs().sum().item<double>(), 0.0);
  EXPECT_EQ(param(*m, "joint_model.action_router.temperature").item<double>(), 1.0);
  DriveMoE m2(tiny());
  m2->reset_parameters(0);
  EXPECT_TRUE(
      torch::equal(param(*m, "camera_router.router_query"), param(*m2, "camera_router.router_query")));
  m2->reset_parameters(1);
  EXPECT_FALSE(torch::equal(param(*m, "prompt_embeddings"), param(*m2, "prompt_embeddings")));
}

TEST_F(DriveMoETest, RoutersAndViewsExistOnlyWhereTheConfigSaysSo) {
  DriveMoE pi0(test::preset("tiny", {}, {"drive_pi0"}));
  for (const auto& kv : pi0->named_parameters()) {
    EXPECT_EQ(kv.key().find("camera_router"), std::string::npos) << kv.key();
    EXPECT_EQ(kv.key().find("view_embeddings"), std::string::npos) << kv.key();
    EXPECT_EQ(kv.key().find("router"), std::string::npos) << kv.key();
    EXPECT_EQ(kv.key().find("experts"), std::string::npos) << kv.key();
    EXPECT_EQ(kv.key().find("proprio.layers"), std::string::npos) << kv.key();  // all tied
  }
  DriveMoE token(test::preset("tiny", {}, {"routing_token"}));
  EXPECT_NO_THROW(param(*token, "joint_model.action_routers.0.router_linear.weight"));
  EXPECT_NO_THROW(param(*token, "joint_model.action_routers.0.temperature"));
  DriveMoE untied(tiny({"tie_action_proprio=false"}));
  EXPECT_NO_THROW(param(*untied, "joint_model.mixtures.proprio.layers.0.self_attn.q_proj.weight"));
}

TEST_F(DriveMoETest, CountParametersEqualsNumel) {
  for (const char* base : {"tiny", "small"}) {
    const ModelConfig c = test::preset(base);
    DriveMoE m(c);
    EXPECT_EQ(count_parameters(c), numel(*m)) << base;
    for (const char* a : kAblations) {
      const ModelConfig ca = test::preset(base, {}, {a});
      DriveMoE ma(ca);
      EXPECT_EQ(count_parameters(ca), numel(*ma)) << base << " + " << a;
    }
  }
  const ModelConfig untied = tiny({"tie_action_proprio=false", "pad_to=64"});
  DriveMoE mu(untied);
  EXPECT_EQ(count_parameters(untied), numel(*mu));
}

TEST_F(DriveMoETest, MaskBuilder) {
  // 3 valid VLM tokens + 2 pads, 2 proprio, 3 action.
  const torch::Tensor m = joint_attention_mask(3, 5, 2, 3);
  ASSERT_EQ(m.sizes().vec(), (std::vector<int64_t>{10, 10}));
  const float neg = std::numeric_limits<float>::lowest();
  EXPECT_EQ(m.min().item<float>(), neg);
  const auto allowed = [&](int64_t q, int64_t k) { return m[q][k].item<float>() == 0.0f; };
  for (int64_t q = 0; q < 10; ++q) {
    for (int64_t k = 0; k < 10; ++k) {
      const bool key_valid_vlm = k < 3, key_pad = k >= 3 && k < 5, key_proprio = k >= 5 && k < 7,
                 key_action = k >= 7;
      bool expect = false;
      if (q < 5)
        expect = key_valid_vlm;  // VLM and padding queries
      else if (q < 7)
        expect = key_valid_vlm || key_proprio;  // proprio
      else
        expect = key_valid_vlm || key_proprio || key_action;  // action
      EXPECT_EQ(allowed(q, k), expect) << q << "," << k;
      if (key_pad) {
        EXPECT_FALSE(allowed(q, k));
      }
    }
  }
}

TEST_F(DriveMoETest, VlmKeysAndValuesIgnoreProprioAndActions) {
  const ModelConfig c = tiny({"pad_to=56"});
  DriveMoE m(c);
  m->eval();
  torch::NoGradGuard ng;
  test::Batch b = make_batch(c, 2, 1);
  ForwardTrace t1, t2, t3;
  m->velocity(b.in, b.noise.x0, b.noise.t, ViewMode::kGroundTruth, false, {}, &t1);
  const torch::Tensor x_other = torch::randn_like(b.noise.x0);
  m->velocity(b.in, x_other, 1 - b.noise.t, ViewMode::kGroundTruth, false, {}, &t2);
  Inputs other = b.in;
  other.state = torch::randn_like(b.in.state);
  m->velocity(other, x_other, b.noise.t, ViewMode::kGroundTruth, false, {}, &t3);
  ASSERT_EQ(t1.vlm_k.size(), 3u);
  for (std::size_t i = 0; i < t1.vlm_k.size(); ++i) {
    EXPECT_TRUE(torch::equal(t1.vlm_k[i], t2.vlm_k[i])) << i;
    EXPECT_TRUE(torch::equal(t1.vlm_v[i], t3.vlm_v[i])) << i;
    EXPECT_TRUE(torch::equal(t1.vlm_k[i], t3.vlm_k[i])) << i;
    EXPECT_TRUE(torch::equal(t1.proprio_k[i], t2.proprio_k[i])) << i;  // proprio ignores actions
    if (i > 0) {
      EXPECT_FALSE(torch::equal(t1.proprio_k[i], t3.proprio_k[i])) << i;
    }
  }
  // The VLM does see the images.
  Inputs img = b.in;
  img.images = b.in.images.clone();
  img.images.select(1, 0).add_(0.5);
  ForwardTrace t4;
  m->velocity(img, b.noise.x0, b.noise.t, ViewMode::kGroundTruth, false, {}, &t4);
  EXPECT_FALSE(torch::equal(t1.vlm_k[0], t4.vlm_k[0]));
}

TEST_F(DriveMoETest, PaddingDoesNotChangeThePrediction) {
  const ModelConfig c0 = tiny(), c1 = tiny({"pad_to=61"});
  DriveMoE m0(c0), m1(c1);
  m0->eval();
  m1->eval();
  torch::NoGradGuard ng;
  const test::Batch b = make_batch(c0, 2, 2);
  const torch::Tensor v0 = m0->velocity(b.in, b.noise.x0, b.noise.t, ViewMode::kGroundTruth, false);
  const torch::Tensor v1 = m1->velocity(b.in, b.noise.x0, b.noise.t, ViewMode::kGroundTruth, false);
  EXPECT_LT((v0 - v1).abs().max().item<double>(), 1e-6);
  const SampleOutput s0 = m0->sample(b.in, b.noise.x0), s1 = m1->sample(b.in, b.noise.x0);
  EXPECT_LT((s0.traj - s1.traj).abs().max().item<double>(), 1e-6);
}

// Skill experts of the MoE layer with a non-zero gradient.
std::vector<int> experts_with_grad(DriveMoEImpl& m) {
  const ModelConfig& c = m.config();
  std::vector<int> out;
  const std::string layer = "joint_model.mixtures.action.layers." + std::to_string(c.vlm.depth - 1) + ".mlp.";
  for (int k = 0; k < c.action_moe.skill_experts; ++k)
    if (grad_abs(m, layer + "skill_experts." + std::to_string(k) + ".gate_proj.weight") > 0) out.push_back(k);
  return out;
}

TEST_F(DriveMoETest, ExactlyTopKExpertsGetGradient) {
  const ModelConfig c = tiny();
  DriveMoE m(c);
  m->eval();
  test::Batch b = make_batch(c, 1, 3);
  LossOutput out = m->loss(b.in, b.traj, b.noise, {});
  out.total.backward();
  const std::vector<int> got = experts_with_grad(*m);
  EXPECT_EQ(got.size(), static_cast<std::size_t>(c.action_moe.top_k));
  // They are the router's top-k, with renormalised weights.
  const torch::Tensor w = out.expert_weights[0];
  EXPECT_NEAR(w.sum().item<double>(), 1.0, 1e-6);
  for (int k : got) EXPECT_GT(w[k].item<double>(), 0);
  EXPECT_EQ((w > 0).sum().item<int64_t>(), c.action_moe.top_k);
  EXPECT_GT(grad_abs(*m, "joint_model.mixtures.action.layers.2.mlp.shared_experts.0.down_proj.weight"), 0);
  EXPECT_GT(grad_abs(*m, "joint_model.action_router.router_linear.weight"), 0);

  // Teacher forcing: only the ground-truth expert (and the shared one).
  m->zero_grad();
  b.in.skill_id = torch::tensor({5}, torch::kLong);
  LossOptions tf;
  tf.teacher_force_skill = true;
  out = m->loss(b.in, b.traj, b.noise, tf);
  out.total.backward();
  EXPECT_EQ(experts_with_grad(*m), std::vector<int>{5});
  EXPECT_EQ(out.expert_weights[0][5].item<double>(), 1.0);
  EXPECT_GT(grad_abs(*m, "joint_model.mixtures.action.layers.2.mlp.shared_experts.0.down_proj.weight"), 0);
  EXPECT_GT(grad_abs(*m, "joint_model.action_router.router_linear.weight"), 0);  // still supervised
  // ... and without the skill loss the router gets nothing (no gradient through mixing).
  m->zero_grad();
  tf.lambda_act = 0;
  m->loss(b.in, b.traj, b.noise, tf).total.backward();
  EXPECT_EQ(grad_abs(*m, "joint_model.action_router.router_linear.weight"), 0.0);
}

TEST_F(DriveMoETest, MixingGradientIsScaledByOneOverL) {
  // With no router loss the router learns only through p-hat, whose gradient is divided by
  // L = moe_layers: autograd's directional derivative is 1/L of the finite difference.
  const ModelConfig c = tiny({"action_moe.moe_layers=2"});
  DriveMoE m(c);
  m->eval();
  const test::Batch b = make_batch(c, 2, 15);
  LossOptions o;
  o.lambda_act = 0;
  o.lambda_cam = 0;
  torch::Tensor w = param(*m, "joint_model.action_router.router_linear.weight");
  m->loss(b.in, b.traj, b.noise, o).total.backward();
  const torch::Tensor g = w.grad().clone();
  ASSERT_GT(g.norm().item<double>(), 0);
  const torch::Tensor d = g / g.norm();
  torch::NoGradGuard ng;
  const double eps = 1e-3;
  const auto f = [&](double s) {
    w.add_(d * s);
    const double v = m->loss(b.in, b.traj, b.noise, o).total.item<double>();
    w.sub_(d * s);
    return v;
  };
  const double fd = (f(eps) - f(-eps)) / (2 * eps);
  const double autograd = (g * d).sum().item<double>();
  EXPECT_NEAR(fd / autograd, 2.0, 0.2) << "fd " << fd << " autograd " << autograd;
}

TEST_F(DriveMoETest, GroundTruthViewEncodesTheLabelledCamera) {
  const ModelConfig c = tiny();
  DriveMoE m(c);
  m->eval();
  torch::NoGradGuard ng;
  test::Batch b = make_batch(c, 2, 4);
  b.in.camera_id = torch::tensor({1, 4}, torch::kLong);
  const LossOutput base = m->loss(b.in, b.traj, b.noise, {});
  EXPECT_TRUE(torch::equal(base.view, b.in.camera_id));
  Inputs other = b.in;
  other.images = b.in.images.clone();
  other.images[0][2 + 3].uniform_(-1, 1);  // not sample 0's view
  other.images[1][2 + 0].uniform_(-1, 1);  // not sample 1's view
  EXPECT_EQ(m->loss(other, b.traj, b.noise, {}).total.item<double>(), base.total.item<double>());
  Inputs gt = b.in;
  gt.images = b.in.images.clone();
  gt.images[1][2 + 4].uniform_(-1, 1);  // sample 1's labelled view
  EXPECT_NE(m->loss(gt, b.traj, b.noise, {}).fm.item<double>(), base.fm.item<double>());
}

TEST_F(DriveMoETest, GumbelStraightThroughGivesTheCameraRouterAGradient) {
  const ModelConfig c = tiny();
  DriveMoE m(c);
  m->eval();
  const test::Batch b = make_batch(c, 2, 5, /*gumbel=*/true);
  LossOptions o;
  o.view_mode = ViewMode::kGumbel;
  o.lambda_cam = 0;
  o.lambda_act = 0;
  m->loss(b.in, b.traj, b.noise, o).total.backward();
  EXPECT_GT(grad_abs(*m, "camera_router.mlp.3.weight"), 0);
  EXPECT_GT(grad_abs(*m, "camera_router.router_query"), 0);
  EXPECT_GT(grad_abs(*m, "camera_router.waypoint_projector.0.weight"), 0);
  // The ground-truth mode gives it none from the FM loss.
  m->zero_grad();
  o.view_mode = ViewMode::kGroundTruth;
  m->loss(b.in, b.traj, b.noise, o).total.backward();
  EXPECT_EQ(grad_abs(*m, "camera_router.mlp.3.weight"), 0.0);
}

TEST_F(DriveMoETest, TokenRoutingChoosesPerToken) {
  const ModelConfig c = tiny({"action_moe.routing=token", "action_moe.top_k=1"});
  DriveMoE m(c);
  m->eval();
  {
    torch::NoGradGuard ng;
    param(*m, "joint_model.action_routers.0.router_linear.weight").mul_(100);
  }
  const test::Batch b = make_batch(c, 2, 6);
  const LossOutput out = m->loss(b.in, b.traj, b.noise, {});
  ASSERT_EQ(out.expert_weights.sizes().vec(), (std::vector<int64_t>{2, 1, c.horizon, 7}));
  EXPECT_EQ(out.skill_logits.sizes().vec(), (std::vector<int64_t>{2, 7}));
  const torch::Tensor choice = out.expert_weights.argmax(-1);  // [B, L, H]
  EXPECT_TRUE(((out.expert_weights > 0).sum(-1) == 1).all().item<bool>());
  std::set<int64_t> distinct;
  for (int64_t h = 0; h < c.horizon; ++h) distinct.insert(choice[0][0][h].item<int64_t>());
  EXPECT_GT(distinct.size(), 1u) << "all tokens of sample 0 chose the same expert";
  out.total.backward();
  std::set<int64_t> used;
  for (int64_t i = 0; i < choice.numel(); ++i) used.insert(choice.view(-1)[i].item<int64_t>());
  std::vector<int> expect(used.begin(), used.end());
  EXPECT_EQ(experts_with_grad(*m), expect);
}

void expect_cache_matches(const ModelConfig& c, uint64_t seed) {
  DriveMoE m(c);
  m->eval();
  const test::Batch b = make_batch(c, 2, seed);
  const SampleOutput cached = m->sample(b.in, b.noise.x0);
  SampleOptions o;
  o.use_cache = false;
  const SampleOutput full = m->sample(b.in, b.noise.x0, o);
  EXPECT_LT((cached.traj - full.traj).abs().max().item<double>(), 1e-5) << c.source;
  EXPECT_GT(cached.traj.abs().sum().item<double>(), 0);
  if (c.has_moe()) {
    EXPECT_LT((cached.skill_logits - full.skill_logits).abs().max().item<double>(), 1e-5) << c.source;
    EXPECT_TRUE(torch::equal(cached.experts, full.experts)) << c.source;
  }
  if (c.has_camera_router()) {
    EXPECT_TRUE(torch::equal(cached.view, cached.cam_logits.argmax(-1)));
  }
  // One step is x0 + v(x0, 0), clipped.
  o.steps = 1;
  const SampleOutput one = m->sample(b.in, b.noise.x0, o);
  torch::NoGradGuard ng;
  const torch::Tensor v = m->velocity(b.in, b.noise.x0, torch::zeros({2}), ViewMode::kArgmax, false);
  EXPECT_LT((one.traj - clip_trajectory(b.noise.x0 + v, c.flow.clip)).abs().max().item<double>(), 1e-6);
}

TEST_F(DriveMoETest, KvCacheSampleEqualsUncached) {
  expect_cache_matches(tiny(), 7);
  expect_cache_matches(tiny({"pad_to=60", "action_moe.routing=token"}), 8);
  expect_cache_matches(test::preset("tiny", {}, {"drive_pi0"}), 9);
  expect_cache_matches(test::preset("tiny", {"tie_action_proprio=false"}, {"views_all"}), 10);
  const ModelConfig c = tiny();
  DriveMoE m(c);
  const test::Batch b = make_batch(c, 2, 7);
  const SampleOutput s = m->sample(b.in, b.noise.x0);
  EXPECT_EQ(s.experts.sizes().vec(), (std::vector<int64_t>{2, c.action_moe.top_k}));
  EXPECT_LE(s.traj.abs().max().item<double>(), c.flow.clip);
}

TEST_F(DriveMoETest, EveryVariantComputesAFiniteLoss) {
  for (const char* a : kAblations) {
    const ModelConfig c = test::preset("tiny", {}, {a});
    DriveMoE m(c);
    for (ViewMode mode : {ViewMode::kGroundTruth, ViewMode::kGumbel, ViewMode::kArgmax}) {
      const test::Batch b = make_batch(c, 2, 12, mode == ViewMode::kGumbel);
      LossOptions o;
      o.view_mode = mode;
      o.focal = mode != ViewMode::kArgmax;
      const LossOutput out = m->loss(b.in, b.traj, b.noise, o);
      EXPECT_TRUE(std::isfinite(out.total.item<double>())) << a << " " << to_string(mode);
      EXPECT_EQ(out.cam_logits.defined(), c.has_camera_router()) << a;
      EXPECT_EQ(out.skill_logits.defined(), c.has_moe()) << a;
    }
  }
}

TEST_F(DriveMoETest, BadInputsNameTheField) {
  const ModelConfig c = tiny();
  DriveMoE m(c);
  test::Batch b = make_batch(c, 2, 13);
  b.in.state = torch::zeros({2, 4, 10});
  try {
    m->loss(b.in, b.traj, b.noise, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_EQ(e.field(), "state");
  }
}

TEST_F(DriveMoETest, TinyModelOverfitsOneBatch) {
  const ModelConfig c = tiny();
  DriveMoE m(c);
  m->reset_parameters(42);
  const test::Batch b = make_batch(c, 2, 14);
  torch::optim::AdamW opt(m->parameters(), torch::optim::AdamWOptions(3e-3).weight_decay(0));
  double first = 0, last = 0;
  for (int step = 0; step < 80; ++step) {
    opt.zero_grad();
    const LossOutput out = m->loss(b.in, b.traj, b.noise, {});
    out.total.backward();
    opt.step();
    if (step == 0) first = out.fm.item<double>();
    last = out.fm.item<double>();
  }
  RecordProperty("fm_first", std::to_string(first));
  RecordProperty("fm_last", std::to_string(last));
  EXPECT_LT(last * 10, first) << "first " << first << " last " << last;
}

}  // namespace
}  // namespace dmoe::model
