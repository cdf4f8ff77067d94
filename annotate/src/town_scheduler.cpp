#include "town_scheduler.h"

#include <algorithm>
#include <numeric>

namespace dmoe::annotate {

TownScheduler::TownScheduler(const std::vector<std::string>& towns, int workers) {
  order_.resize(towns.size());
  std::iota(order_.begin(), order_.end(), std::size_t{0});
  std::stable_sort(order_.begin(), order_.end(),
                   [&](std::size_t a, std::size_t b) { return towns[a] < towns[b]; });
  const std::size_t w = static_cast<std::size_t>(std::max(1, workers));
  runs_.resize(w);
  for (std::size_t k = 0; k < w; ++k) runs_[k] = {order_.size() * k / w, order_.size() * (k + 1) / w};
}

std::optional<std::size_t> TownScheduler::next(int worker) {
  std::lock_guard<std::mutex> lock(mu_);
  Run& own = runs_[static_cast<std::size_t>(worker) % runs_.size()];
  if (own.begin < own.end) return order_[own.begin++];
  Run* most = nullptr;
  for (Run& r : runs_)
    if (r.end > r.begin && (!most || r.end - r.begin > most->end - most->begin)) most = &r;
  if (!most) return std::nullopt;
  return order_[--most->end];
}

}  // namespace dmoe::annotate
