// flow.h and losses.h (drivemoe-implementation.md 5.4, 5.5).
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/model/flow.h"
#include "dmoe/model/losses.h"

namespace dmoe::model {
namespace {

// t [B] -> [B, 1, ...] to broadcast against x.
torch::Tensor expand_time(const torch::Tensor& t, const torch::Tensor& x) {
  std::vector<int64_t> shape(static_cast<std::size_t>(x.dim()), 1);
  shape[0] = t.size(0);
  return t.to(x.scalar_type()).reshape(shape);
}

}  // namespace

torch::Tensor psi_t(const torch::Tensor& x0, const torch::Tensor& x1, const torch::Tensor& t, double sigma) {
  const torch::Tensor tt = expand_time(t, x0);
  return (1 - (1 - sigma) * tt) * x0 + tt * x1;
}

torch::Tensor target_velocity(const torch::Tensor& x0, const torch::Tensor& x1, double sigma) {
  return x1 - (1 - sigma) * x0;
}

torch::Tensor sample_beta(int64_t batch, double alpha, double beta, at::Generator& gen) {
  if (beta == 1.0) {
    // Beta(a, 1) has CDF z^a: z = U^(1/a).
    return torch::rand({batch}, gen, torch::kFloat64).pow(1.0 / alpha).to(torch::kFloat32);
  }
  const torch::Tensor ga = at::_standard_gamma(torch::full({batch}, alpha, torch::kFloat64), gen);
  const torch::Tensor gb = at::_standard_gamma(torch::full({batch}, beta, torch::kFloat64), gen);
  return (ga / (ga + gb)).to(torch::kFloat32);
}

torch::Tensor sample_time(int64_t batch, at::Generator& gen, double alpha, double beta, double sigma) {
  return (1 - sigma) * (1 - sample_beta(batch, alpha, beta, gen));
}

torch::Tensor sample_gumbel(at::IntArrayRef shape, at::Generator& gen) {
  const torch::Tensor u = torch::rand(shape, gen, torch::kFloat32).clamp(1e-10, 1.0 - 1e-7);
  return -torch::log(-torch::log(u));
}

Noise draw_noise(const ModelConfig& cfg, int64_t batch, at::Generator& gen, bool gumbel) {
  Noise n;
  n.x0 = torch::randn({batch, cfg.horizon, cfg.action_dim}, gen, torch::kFloat32);
  n.t = sample_time(batch, gen, cfg.flow.beta_alpha, cfg.flow.beta_beta, cfg.flow.sigma);
  if (gumbel) n.gumbel = sample_gumbel({batch, kNumCandidates}, gen);
  if (cfg.has_moe() && cfg.action_moe.router_noise > 0)
    n.router_noise = torch::randn({batch, cfg.action_moe.skill_experts}, gen, torch::kFloat32);
  return n;
}

torch::Tensor euler_integrate(const torch::Tensor& x0, int steps,
                              const std::function<torch::Tensor(const torch::Tensor&, double)>& v) {
  if (steps <= 0) throw Error(ExitCode::kConfig, "", "flow.steps", "must be positive");
  const double dt = 1.0 / steps;
  torch::Tensor x = x0;
  for (int s = 0; s < steps; ++s) x = x + dt * v(x, s * dt);
  return x;
}

torch::Tensor clip_trajectory(const torch::Tensor& x, double clip) { return x.clamp(-clip, clip); }

torch::Tensor normalize(const torch::Tensor& traj, const torch::Tensor& lo, const torch::Tensor& hi) {
  return 2 * (traj - lo) / (hi - lo) - 1;
}

torch::Tensor denormalize(const torch::Tensor& traj, const torch::Tensor& lo, const torch::Tensor& hi) {
  return (traj + 1) * (hi - lo) / 2 + lo;
}

torch::Tensor focal_loss(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& alpha,
                         double gamma) {
  const torch::Tensor rows = (target >= 0).nonzero().squeeze(1);
  if (rows.numel() == 0) return logits.sum() * 0;
  const torch::Tensor y = target.index_select(0, rows).unsqueeze(1);
  const torch::Tensor logp =
      torch::log_softmax(logits.index_select(0, rows).to(torch::kFloat32), -1).gather(1, y);
  const torch::Tensor p = logp.exp();
  torch::Tensor loss = -(1 - p).pow(gamma) * logp;
  if (alpha.defined()) loss = loss * alpha.to(torch::kFloat32).index_select(0, y.squeeze(1)).unsqueeze(1);
  return loss.mean();
}

torch::Tensor cross_entropy_ignore(const torch::Tensor& logits, const torch::Tensor& target) {
  return focal_loss(logits, target, {}, 0.0);
}

torch::Tensor alpha_from_counts(const std::vector<int64_t>& counts) {
  std::vector<double> inv(counts.size());
  double sum = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    inv[i] = 1.0 / static_cast<double>(std::max<int64_t>(counts[i], 1));
    sum += inv[i];
  }
  torch::Tensor a = torch::empty({static_cast<int64_t>(counts.size())}, torch::kFloat32);
  for (std::size_t i = 0; i < counts.size(); ++i) a[static_cast<int64_t>(i)] = inv[i] / sum;
  return a;
}

}  // namespace dmoe::model
