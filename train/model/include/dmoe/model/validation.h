// The validation protocol on one batch, shared by the trainer's validation
// (train/README.md "Data") and `dmoe eval-open-loop`, so both see the same
// noise for the same generator: from `gen`, first the FM-loss noise
// (draw_noise, no Gumbel) for the flow-matching loss under the argmax view and
// no router losses, then x0 for the Euler sample. Call under eval() (the
// camera router has dropout).
#pragma once

#include <torch/torch.h>

#include "dmoe/model/drivemoe.h"

namespace dmoe::model {

struct ValidationStep {
  double fm = 0;          // the flow-matching loss of the batch
  SampleOutput sample;    // traj normalized, clipped; routers of the last Euler step
  double sample_seconds;  // wall time of sample() alone (model inference)
};

ValidationStep validation_step(DriveMoE& net, const Inputs& in, const torch::Tensor& traj, at::Generator& gen,
                               const SampleOptions& options = {});

}  // namespace dmoe::model
