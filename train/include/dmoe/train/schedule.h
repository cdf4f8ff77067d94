// The learning-rate schedule of the DriveMoE recipes: linear warmup from
// min_lr to the group's lr, then a cosine down to min_lr over the rest of the
// cycle, restarting every `cycle` steps (DM src/utils/optim.py
// CosineAnnealingWarmupRestarts with cycle_mult 1, gamma 1:
// drivemoe-implementation.md §5.5). The DriveMoE cycles (45,000 / 22,500) are
// longer than their runs, so the LR ends at about 0.55x the maximum.
#pragma once

#include <cstdint>

namespace dmoe::train {

struct CosineSchedule {
  double max_lr = 5e-5;
  double min_lr = 1e-8;
  std::int64_t warmup = 200;   // steps of linear warmup at the start of each cycle
  std::int64_t cycle = 45000;  // steps per cycle (warmup included)

  // Error(kConfig, "schedule", field): finite, 0 <= min_lr <= max_lr,
  // 0 <= warmup < cycle.
  void validate() const;
  // The LR of optimizer step `step` (0-based).
  double lr(std::int64_t step) const;
};

}  // namespace dmoe::train
