#include "dmoe/model/validation.h"

#include <chrono>

namespace dmoe::model {

ValidationStep validation_step(DriveMoE& net, const Inputs& in, const torch::Tensor& traj, at::Generator& gen,
                               const SampleOptions& options) {
  torch::NoGradGuard ng;
  ValidationStep out;
  const Noise noise = draw_noise(net->config(), traj.size(0), gen, false);
  LossOptions lo;
  lo.view_mode = ViewMode::kArgmax;
  lo.lambda_cam = lo.lambda_act = 0;
  out.fm = net->loss(in, traj, noise, lo).fm.item<double>();
  const torch::Tensor x0 = torch::randn(traj.sizes(), gen);
  const auto t0 = std::chrono::steady_clock::now();
  out.sample = net->sample(in, x0, options);
  out.sample_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace dmoe::model
