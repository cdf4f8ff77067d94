#include "dmoe/eval_model/collision.h"

#include <array>
#include <cmath>

#include "dmoe/core/error.h"

namespace dmoe::eval_model {

namespace {

struct Corners {
  std::array<double, 4> x, y;
};

Corners corners(const OrientedBox& b) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  Corners k{};
  const double sl[4] = {1, 1, -1, -1}, sw[4] = {1, -1, -1, 1};
  for (int i = 0; i < 4; ++i) {
    const double lx = sl[i] * b.half_length, ly = sw[i] * b.half_width;
    k.x[static_cast<std::size_t>(i)] = b.x + c * lx - s * ly;
    k.y[static_cast<std::size_t>(i)] = b.y + s * lx + c * ly;
  }
  return k;
}

// True when the projections of both boxes on (ax, ay) are disjoint (or only touch).
bool separated(const Corners& a, const Corners& b, double ax, double ay) {
  double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
  for (std::size_t i = 0; i < 4; ++i) {
    const double pa = a.x[i] * ax + a.y[i] * ay, pb = b.x[i] * ax + b.y[i] * ay;
    amin = std::min(amin, pa);
    amax = std::max(amax, pa);
    bmin = std::min(bmin, pb);
    bmax = std::max(bmax, pb);
  }
  return amax <= bmin || bmax <= amin;
}

}  // namespace

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) {
  const Corners ca = corners(a), cb = corners(b);
  for (const double yaw : {a.yaw, b.yaw}) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    if (separated(ca, cb, c, s) || separated(ca, cb, -s, c)) return false;
  }
  return true;
}

std::vector<double> trajectory_headings(std::span<const float> traj) {
  const std::size_t h = traj.size() / 2;
  std::vector<double> yaw(h, 0.0);
  double last = 0.0;
  for (std::size_t i = 0; i < h; ++i) {
    const std::size_t from = i == 0 ? 0 : i - 1, to = i == 0 ? 1 : i;
    if (to < h) {
      const double dx = static_cast<double>(traj[2 * to]) - traj[2 * from];
      const double dy = static_cast<double>(traj[2 * to + 1]) - traj[2 * from + 1];
      if (std::hypot(dx, dy) >= kMinHeadingStep) last = std::atan2(dy, dx);
    }
    yaw[i] = last;
  }
  return yaw;
}

std::vector<bool> collisions_along(std::span<const float> traj, double ego_half_length, double ego_half_width,
                                   std::span<const float> boxes, std::size_t count) {
  const std::size_t h = traj.size() / 2;
  if (boxes.size() < count * h * kBoxFields)
    throw Error(ExitCode::kDataErr, "boxes.npy", "shape",
                std::to_string(boxes.size()) + " values for " + std::to_string(count) + " boxes of " +
                    std::to_string(h) + " steps");
  const std::vector<double> yaw = trajectory_headings(traj);
  std::vector<bool> hit(h, false);
  for (std::size_t s = 0; s < h; ++s) {
    const OrientedBox ego{traj[2 * s], traj[2 * s + 1], ego_half_length, ego_half_width, yaw[s]};
    for (std::size_t k = 0; k < count && !hit[s]; ++k) {
      const float* b = boxes.data() + (k * h + s) * kBoxFields;
      if (b[5] <= 0.5f) continue;
      hit[s] = boxes_overlap(ego, {b[0], b[1], b[2], b[3], b[4]});
    }
  }
  return hit;
}

}  // namespace dmoe::eval_model
