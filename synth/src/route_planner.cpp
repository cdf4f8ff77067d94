#include "dmoe/synth/route_planner.h"

#include <cmath>
#include <limits>

#include "dmoe/core/error.h"

namespace dmoe::synth {

using dataset::Command;

std::vector<RouteNode> dense_plan(const RoutePath& path, const LateralProfile& prof,
                                  const std::vector<RouteLaneChange>& changes, double s_from, double spacing) {
  std::vector<RouteNode> out;
  for (double s = std::max(0.0, s_from); s <= path.length() + 1e-9; s += spacing) {
    RouteNode n;
    const Pose2 c = path.pose_at(s);
    n.p = c.p + prof.at(s) * right_vec(c.yaw);
    const Lane& lane = path.lane_ref(path.lane_index_at(s));
    if (lane.in_junction) {
      n.cmd = lane.turn == Turn::kLeft ? Command::kLeft : lane.turn == Turn::kRight ? Command::kRight : Command::kStraight;
    }
    for (const auto& ch : changes)
      if (s >= ch.s0 && s <= ch.s1) n.cmd = ch.direction < 0 ? Command::kChangeLaneLeft : Command::kChangeLaneRight;
    out.push_back(n);
  }
  return out;
}

std::vector<RouteNode> downsample_plan(const std::vector<RouteNode>& dense, double max_spacing) {
  std::vector<RouteNode> out;
  if (dense.empty()) return out;
  std::vector<bool> keep(dense.size(), false);
  keep.front() = keep.back() = true;
  double since = 0.0;
  for (std::size_t i = 1; i < dense.size(); ++i) {
    since += (dense[i].p - dense[i - 1].p).norm();
    if (dense[i].cmd != dense[i - 1].cmd) {
      keep[i - 1] = keep[i] = true;
      since = 0.0;
    } else if (since > max_spacing) {
      keep[i] = true;
      since = 0.0;
    }
  }
  for (std::size_t i = 0; i < dense.size(); ++i)
    if (keep[i]) out.push_back(dense[i]);
  return out;
}

const RouteNode& TcpRoutePlanner::run_step(const Vec2& gps) {
  if (route_.empty()) throw Error(ExitCode::kSoftware, "", "route", "empty route plan");
  if (route_.size() == 1) return route_.front();
  std::size_t to_pop = 0;
  double farthest = -std::numeric_limits<double>::infinity();
  double cumulative = 0.0;
  for (std::size_t i = 1; i < route_.size(); ++i) {
    if (cumulative > max_) break;
    cumulative += (route_[i].p - route_[i - 1].p).norm();
    const double d = (route_[i].p - gps).norm();
    if (d <= min_ && d > farthest) {
      farthest = d;
      to_pop = i;
    }
  }
  for (std::size_t k = 0; k < to_pop && route_.size() > 2; ++k) route_.pop_front();
  return route_[1];
}

const RouteNode& TcpRoutePlanner::after_next() const {
  if (route_.size() > 2) return route_[2];
  return route_.back();
}

}  // namespace dmoe::synth
