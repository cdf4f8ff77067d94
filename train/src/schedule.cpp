#include "dmoe/train/schedule.h"

#include <cmath>
#include <numbers>

#include "dmoe/core/error.h"

namespace dmoe::train {

void CosineSchedule::validate() const {
  const auto bad = [](const char* field, const char* why) {
    throw Error(ExitCode::kConfig, "schedule", field, why);
  };
  if (!std::isfinite(max_lr) || max_lr < 0) bad("lr", "must be a finite number >= 0");
  if (!std::isfinite(min_lr) || min_lr < 0 || min_lr > max_lr)
    bad("min_lr", "must be finite, >= 0 and <= lr");
  if (cycle < 1) bad("cycle", "must be >= 1");
  if (warmup < 0 || warmup >= cycle) bad("warmup", "must be >= 0 and < cycle");
}

double CosineSchedule::lr(std::int64_t step) const {
  const std::int64_t s = step < 0 ? 0 : step % cycle;
  if (s < warmup) return min_lr + (max_lr - min_lr) * static_cast<double>(s) / static_cast<double>(warmup);
  const double x = static_cast<double>(s - warmup) / static_cast<double>(cycle - warmup);
  return min_lr + (max_lr - min_lr) * 0.5 * (1.0 + std::cos(std::numbers::pi * x));
}

}  // namespace dmoe::train
