#include "dmoe/closed_loop/agent_timing.h"

#include <cmath>
#include <numbers>

#include "dmoe/core/error.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/image/jpeg_codec.h"

namespace dmoe::closed_loop {

AgentTiming::AgentTiming(TimingConfig c) : c_(std::move(c)) {}

bool AgentTiming::is_inference_tick(int tick) const {
  return tick >= c_.warmup_ticks && (tick - c_.warmup_ticks) % c_.inference_every == 0;
}

bool AgentTiming::needs_cameras(int tick) const {
  return is_inference_tick(tick) || is_inference_tick(tick - 1 - c_.history_index);
}

std::vector<int> AgentTiming::proprio_ticks(int tick) const {
  std::vector<int> out;
  if (!is_inference_tick(tick)) return out;
  for (int i : c_.proprio_indices) out.push_back(tick - (c_.queue_length - 1) + i);
  return out;
}

void AgentTiming::push(TickRecord r) {
  if (!queue_.empty() && r.tick != queue_.back().tick + 1)
    throw Error(ExitCode::kSoftware, "", "tick", "agent ticks must come one by one");
  queue_.push_back(std::move(r));
  while (static_cast<int>(queue_.size()) > c_.queue_length) queue_.pop_front();
}

std::vector<ProprioFrame> AgentTiming::proprio() const {
  std::vector<ProprioFrame> out;
  if (queue_.empty()) return out;
  const TickRecord& now = queue_.back();
  const int missing = c_.queue_length - static_cast<int>(queue_.size());
  for (int i : c_.proprio_indices) {
    const int k = i - missing;
    if (k < 0 || k >= static_cast<int>(queue_.size())) continue;
    const TickRecord& r = queue_[static_cast<std::size_t>(k)];
    ProprioFrame p;
    p.tick = r.tick;
    p.position = dataset::world_to_ego_2d(r.position, now.position, now.compass);
    p.heading = std::remainder(r.compass - now.compass, 2.0 * std::numbers::pi);
    p.speed = r.speed;
    out.push_back(p);
  }
  return out;
}

cv::Mat AgentTiming::history_front() const {
  const int k = static_cast<int>(queue_.size()) + c_.history_index;
  if (k < 0) return {};
  return queue_[static_cast<std::size_t>(k)].front;
}

cv::Mat reencode_jpeg(const cv::Mat& bgr, int quality) {
  thread_local image::JpegCodec codec;
  image::JpegEncode how;
  how.quality = quality;
  const std::string bytes = codec.encode(bgr, how);
  return codec.decode(bytes, "reencode");
}

}  // namespace dmoe::closed_loop
