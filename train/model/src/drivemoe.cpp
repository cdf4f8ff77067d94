// DriveMoE / Drive-pi0 forward, loss and sampling (spec: train/README.md "Model";
// drivemoe-implementation.md 5.1-5.5).
#include "dmoe/model/drivemoe.h"

#include <cmath>
#include <limits>
#include <string>

#include "dmoe/core/error.h"
#include "dmoe/model/losses.h"
#include "layers.h"

namespace dmoe::model {
namespace detail {

struct Parts {
  VisionTower vision_tower{nullptr};
  Projector projector{nullptr};
  torch::Tensor prompt;
  Mixture vlm{nullptr}, action{nullptr}, proprio{nullptr};
  SkillRouter action_router{nullptr};
  std::vector<SkillRouter> action_routers;
  ActionEncoder action_encoder{nullptr};
  torch::nn::Linear proprio_encoder{nullptr}, action_decoder{nullptr};
  CameraRouter camera_router{nullptr};
  torch::nn::Embedding view_embeddings{nullptr};
};

}  // namespace detail

namespace {

using detail::AttnStream;
using detail::DecoderLayerImpl;
using detail::Parts;
using detail::Rope;

// The VLM and proprio tokens of a batch (embedded and scaled), with the view choice.
struct Prefix {
  torch::Tensor vlm;      // [B, N_vlm, W]
  torch::Tensor proprio;  // [B, cond_steps, A]
  torch::Tensor cam_logits, view;
};

// The skill routing of one forward: inputs and what the routers decided.
struct Routing {
  bool teacher_force = false;
  torch::Tensor skill_id;  // [B]
  torch::Tensor noise;     // [B, K], already scaled by action_moe.router_noise; or undefined
  torch::Tensor logits, weights, mask, top;  // trajectory: [B, K], [B, K], [B, K], [B, k]
  std::vector<torch::Tensor> tok_logits, tok_weights,
      tok_top;  // token, per MoE layer: [B, H, K], .., [B, H, k]

  torch::Tensor skill_logits() const {
    if (!tok_logits.empty()) return torch::stack(tok_logits, 0).mean(at::IntArrayRef{0, 2});
    return logits;
  }
  torch::Tensor expert_weights() const {
    if (!tok_weights.empty()) return torch::stack(tok_weights, 1);
    return weights;
  }
  torch::Tensor experts() const {
    if (!tok_top.empty()) return torch::stack(tok_top, 1);
    return top;
  }
};

struct Selection {
  torch::Tensor weights, mask, top;
};

// p = softmax(logits), S = top_k(p), p-hat = p / sum_S p on S (gradient scaled), 0 elsewhere;
// rows with tf_ids >= 0 (teacher forcing) use one_hot(tf_ids) instead.
Selection select_experts(const torch::Tensor& logits, const torch::Tensor& tf_ids, int64_t top_k,
                         double grad_scale) {
  const torch::Tensor p = torch::softmax(logits.to(torch::kFloat32), -1);
  const auto [topv, topi] = p.topk(top_k, -1);
  Selection s;
  s.top = topi;
  s.weights =
      detail::scale_gradient(torch::zeros_like(p).scatter(1, topi, topv / topv.sum(-1, true)), grad_scale);
  s.mask = torch::zeros(p.sizes(), p.options().dtype(torch::kBool)).scatter(1, topi, true);
  if (tf_ids.defined()) {
    const torch::Tensor rows = (tf_ids >= 0).unsqueeze(1);
    const torch::Tensor oh = torch::one_hot(tf_ids.clamp_min(0), p.size(1)).to(torch::kFloat32);
    s.weights = torch::where(rows, oh, s.weights);
    s.mask = torch::where(rows, oh > 0, s.mask);
  }
  return s;
}

void check_shape(const torch::Tensor& t, const char* field, std::vector<int64_t> expected) {
  bool ok = t.defined() && t.dim() == static_cast<int64_t>(expected.size());
  for (std::size_t i = 0; ok && i < expected.size(); ++i)
    ok = expected[i] < 0 || t.size(static_cast<int64_t>(i)) == expected[i];
  if (ok) return;
  std::string want = "[";
  for (std::size_t i = 0; i < expected.size(); ++i)
    want += (i ? ", " : "") + (expected[i] < 0 ? std::string("B") : std::to_string(expected[i]));
  std::string got = t.defined() ? "[" : "undefined";
  if (t.defined()) {
    for (int64_t i = 0; i < t.dim(); ++i) got += (i ? ", " : "") + std::to_string(t.size(i));
    got += "]";
  }
  throw Error(ExitCode::kDataErr, "model inputs", field, "expected shape " + want + "], got " + got);
}

class Forward {
 public:
  Forward(Parts& p, const ModelConfig& c) : p_(p), c_(c) {}

  void check_inputs(const Inputs& in, ViewMode mode) const {
    const int64_t S = c_.image_size;
    check_shape(in.images, "images", {-1, kNumImages, 3, S, S});
    const int64_t B = in.images.size(0);
    check_shape(in.state, "state", {B, c_.cond_steps, c_.proprio_dim});
    if (c_.has_camera_router()) check_shape(in.nav, "nav", {B, kNavDim});
    if (c_.has_camera_router() && mode == ViewMode::kGroundTruth) {
      check_shape(in.camera_id, "camera_id", {B});
      if (B > 0 &&
          (in.camera_id.min().item<int64_t>() < 0 || in.camera_id.max().item<int64_t>() >= kNumCandidates))
        throw Error(ExitCode::kDataErr, "model inputs", "camera_id", "must be in 0..4");
    }
  }

  torch::Tensor encode(const torch::Tensor& images) {
    return p_.projector(p_.vision_tower(images)) / std::sqrt(static_cast<double>(c_.vlm.width));
  }

  Prefix embed_prefix(const Inputs& in, ViewMode mode, const torch::Tensor& gumbel) {
    const int64_t B = in.images.size(0), S = c_.image_size, W = c_.vlm.width, n = c_.tokens_per_image();
    Prefix pre;
    const torch::Tensor fp = encode(torch::cat({in.images.select(1, 0), in.images.select(1, 1)}, 0));
    const torch::Tensor front = fp.narrow(0, 0, B);
    std::vector<torch::Tensor> seq{front, fp.narrow(0, B, B)};
    const torch::Tensor cands = in.images.narrow(1, 2, kNumCandidates).reshape({B * kNumCandidates, 3, S, S});
    const auto pick = [&](const torch::Tensor& v) {
      return cands.index_select(0, torch::arange(B, v.options()) * kNumCandidates + v);
    };
    const auto encode_all = [&] { return encode(cands).view({B, kNumCandidates, n, W}); };
    switch (c_.extra_views) {
      case ExtraViews::kNone:
        break;
      case ExtraViews::kRouted: {
        pre.cam_logits = p_.camera_router(front, in.nav);
        torch::Tensor sel;
        if (mode == ViewMode::kGumbel) {
          if (!gumbel.defined())
            throw Error(ExitCode::kSoftware, "", "gumbel", "the Gumbel view mode needs noise");
          check_shape(gumbel, "gumbel", {B, kNumCandidates});
          const torch::Tensor y =
              torch::softmax(pre.cam_logits + gumbel.to(pre.cam_logits.scalar_type()), -1);
          const torch::Tensor hard = torch::one_hot(y.argmax(-1), kNumCandidates).to(y.scalar_type());
          const torch::Tensor w = hard - y.detach() + y;
          sel = (w.view({B, kNumCandidates, 1, 1}) * encode_all()).sum(1);
          pre.view = pre.cam_logits.argmax(-1);
        } else {
          pre.view =
              mode == ViewMode::kGroundTruth ? in.camera_id.to(torch::kLong) : pre.cam_logits.argmax(-1);
          sel = encode(pick(pre.view));
        }
        seq.push_back(sel + p_.view_embeddings(pre.view).unsqueeze(1));
        break;
      }
      case ExtraViews::kBack:
        seq.push_back(encode(in.images.select(1, 2 + 2)) + p_.view_embeddings->weight[2]);
        break;
      case ExtraViews::kAll:
        seq.push_back((encode_all() + p_.view_embeddings->weight.view({1, kNumCandidates, 1, W}))
                          .reshape({B, kNumCandidates * n, W}));
        break;
    }
    seq.push_back(p_.prompt.unsqueeze(0).expand({B, c_.prompt_tokens, W}));
    const int64_t valid = c_.vlm_valid_length();
    if (c_.vlm_length() > valid)
      seq.push_back(torch::zeros({B, c_.vlm_length() - valid, W}, front.options()));
    pre.vlm = torch::cat(seq, 1) * std::sqrt(static_cast<double>(W));
    pre.proprio = p_.proprio_encoder(in.state.to(front.scalar_type())) *
                  std::sqrt(static_cast<double>(c_.action.width));
    return pre;
  }

  torch::Tensor embed_actions(const torch::Tensor& x_t, const torch::Tensor& t) {
    const int64_t A = c_.action.width;
    return p_.action_encoder(x_t, detail::sinusoidal_embedding(t, A)) * std::sqrt(static_cast<double>(A));
  }

  Routing make_routing(const Inputs& in, bool teacher_force, const torch::Tensor& router_noise) const {
    Routing r;
    r.teacher_force = teacher_force && c_.has_moe();
    if (r.teacher_force) {
      check_shape(in.skill_id, "skill_id", {in.images.size(0)});
      r.skill_id = in.skill_id.to(torch::kLong);
      if (r.skill_id.numel() > 0 && r.skill_id.max().item<int64_t>() >= c_.action_moe.skill_experts)
        throw Error(ExitCode::kDataErr, "model inputs", "skill_id",
                    "must be below skill_experts " + std::to_string(c_.action_moe.skill_experts));
    }
    if (c_.has_moe() && c_.action_moe.router_noise > 0 && router_noise.defined()) {
      check_shape(router_noise, "router_noise", {in.images.size(0), c_.action_moe.skill_experts});
      r.noise = c_.action_moe.router_noise * router_noise;
    }
    return r;
  }

  DecoderLayerImpl* vlm_layer(int64_t i) { return p_.vlm->layers->layers[static_cast<std::size_t>(i)].get(); }
  DecoderLayerImpl* action_layer(int64_t i) {
    return p_.action->layers->layers[static_cast<std::size_t>(i)].get();
  }
  DecoderLayerImpl* proprio_layer(int64_t i) {
    auto& l = p_.proprio->layers->layers[static_cast<std::size_t>(i)];
    return l.is_empty() ? action_layer(i) : l.get();
  }

  // x + MLP(post_attention_layernorm(x)) of action layer i (dense, or MoE with routing).
  torch::Tensor action_mlp(int64_t i, const torch::Tensor& x, Routing& r) {
    DecoderLayerImpl* layer = action_layer(i);
    const torch::Tensor h = layer->post_attention_layernorm(x);
    const int64_t first = c_.first_moe_layer();
    if (i < first) {
      if (c_.action_moe.routing == SkillRouting::kTrajectory && i == first - 1) {
        torch::Tensor logits = p_.action_router(h).mean(1);  // mean_H(h W^T) / |temperature|
        if (r.noise.defined()) logits = logits + r.noise;
        const Selection s =
            select_experts(logits, r.teacher_force ? r.skill_id : torch::Tensor(), c_.action_moe.top_k,
                           1.0 / static_cast<double>(c_.moe_layer_count()));
        r.logits = logits;
        r.weights = s.weights;
        r.mask = s.mask;
        r.top = s.top;
      }
      return x + layer->mlp(h);
    }
    const int64_t B = x.size(0), H = x.size(1), A = x.size(2), K = c_.action_moe.skill_experts;
    torch::Tensor w, m;
    if (c_.action_moe.routing == SkillRouting::kToken) {
      torch::Tensor logits = p_.action_routers[static_cast<std::size_t>(i - first)](h);  // [B, H, K]
      if (r.noise.defined()) logits = logits + r.noise.unsqueeze(1);
      const torch::Tensor tf = r.teacher_force ? r.skill_id.repeat_interleave(H) : torch::Tensor();
      const Selection s = select_experts(logits.reshape({B * H, K}), tf, c_.action_moe.top_k,
                                         1.0 / static_cast<double>(c_.moe_layer_count()));
      r.tok_logits.push_back(logits);
      r.tok_weights.push_back(s.weights.view({B, H, K}));
      r.tok_top.push_back(s.top.view({B, H, -1}));
      w = s.weights;
      m = s.mask;
    } else {
      w = r.weights.unsqueeze(1).expand({B, H, K}).reshape({B * H, K});
      m = r.mask.unsqueeze(1).expand({B, H, K}).reshape({B * H, K});
    }
    return x + layer->moe(h.reshape({B * H, A}), w, m).view({B, H, A});
  }

  struct Tables {
    torch::Tensor mask;
    Rope vlm, proprio, action;
  };
  Tables tables(const Prefix& pre, int64_t horizon) const {
    const int64_t nv = pre.vlm.size(1), np = pre.proprio.size(1), hd = c_.vlm.head_dim;
    return {joint_attention_mask(c_.vlm_valid_length(), nv, np, horizon),
            detail::rope_tables(1, nv, hd, c_.rope_theta), detail::rope_tables(1, np, hd, c_.rope_theta),
            detail::rope_tables(np + 1, horizon, hd, c_.rope_theta)};
  }

  torch::Tensor decode(const torch::Tensor& xa) { return p_.action_decoder(p_.action->norm(xa)); }

  // The VLM and proprio tokens after layer i (attention residual, then the dense MLP).
  void advance_prefix(int64_t i, const detail::AttnResult& a, torch::Tensor& xv, torch::Tensor& xp) {
    DecoderLayerImpl* vl = vlm_layer(i);
    DecoderLayerImpl* pl = proprio_layer(i);
    xv = xv + a.out[0];
    xv = xv + vl->mlp(vl->post_attention_layernorm(xv));
    xp = xp + a.out[1];
    xp = xp + pl->mlp(pl->post_attention_layernorm(xp));
  }

  // The joint (uncached) forward: v_pred [B, H, action_dim].
  torch::Tensor run_joint(const Prefix& pre, torch::Tensor xa, Routing& r, ForwardTrace* trace) {
    torch::Tensor xv = pre.vlm, xp = pre.proprio;
    const int64_t nv = xv.size(1), np = xp.size(1), H = xa.size(1), D = c_.vlm.depth;
    const Tables tb = tables(pre, H);
    for (int64_t i = 0; i < D; ++i) {
      const bool last = i == D - 1;
      const std::vector<AttnStream> streams{{xv, vlm_layer(i), &tb.vlm, !last},
                                            {xp, proprio_layer(i), &tb.proprio, !last},
                                            {xa, action_layer(i), &tb.action, true}};
      const torch::Tensor rows = last ? tb.mask.narrow(0, nv + np, H) : tb.mask;
      const detail::AttnResult a = detail::joint_attention(streams, {}, {}, rows, c_);
      if (trace) {
        trace->vlm_k.push_back(a.k[0]);
        trace->vlm_v.push_back(a.v[0]);
        trace->proprio_k.push_back(a.k[1]);
        trace->proprio_v.push_back(a.v[1]);
      }
      if (!last) {
        advance_prefix(i, a, xv, xp);
      }
      xa = action_mlp(i, xa + a.out[2], r);
    }
    return decode(xa);
  }

  // The prefix K/V of every layer (VLM then proprio tokens).
  struct Cache {
    std::vector<torch::Tensor> k, v;
  };
  Cache run_prefix(const Prefix& pre, const Tables& tb) {
    torch::Tensor xv = pre.vlm, xp = pre.proprio;
    const int64_t np_all = xv.size(1) + xp.size(1), D = c_.vlm.depth;
    const torch::Tensor rows = tb.mask.narrow(0, 0, np_all).narrow(1, 0, np_all);
    Cache cache;
    for (int64_t i = 0; i < D; ++i) {
      const bool last = i == D - 1;
      const std::vector<AttnStream> streams{{xv, vlm_layer(i), &tb.vlm, !last},
                                            {xp, proprio_layer(i), &tb.proprio, !last}};
      const detail::AttnResult a = detail::joint_attention(streams, {}, {}, rows, c_);
      cache.k.push_back(torch::cat({a.k[0], a.k[1]}, 2));
      cache.v.push_back(torch::cat({a.v[0], a.v[1]}, 2));
      if (last) break;
      advance_prefix(i, a, xv, xp);
    }
    return cache;
  }

  // The action tokens against a cached prefix.
  torch::Tensor run_actions(const Cache& cache, const Tables& tb, torch::Tensor xa, Routing& r) {
    const int64_t H = xa.size(1), n = tb.mask.size(0);
    const torch::Tensor rows = tb.mask.narrow(0, n - H, H);
    for (int64_t i = 0; i < c_.vlm.depth; ++i) {
      const std::vector<AttnStream> streams{{xa, action_layer(i), &tb.action, true}};
      const auto u = static_cast<std::size_t>(i);
      const detail::AttnResult a = detail::joint_attention(streams, cache.k[u], cache.v[u], rows, c_);
      xa = action_mlp(i, xa + a.out[0], r);
    }
    return decode(xa);
  }

 private:
  Parts& p_;
  const ModelConfig& c_;
};

}  // namespace

torch::Tensor joint_attention_mask(int64_t n_vlm_valid, int64_t n_vlm, int64_t n_proprio, int64_t n_action) {
  const int64_t n = n_vlm + n_proprio + n_action;
  torch::Tensor m = torch::full({n, n}, std::numeric_limits<float>::lowest(), torch::kFloat32);
  m.narrow(1, 0, n_vlm_valid).fill_(0);
  m.narrow(0, n_vlm, n_proprio).narrow(1, n_vlm, n_proprio).fill_(0);
  m.narrow(0, n_vlm + n_proprio, n_action).narrow(1, n_vlm, n_proprio + n_action).fill_(0);
  return m;
}

DriveMoEImpl::DriveMoEImpl(ModelConfig cfg)
    : cfg_(std::move(cfg)), parts_(std::make_unique<detail::Parts>()) {
  cfg_.validate();
  const ModelConfig& c = cfg_;
  Parts& p = *parts_;
  const int64_t W = c.vlm.width, A = c.action.width, D = c.vlm.depth, first = c.first_moe_layer(),
                K = c.action_moe.skill_experts;
  p.vision_tower = register_module("vision_tower", detail::VisionTower(c));
  p.projector = register_module("multi_modal_projector", detail::Projector(c.vision.width, W));
  p.prompt = register_parameter("prompt_embeddings", torch::zeros({c.prompt_tokens, W}));
  auto joint = register_module("joint_model", std::make_shared<torch::nn::Module>());
  auto mixtures = joint->register_module("mixtures", std::make_shared<torch::nn::Module>());
  p.vlm = mixtures->register_module("vlm", detail::Mixture(c, W, false));
  p.action = mixtures->register_module("action", detail::Mixture(c, A, true));
  p.proprio = mixtures->register_module("proprio", detail::Mixture(c, A, false));
  for (int64_t i = 0; i < D; ++i) {
    p.vlm->layers->add(i, detail::DecoderLayer(c, W, c.vlm.mlp, false));
    p.action->layers->add(i, detail::DecoderLayer(c, A, c.action.mlp, i >= first));
    // Tied layers are the action layers themselves (registered once, under action).
    if (!c.tie_action_proprio || i >= first)
      p.proprio->layers->add(i, detail::DecoderLayer(c, A, c.action.mlp, false));
  }
  if (c.action_moe.routing == SkillRouting::kTrajectory) {
    p.action_router = joint->register_module("action_router", detail::SkillRouter(A, K));
  } else if (c.action_moe.routing == SkillRouting::kToken) {
    auto routers = joint->register_module("action_routers", std::make_shared<torch::nn::Module>());
    for (int64_t j = 0; j < c.moe_layer_count(); ++j)
      p.action_routers.push_back(routers->register_module(std::to_string(j), detail::SkillRouter(A, K)));
  }
  p.action_encoder = register_module("action_encoder", detail::ActionEncoder(c.action_dim, A));
  p.proprio_encoder = register_module("proprio_encoder", torch::nn::Linear(c.proprio_dim, A));
  p.action_decoder = register_module("action_decoder", torch::nn::Linear(A, c.action_dim));
  if (c.has_camera_router()) p.camera_router = register_module("camera_router", detail::CameraRouter(c));
  if (c.has_view_embeddings())
    p.view_embeddings = register_module("view_embeddings", torch::nn::Embedding(kNumCandidates, W));
  reset_parameters(0);
}

DriveMoEImpl::~DriveMoEImpl() = default;

void DriveMoEImpl::reset_parameters(uint64_t seed) {
  torch::NoGradGuard no_grad;
  at::Generator gen = at::detail::createCPUGenerator(seed);
  const auto fan_in_normal = [&](torch::Tensor& w, int64_t fan_in) {
    w.normal_(0.0, 1.0 / std::sqrt(static_cast<double>(fan_in)), gen);
  };
  for (const auto& m : modules(/*include_self=*/false)) {
    if (auto* l = m->as<torch::nn::Linear>()) {
      fan_in_normal(l->weight, l->weight.size(1));
      if (l->bias.defined()) l->bias.zero_();
    } else if (auto* cv = m->as<torch::nn::Conv2d>()) {
      fan_in_normal(cv->weight, cv->weight[0].numel());
      if (cv->bias.defined()) cv->bias.zero_();
    } else if (auto* ln = m->as<torch::nn::LayerNorm>()) {
      ln->weight.fill_(1);
      ln->bias.zero_();
    } else if (auto* e = m->as<torch::nn::Embedding>()) {
      e->weight.normal_(0.0, 0.02, gen);
    } else if (auto* r = m->as<detail::RmsNormImpl>()) {
      r->weight.zero_();
    } else if (auto* ca = m->as<detail::CrossAttentionImpl>()) {
      fan_in_normal(ca->in_proj_weight, ca->in_proj_weight.size(1));
      ca->in_proj_bias.zero_();
    } else if (auto* cr = m->as<detail::CameraRouterImpl>()) {
      cr->router_query.normal_(0.0, 1.0, gen);
    }
  }
  // Skill routers: std 0.02 (5.3), temperature 1; the prompt: std 0.02.
  std::vector<detail::SkillRouter> routers = parts_->action_routers;
  if (!parts_->action_router.is_empty()) routers.push_back(parts_->action_router);
  for (auto& r : routers) {
    r->router_linear->weight.normal_(0.0, 0.02, gen);
    r->temperature.fill_(1);
  }
  parts_->prompt.normal_(0.0, 0.02, gen);
}

torch::Tensor DriveMoEImpl::velocity(const Inputs& in, const torch::Tensor& x_t, const torch::Tensor& t,
                                     ViewMode mode, bool teacher_force_skill, const torch::Tensor& gumbel,
                                     ForwardTrace* trace) {
  Forward f(*parts_, cfg_);
  f.check_inputs(in, mode);
  Routing r = f.make_routing(in, teacher_force_skill, {});
  const Prefix pre = f.embed_prefix(in, mode, gumbel);
  return f.run_joint(pre, f.embed_actions(x_t, t), r, trace);
}

LossOutput DriveMoEImpl::loss(const Inputs& in, const torch::Tensor& traj, const Noise& noise,
                              const LossOptions& opt) {
  Forward f(*parts_, cfg_);
  f.check_inputs(in, opt.view_mode);
  const int64_t B = in.images.size(0);
  check_shape(traj, "traj", {B, cfg_.horizon, cfg_.action_dim});
  check_shape(noise.x0, "x0", {B, cfg_.horizon, cfg_.action_dim});
  check_shape(noise.t, "t", {B});
  const double sigma = cfg_.flow.sigma;
  const torch::Tensor x_t = psi_t(noise.x0, traj, noise.t, sigma);
  const torch::Tensor u = target_velocity(noise.x0, traj, sigma);
  Routing r = f.make_routing(in, opt.teacher_force_skill, noise.router_noise);
  const Prefix pre = f.embed_prefix(in, opt.view_mode, noise.gumbel);
  const torch::Tensor v = f.run_joint(pre, f.embed_actions(x_t, noise.t), r, nullptr);
  LossOutput out;
  out.fm = (v - u).pow(2).mean();
  out.total = out.fm;
  const auto router_loss = [&](const torch::Tensor& logits, const torch::Tensor& target,
                               const torch::Tensor& alpha) {
    return opt.focal ? focal_loss(logits, target.to(torch::kLong), alpha, opt.gamma)
                     : cross_entropy_ignore(logits, target.to(torch::kLong));
  };
  out.cam = torch::zeros({}, out.fm.options());
  out.act = torch::zeros({}, out.fm.options());
  if (cfg_.has_camera_router()) {
    check_shape(in.camera_id, "camera_id", {B});
    out.cam_logits = pre.cam_logits;
    out.view = pre.view;
    out.cam = router_loss(pre.cam_logits, in.camera_id, opt.camera_alpha);
    out.total = out.total + opt.lambda_cam * out.cam;
  }
  if (cfg_.has_moe()) {
    check_shape(in.skill_id, "skill_id", {B});
    out.skill_logits = r.skill_logits();
    out.expert_weights = r.expert_weights();
    out.act = router_loss(out.skill_logits, in.skill_id, opt.skill_alpha);
    out.total = out.total + opt.lambda_act * out.act;
  }
  return out;
}

SampleOutput DriveMoEImpl::sample(const Inputs& in, const torch::Tensor& x0, const SampleOptions& opt) {
  torch::NoGradGuard no_grad;
  Forward f(*parts_, cfg_);
  f.check_inputs(in, ViewMode::kArgmax);
  const int64_t B = in.images.size(0);
  check_shape(x0, "x0", {B, cfg_.horizon, cfg_.action_dim});
  const int steps = opt.steps > 0 ? opt.steps : cfg_.flow.steps;
  const Prefix pre = f.embed_prefix(in, ViewMode::kArgmax, {});
  const auto tb = f.tables(pre, cfg_.horizon);
  Forward::Cache cache;
  if (opt.use_cache) cache = f.run_prefix(pre, tb);
  Routing last;
  const torch::Tensor x = euler_integrate(x0, steps, [&](const torch::Tensor& xs, double t) {
    last = f.make_routing(in, false, {});
    const torch::Tensor tt = torch::full({B}, t, xs.options());
    if (opt.use_cache) return f.run_actions(cache, tb, f.embed_actions(xs, tt), last);
    const Prefix p = f.embed_prefix(in, ViewMode::kArgmax, {});
    return f.run_joint(p, f.embed_actions(xs, tt), last, nullptr);
  });
  SampleOutput out;
  out.traj = clip_trajectory(x, cfg_.flow.clip);
  out.cam_logits = pre.cam_logits;
  out.view = pre.view;
  if (cfg_.has_moe()) {
    out.skill_logits = last.skill_logits();
    out.experts = last.experts();
  }
  return out;
}

}  // namespace dmoe::model
