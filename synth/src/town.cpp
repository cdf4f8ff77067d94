#include "dmoe/synth/town.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dmoe/core/error.h"
#include "synth_math.h"

namespace dmoe::synth {
namespace {
constexpr double kGridCell = 5.0;
std::int64_t cell_key(int cx, int cy) {
  const std::uint64_t k = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cx)) << 32) |
                          static_cast<std::uint64_t>(static_cast<std::uint32_t>(cy));
  return static_cast<std::int64_t>(k);
}
int cell_of(double v) { return static_cast<int>(std::floor(v / kGridCell)); }
}  // namespace

const char* marking_type_name(MarkingType t) {
  switch (t) {
    case MarkingType::kNone: return "NONE";
    case MarkingType::kBroken: return "Broken";
    case MarkingType::kSolid: return "Solid";
    case MarkingType::kSolidSolid: return "SolidSolid";
    case MarkingType::kCurb: return "Curb";
  }
  return "Other";
}

const char* marking_color_name(MarkingColor c) { return c == MarkingColor::kYellow ? "Yellow" : "White"; }

std::size_t Lane::index_at(double at) const {
  if (s.size() < 2 || at <= 0.0) return 0;
  if (at >= s.back()) return s.size() - 2;
  auto it = std::upper_bound(s.begin(), s.end(), at);
  return static_cast<std::size_t>(it - s.begin()) - 1;
}

Pose2 Lane::pose_at(double at) const {
  if (pts.empty()) return {};
  if (pts.size() == 1) return {pts[0], yaw[0]};
  const std::size_t i = index_at(at);
  const double seg = s[i + 1] - s[i];
  const double t = seg > 0 ? std::clamp((at - s[i]) / seg, 0.0, 1.0) : 0.0;
  Pose2 out;
  out.p = pts[i] + t * (pts[i + 1] - pts[i]);
  double dy = yaw[i + 1] - yaw[i];
  dy = wrap_pi(dy);
  out.yaw = yaw[i] + t * dy;
  return out;
}

const Lane* Town::find_lane(LaneKey k) const {
  auto it = index_.find(k);
  return it == index_.end() ? nullptr : &lanes[static_cast<std::size_t>(it->second)];
}

const Lane& Town::lane(LaneKey k) const {
  const Lane* l = find_lane(k);
  if (!l)
    throw Error(ExitCode::kSoftware, name, "lane",
                "no lane (" + std::to_string(k.road) + ", " + std::to_string(k.lane) + ")");
  return *l;
}

const Road* Town::find_road(int id) const {
  auto it = std::lower_bound(roads.begin(), roads.end(), id, [](const Road& r, int v) { return r.id < v; });
  return (it != roads.end() && it->id == id) ? &*it : nullptr;
}

void Town::finalize() {
  compute_conflicts();
  index_.clear();
  grid_.clear();
  std::sort(roads.begin(), roads.end(), [](const Road& a, const Road& b) { return a.id < b.id; });
  for (std::size_t i = 0; i < lanes.size(); ++i) index_[lanes[i].key] = static_cast<int>(i);
  const int stride = std::max(1, static_cast<int>(std::lround(1.0 / step)));
  for (std::size_t li = 0; li < lanes.size(); ++li) {
    const Lane& l = lanes[li];
    if (l.type != LaneType::kDriving) continue;
    const int n = static_cast<int>(l.pts.size());
    for (int i = 0; i < n; i += stride) {
      grid_[cell_key(cell_of(l.pts[i].x()), cell_of(l.pts[i].y()))].emplace_back(static_cast<int>(li), i);
    }
    if ((n - 1) % stride != 0)
      grid_[cell_key(cell_of(l.pts[n - 1].x()), cell_of(l.pts[n - 1].y()))].emplace_back(static_cast<int>(li),
                                                                                        n - 1);
  }
}

namespace {
// First point (in the order of a) where two polylines come within `thr`.
bool first_conflict(const Lane& a, const Lane& b, double thr, double& sa, double& sb) {
  const std::size_t sa_step = std::max<std::size_t>(1, a.pts.size() / 200);
  const std::size_t sb_step = std::max<std::size_t>(1, b.pts.size() / 200);
  for (std::size_t i = 0; i < a.pts.size(); i += sa_step) {
    for (std::size_t j = 0; j < b.pts.size(); j += sb_step) {
      if ((a.pts[i] - b.pts[j]).squaredNorm() < thr * thr) {
        sa = a.s[i];
        sb = b.s[j];
        return true;
      }
    }
  }
  return false;
}
}  // namespace

void Town::compute_conflicts() {
  conflicts.clear();
  for (const Lane& a : lanes) {
    if (!a.in_junction || a.role != ConnectorRole::kNormal) continue;
    for (const Lane& b : lanes) {
      if (&a == &b || !b.in_junction || b.junction_id != a.junction_id || b.role != ConnectorRole::kNormal) continue;
      if (a.predecessors == b.predecessors) continue;  // same approach lane: queueing, not a conflict
      double sa = 0, sb = 0;
      const bool converge = a.successors == b.successors;
      if (converge) {
        sa = a.length();
        sb = b.length();
      } else if (!first_conflict(a, b, 0.5 * (a.width + b.width) * 0.9, sa, sb)) {
        continue;
      }
      conflicts[a.key].push_back({b.key, sa, sb});
    }
  }
}

std::optional<LaneHit> Town::nearest_lane(const Vec2& p, double max_distance) const {
  const int cx = cell_of(p.x()), cy = cell_of(p.y());
  const int max_ring = static_cast<int>(std::ceil(max_distance / kGridCell)) + 1;
  double best = std::numeric_limits<double>::infinity();
  int best_lane = -1, best_i = -1;
  for (int ring = 0; ring <= max_ring; ++ring) {
    for (int dx = -ring; dx <= ring; ++dx) {
      for (int dy = -ring; dy <= ring; ++dy) {
        if (std::max(std::abs(dx), std::abs(dy)) != ring) continue;
        auto it = grid_.find(cell_key(cx + dx, cy + dy));
        if (it == grid_.end()) continue;
        for (const auto& [li, i] : it->second) {
          const double d = (lanes[static_cast<std::size_t>(li)].pts[static_cast<std::size_t>(i)] - p).squaredNorm();
          if (d < best) {
            best = d;
            best_lane = li;
            best_i = i;
          }
        }
      }
    }
    // Everything in rings beyond `ring` is at least ring*cell away.
    if (best_lane >= 0 && std::sqrt(best) <= ring * kGridCell) break;
  }
  if (best_lane < 0) return std::nullopt;
  // Refine along the dense samples around the coarse hit.
  const Lane& l = lanes[static_cast<std::size_t>(best_lane)];
  const int stride = std::max(1, static_cast<int>(std::lround(1.0 / step)));
  const int lo = std::max(0, best_i - stride), hi = std::min(static_cast<int>(l.pts.size()) - 1, best_i + stride);
  for (int i = lo; i <= hi; ++i) {
    const double d = (l.pts[static_cast<std::size_t>(i)] - p).squaredNorm();
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  const double dist = std::sqrt(best);
  if (dist > max_distance) return std::nullopt;
  return LaneHit{l.key, l.s[static_cast<std::size_t>(best_i)], dist};
}

}  // namespace dmoe::synth
