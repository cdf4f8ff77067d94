// Router losses (drivemoe-implementation.md 5.5): class-balanced focal loss
// -alpha_y (1 - p_y)^gamma log p_y, p = softmax(logits), averaged over the rows that have a
// label (target >= 0); 0 when none has one.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace dmoe::model {

// logits [N, C], target [N] int64 (< 0: no label), alpha [C] (undefined: all 1).
torch::Tensor focal_loss(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& alpha,
                         double gamma = 2.0);
// Plain cross entropy with the same row rule (no alpha).
torch::Tensor cross_entropy_ignore(const torch::Tensor& logits, const torch::Tensor& target);
// alpha_c = (1 / max(n_c, 1)) / sum_j (1 / max(n_j, 1)), as float32 [C].
torch::Tensor alpha_from_counts(const std::vector<int64_t>& counts);

}  // namespace dmoe::model
