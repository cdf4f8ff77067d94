#include "dmoe/shards/clip_samples.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dmoe/core/error.h"
#include "dmoe/dataset/geometry.h"

namespace dmoe::shards {
namespace {

constexpr double kPi = std::numbers::pi;

// DM window.py: psi = theta - pi/2, and 0 when theta is NaN.
double dm_psi(double theta) { return std::isnan(theta) ? 0.0 : theta - kPi / 2; }
// The theta that gives dm_psi(theta) through world_to_ego_2d (which maps NaN to -pi/2).
double dm_theta(double theta) { return std::isnan(theta) ? kPi / 2 : theta; }

double wrap_pi(double a) {
  if (!std::isfinite(a)) return 0.0;
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

float finite_or_zero(double v, int& nonfinite) {
  if (std::isfinite(v)) return static_cast<float>(v);
  ++nonfinite;
  return 0.0f;
}

}  // namespace

FrameState frame_state(const dataset::AnnoFrame& f) {
  FrameState s;
  s.index = f.index;
  const dataset::BoundingBox& ego = f.ego();
  s.x = ego.location.x();
  s.y = ego.location.y();
  s.theta = f.theta;
  s.speed = f.speed;
  for (int i = 0; i < 3; ++i) {
    s.acc[static_cast<std::size_t>(i)] = f.acceleration[i];
    s.angvel[static_cast<std::size_t>(i)] = f.angular_velocity[i];
    s.ego_extent[static_cast<std::size_t>(i)] = ego.extent[i];
  }
  s.cmd_far_x = f.x_command_far;
  s.cmd_far_y = f.y_command_far;
  s.command_far = static_cast<int>(f.command_far);
  s.command_near = static_cast<int>(f.command_near);
  s.actors.reserve(f.boxes.size());
  for (std::size_t i = 1; i < f.boxes.size(); ++i) {
    const dataset::BoundingBox& b = f.boxes[i];
    if (b.cls != dataset::BoxClass::kVehicle && b.cls != dataset::BoxClass::kWalker) continue;
    FrameState::Actor a;
    a.id = b.id;
    a.walker = b.cls == dataset::BoxClass::kWalker;
    a.cx = b.center.x();
    a.cy = b.center.y();
    a.hx = b.extent.x();
    a.hy = b.extent.y();
    a.yaw_deg = b.rotation.z();  // anno order [pitch, roll, yaw]
    s.actors.push_back(std::move(a));
  }
  std::sort(s.actors.begin(), s.actors.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return s;
}

long long samples_in_clip(long long frames, int horizon) { return std::max<long long>(0, frames - horizon); }
long long first_frame_needed(long long t) { return std::max<long long>(0, t - (kHistoryFrames - 1)); }
long long last_frame_needed(long long t, int horizon) { return t + horizon - 1; }

SampleArrays make_sample(std::span<const FrameState> frames, long long t, const SampleConfig& cfg) {
  const int H = cfg.horizon;
  if (frames.empty()) throw Error(ExitCode::kSoftware, "", "frames", "no frames");
  const long long base = frames.front().index;
  auto at = [&](long long k) -> const FrameState& {
    const long long i = k - base;
    if (i < 0 || i >= static_cast<long long>(frames.size()) || frames[static_cast<std::size_t>(i)].index != k)
      throw Error(ExitCode::kSoftware, "", "frames", "frame " + std::to_string(k) + " not loaded");
    return frames[static_cast<std::size_t>(i)];
  };
  SampleArrays s;
  s.frame = t;
  const FrameState& cur = at(t);
  const dataset::Vec2 origin(cur.x, cur.y);
  const double th = dm_theta(cur.theta);
  const double psi = dm_psi(cur.theta);
  auto to_ego = [&](double x, double y) { return dataset::world_to_ego_2d({x, y}, origin, th); };

  for (int j = 0; j < kHistoryFrames; ++j) {
    const long long k = std::max<long long>(0, t - (kHistoryFrames - 1) + j);
    s.history_frames[static_cast<std::size_t>(j)] = k;
    const FrameState& f = at(k);
    float* tok = s.state.data() + j * kStateDim;
    tok[0] = finite_or_zero(f.speed, s.nonfinite);
    for (int a = 0; a < 3; ++a) {
      tok[1 + a] = finite_or_zero(f.acc[static_cast<std::size_t>(a)], s.nonfinite);
      tok[4 + a] = finite_or_zero(f.angvel[static_cast<std::size_t>(a)], s.nonfinite);
    }
    tok[7] = static_cast<float>(wrap_pi(dm_psi(f.theta) - psi));
    const dataset::Vec2 c = to_ego(f.cmd_far_x, f.cmd_far_y);
    tok[8] = finite_or_zero(c.x(), s.nonfinite);
    tok[9] = finite_or_zero(c.y(), s.nonfinite);
  }
  s.nav = {s.state[(kHistoryFrames - 1) * kStateDim + 8], s.state[(kHistoryFrames - 1) * kStateDim + 9]};
  s.prev_front_frame = std::max<long long>(0, t - 1);

  s.traj.resize(static_cast<std::size_t>(2 * H));
  for (int h = 0; h < H; ++h) {
    const FrameState& f = at(t + h);
    const dataset::Vec2 p = to_ego(f.x, f.y);
    s.traj[static_cast<std::size_t>(2 * h)] = finite_or_zero(p.x(), s.nonfinite);
    s.traj[static_cast<std::size_t>(2 * h + 1)] = finite_or_zero(p.y(), s.nonfinite);
  }

  // Nearby actors at t.
  struct Near {
    double d;
    const FrameState::Actor* a;
  };
  std::vector<Near> near;
  for (const auto& a : cur.actors) {
    const double d = std::hypot(a.cx - cur.x, a.cy - cur.y);
    if (std::isfinite(d) && d <= cfg.box_radius) near.push_back({d, &a});
  }
  std::sort(near.begin(), near.end(), [](const Near& a, const Near& b) {
    if (a.d != b.d) return a.d < b.d;
    return a.a->id < b.a->id;
  });
  if (near.size() > static_cast<std::size_t>(std::max(0, cfg.max_boxes)))
    near.resize(static_cast<std::size_t>(std::max(0, cfg.max_boxes)));
  s.box_count = near.size();
  s.boxes.assign(s.box_count * static_cast<std::size_t>(H) * kBoxFields, 0.0f);
  for (std::size_t i = 0; i < near.size(); ++i) {
    s.box_ids.push_back(near[i].a->id);
    s.box_walker.push_back(near[i].a->walker ? 1 : 0);
    for (int h = 0; h < H; ++h) {
      const FrameState& f = at(t + h);
      auto it = std::lower_bound(f.actors.begin(), f.actors.end(), near[i].a->id,
                                 [](const FrameState::Actor& a, const std::string& id) { return a.id < id; });
      if (it == f.actors.end() || it->id != near[i].a->id) continue;
      float* b =
          s.boxes.data() + (i * static_cast<std::size_t>(H) + static_cast<std::size_t>(h)) * kBoxFields;
      const dataset::Vec2 c = to_ego(it->cx, it->cy);
      b[0] = finite_or_zero(c.x(), s.nonfinite);
      b[1] = finite_or_zero(c.y(), s.nonfinite);
      b[2] = finite_or_zero(it->hx, s.nonfinite);
      b[3] = finite_or_zero(it->hy, s.nonfinite);
      b[4] = static_cast<float>(wrap_pi(it->yaw_deg * kPi / 180.0 - psi));
      b[5] = 1.0f;
    }
  }
  return s;
}

}  // namespace dmoe::shards
