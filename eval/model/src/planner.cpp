#include "dmoe/eval_model/planner.h"

#include <ATen/CPUGeneratorImpl.h>

#include "dmoe/core/error.h"

namespace dmoe::eval_model {
namespace fs = std::filesystem;

void PlannerOptions::validate() const {
  if (euler_steps < 0 || euler_steps > 1000)
    throw Error(ExitCode::kUsage, "", "euler_steps", "must be in 0..1000 (0: the model config's)");
  if (threads < 0) throw Error(ExitCode::kUsage, "", "threads", "must be >= 0");
}

Planner::Planner(const fs::path& checkpoint, PlannerOptions options)
    : opt_(std::move(options)), gen_(at::detail::createCPUGenerator(opt_.seed)) {
  opt_.validate();
  if (opt_.threads > 0) at::set_num_threads(opt_.threads);
  ckpt_ = load_model_checkpoint(checkpoint);
  const fs::path stats = opt_.stats.empty() ? ckpt_.shards / "stats.json" : opt_.stats;
  scale_ = trajectory_scale(stats);
  if (!scale_.defined())
    throw Error(ExitCode::kNoInput, stats.string(), "stats",
                "the planner needs the training shards' stats.json to turn waypoints into metres");
}

Plan Planner::plan(const torch::Tensor& images, const torch::Tensor& state, const torch::Tensor& nav) {
  const auto batch1 = [](const torch::Tensor& t, int64_t rank) {
    return t.dim() == rank ? t.unsqueeze(0) : t;
  };
  model::Inputs in;
  in.images = batch1(images, 4);
  in.state = batch1(state, 2);
  in.nav = batch1(nav, 1);
  if (in.images.size(0) != 1 || in.state.size(0) != 1 || in.nav.size(0) != 1)
    throw Error(ExitCode::kDataErr, "planner", "batch", "plan() takes the tensors of one frame");
  in.camera_id = torch::zeros({1}, torch::kInt64);  // unused under the argmax view
  in.skill_id = torch::full({1}, -1, torch::kInt64);
  const model::ModelConfig& c = ckpt_.config;
  torch::NoGradGuard ng;
  const torch::Tensor x0 = torch::randn({1, c.horizon, c.action_dim}, gen_);
  model::SampleOptions so;
  so.steps = opt_.euler_steps;
  const model::SampleOutput s = ckpt_.net->sample(in, x0, so);
  const torch::Tensor traj =
      model::denormalize(s.traj, scale_.lo, scale_.hi).to(torch::kFloat64).contiguous();
  Plan p;
  const double* t = traj.data_ptr<double>();
  for (int64_t h = 0; h < c.horizon; ++h) p.waypoints.push_back({t[2 * h], t[2 * h + 1]});
  const auto probs = [](const torch::Tensor& logits) {
    const torch::Tensor pr = torch::softmax(logits.to(torch::kFloat64), -1).contiguous();
    return std::vector<double>(pr.data_ptr<double>(), pr.data_ptr<double>() + pr.numel());
  };
  if (s.view.defined()) p.view = static_cast<int>(s.view[0].item<int64_t>());
  if (s.cam_logits.defined()) p.camera_probs = probs(s.cam_logits[0]);
  if (s.skill_logits.defined()) p.skill_probs = probs(s.skill_logits[0]);
  if (s.experts.defined() && s.experts.dim() == 2)
    for (int64_t k = 0; k < s.experts.size(1); ++k)
      p.experts.push_back(static_cast<int>(s.experts[0][k].item<int64_t>()));
  return p;
}

}  // namespace dmoe::eval_model
