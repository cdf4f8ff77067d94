#include "dmoe/synth/route_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dmoe/core/error.h"
#include "synth_math.h"

namespace dmoe::synth {

RoutePath::RoutePath(const Town& town, std::vector<LaneKey> lanes, double spacing)
    : lanes_(std::move(lanes)), spacing_(spacing) {
  if (lanes_.empty()) throw Error(ExitCode::kSoftware, town.name, "route", "empty lane list");
  const int stride = std::max(1, static_cast<int>(std::lround(spacing / town.step)));
  for (std::size_t k = 0; k < lanes_.size(); ++k) {
    const Lane& l = town.lane(lanes_[k]);
    if (k > 0) {
      const auto& succ = lane_ptrs_.back()->successors;
      if (std::find(succ.begin(), succ.end(), lanes_[k]) == succ.end())
        throw Error(ExitCode::kSoftware, town.name, "route",
                    "lane (" + std::to_string(lanes_[k].road) + "," + std::to_string(lanes_[k].lane) +
                        ") does not follow the previous lane");
    }
    lane_ptrs_.push_back(&l);
    begin_.push_back(s_.empty() ? 0.0 : s_.back());
    const int n = static_cast<int>(l.pts.size());
    for (int i = 0; i < n; i += stride) {
      if (i == 0 && !pts_.empty() && (pts_.back() - l.pts[0]).norm() < 1e-6) continue;
      const Vec2& q = l.pts[static_cast<std::size_t>(i)];
      const double s = pts_.empty() ? 0.0 : s_.back() + (q - pts_.back()).norm();
      pts_.push_back(q);
      yaw_.push_back(yaw_.empty() ? l.yaw[static_cast<std::size_t>(i)]
                                  : yaw_.back() + wrap_pi(l.yaw[static_cast<std::size_t>(i)] - yaw_.back()));
      s_.push_back(s);
    }
    if ((n - 1) % stride != 0) {
      const Vec2& q = l.pts.back();
      s_.push_back(s_.back() + (q - pts_.back()).norm());
      pts_.push_back(q);
      yaw_.push_back(yaw_.back() + wrap_pi(l.yaw.back() - yaw_.back()));
    }
  }
  begin_.push_back(s_.back());
}

int RoutePath::lane_index_at(double s) const {
  auto it = std::upper_bound(begin_.begin(), begin_.end() - 1, s);
  int i = static_cast<int>(it - begin_.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(lanes_.size()) - 1);
}

Pose2 RoutePath::pose_at(double s) const {
  if (pts_.size() < 2) return pts_.empty() ? Pose2{} : Pose2{pts_[0], yaw_[0]};
  if (s <= 0.0) return {pts_[0] + s * heading_vec(yaw_[0]), yaw_[0]};  // extrapolate before the start
  if (s >= s_.back()) return {pts_.back() + (s - s_.back()) * heading_vec(yaw_.back()), yaw_.back()};
  auto it = std::upper_bound(s_.begin(), s_.end(), s);
  const std::size_t i = static_cast<std::size_t>(it - s_.begin()) - 1;
  const double seg = s_[i + 1] - s_[i];
  const double t = seg > 0 ? (s - s_[i]) / seg : 0.0;
  return {pts_[i] + t * (pts_[i + 1] - pts_[i]), yaw_[i] + t * (yaw_[i + 1] - yaw_[i])};
}

double RoutePath::curvature_at(double s) const {
  const double h = 1.5;
  return wrap_pi(pose_at(s + h).yaw - pose_at(s - h).yaw) / (2.0 * h);
}

RoutePath::Projection RoutePath::project(const Vec2& p, double s_hint, double window) const {
  Projection best;
  if (pts_.size() < 2) return best;
  auto lo_it = std::lower_bound(s_.begin(), s_.end(), s_hint - window);
  auto hi_it = std::upper_bound(s_.begin(), s_.end(), s_hint + window);
  std::size_t lo = static_cast<std::size_t>(lo_it - s_.begin());
  std::size_t hi = static_cast<std::size_t>(hi_it - s_.begin());
  if (lo > 0) --lo;
  hi = std::min(hi, pts_.size() - 1);
  // Coarse pass over every 8th point, then the segments around the best one.
  constexpr std::size_t kStride = 8;
  std::size_t best_i = lo;
  double best_p2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = lo; i <= hi; i += kStride) {
    const double d2 = (pts_[i] - p).squaredNorm();
    if (d2 < best_p2) {
      best_p2 = d2;
      best_i = i;
    }
  }
  if ((hi - lo) % kStride != 0) {
    const double d2 = (pts_[hi] - p).squaredNorm();
    if (d2 < best_p2) best_i = hi;
  }
  const std::size_t rlo = std::min(best_i > lo + kStride ? best_i - kStride : lo, pts_.size() - 2);
  const std::size_t rhi = std::min(hi, best_i + kStride);
  double best_d2 = std::numeric_limits<double>::infinity();
  std::size_t seg = rlo;
  double seg_t = 0.0;
  for (std::size_t i = rlo; i < std::max(rhi, rlo + 1) && i + 1 < pts_.size(); ++i) {
    const Vec2 a = pts_[i], b = pts_[i + 1];
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d2 = (p - (a + t * ab)).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      seg = i;
      seg_t = t;
    }
  }
  {
    const Vec2 q = pts_[seg] + seg_t * (pts_[seg + 1] - pts_[seg]);
    best.s = s_[seg] + seg_t * (s_[seg + 1] - s_[seg]);
    const double yaw = yaw_[seg] + seg_t * (yaw_[seg + 1] - yaw_[seg]);
    best.d = (p - q).dot(right_vec(yaw));
    best.dist = std::sqrt(best_d2);
  }
  // Before the start / past the end: extend along the end tangents.
  if (best.s <= 1e-9) {
    const double along = (p - pts_[0]).dot(heading_vec(yaw_[0]));
    if (along < 0) {
      best.s = along;
      best.d = (p - pts_[0]).dot(right_vec(yaw_[0]));
      best.dist = std::abs(best.d);
    }
  } else if (best.s >= s_.back() - 1e-9) {
    const double along = (p - pts_.back()).dot(heading_vec(yaw_.back()));
    if (along > 0) {
      best.s = s_.back() + along;
      best.d = (p - pts_.back()).dot(right_vec(yaw_.back()));
      best.dist = std::abs(best.d);
    }
  }
  return best;
}

RoutePath::Projection RoutePath::project_global(const Vec2& p) const {
  return project(p, length() / 2.0, length() / 2.0 + 1.0);
}

double LateralProfile::at(double s) const {
  double d = d0_;
  for (const Tr& t : tr_) {
    if (s >= t.s1) {
      d = t.d1;
    } else if (s > t.s0) {
      return t.d0 + (t.d1 - t.d0) * smooth01((s - t.s0) / (t.s1 - t.s0));
    } else {
      break;
    }
  }
  return d;
}

void LateralProfile::add(double s0, double s1, double d_to) {
  const double from = at(s0);
  while (!tr_.empty() && tr_.back().s0 >= s0) tr_.pop_back();
  if (!tr_.empty() && tr_.back().s1 > s0) tr_.back().s1 = s0, tr_.back().d1 = from;
  tr_.push_back({s0, std::max(s1, s0 + 0.1), from, d_to});
}

bool LateralProfile::changing(double s) const {
  for (const Tr& t : tr_)
    if (s >= t.s0 && s < t.s1 && std::abs(t.d1 - t.d0) > 1e-6) return true;
  return false;
}

int LateralProfile::direction_at(double s) const {
  for (const Tr& t : tr_)
    if (s >= t.s0 && s < t.s1) return t.d1 < t.d0 ? -1 : (t.d1 > t.d0 ? 1 : 0);
  return 0;
}

Pose2 offset_pose(const RoutePath& path, const LateralProfile& prof, double s) {
  const Pose2 c = path.pose_at(s);
  const double d = prof.at(s);
  const Vec2 p = c.p + d * right_vec(c.yaw);
  // Heading of the offset line from a small central difference.
  const double h = 0.5;
  const Pose2 a = path.pose_at(s - h), b = path.pose_at(s + h);
  const Vec2 pa = a.p + prof.at(s - h) * right_vec(a.yaw), pb = b.p + prof.at(s + h) * right_vec(b.yaw);
  const Vec2 dv = pb - pa;
  const double yaw = dv.squaredNorm() > 1e-12 ? c.yaw + wrap_pi(std::atan2(dv.y(), dv.x()) - c.yaw) : c.yaw;
  return {p, yaw};
}

}  // namespace dmoe::synth
