#include "dmoe/rules/map_context.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dmoe::rules {
namespace {

using dataset::LaneSegment;
using dataset::MapPoint;

constexpr double kLinkTolerance = 1.0;  // m: a successor starts where its predecessor ends
constexpr double kLinkFallback = 5.0;   // m: else the nearest start of the linked lane, up to this

double dist(const MapPoint& a, const MapPoint& b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

bool junction_at(const LaneSegment& s, std::size_t i) {
  return i < s.is_junction.size() && s.is_junction[i] != 0;
}

}  // namespace

MapContext::MapContext(dataset::HdMap map, const dataset::LaneIndexOptions& options)
    : map_(std::make_unique<dataset::HdMap>(std::move(map))) {
  index_ = std::make_unique<dataset::LaneIndex>(*map_, options);
  for (const auto& road : map_->roads)
    for (const auto& lane : road.lanes)
      for (const auto& seg : lane.segments)
        if (seg.is_center() && !seg.points.empty()) links_[&seg].key = {road.id, lane.id};
  for (const auto& road : map_->roads)
    for (const auto& lane : road.lanes)
      for (const auto& seg : lane.segments) {
        if (!seg.is_center() || seg.points.empty()) continue;
        const MapPoint& end = seg.points.back();
        for (const dataset::LaneKey& k : seg.topology) {
          const dataset::Lane* next = map_->find_lane(k);
          if (!next) continue;
          const LaneSegment* best = nullptr;
          double best_d = std::numeric_limits<double>::infinity();
          std::vector<const LaneSegment*> close;
          for (const auto& t : next->segments) {
            if (!t.is_center() || t.points.empty() || &t == &seg) continue;
            const double d = dist(t.points.front(), end);
            if (d <= kLinkTolerance) close.push_back(&t);
            if (d < best_d) best_d = d, best = &t;
          }
          if (close.empty() && best && best_d <= kLinkFallback) close.push_back(best);
          for (const LaneSegment* t : close) {
            auto& nx = links_[&seg].next;
            if (std::find(nx.begin(), nx.end(), t) == nx.end()) nx.push_back(t);
            auto& pv = links_[t].prev;
            if (std::find(pv.begin(), pv.end(), &seg) == pv.end()) pv.push_back(&seg);
          }
        }
      }
}

MapContext::~MapContext() = default;

const std::vector<const LaneSegment*>& MapContext::successors(const LaneSegment* s) const {
  const auto it = links_.find(s);
  return it == links_.end() ? empty_ : it->second.next;
}

const std::vector<const LaneSegment*>& MapContext::predecessors(const LaneSegment* s) const {
  const auto it = links_.find(s);
  return it == links_.end() ? empty_ : it->second.prev;
}

dataset::LaneKey MapContext::key_of(const LaneSegment* s) const {
  const auto it = links_.find(s);
  return it == links_.end() ? dataset::LaneKey{} : it->second.key;
}

JunctionSearch MapContext::find_junction(const LaneSegment* seg, std::uint32_t edge, double t,
                                         double max_ahead, double max_behind) const {
  JunctionSearch out;
  if (!seg || seg->points.empty()) return out;
  const auto& P = seg->points;
  const std::size_t n = P.size();
  edge = std::min<std::uint32_t>(edge, static_cast<std::uint32_t>(n - 1));
  MapPoint start = P[edge];
  if (edge + 1 < n) {
    start.x = P[edge].x + t * (P[edge + 1].x - P[edge].x);
    start.y = P[edge].y + t * (P[edge + 1].y - P[edge].y);
  }
  const std::size_t nearest = (edge + 1 < n && t > 0.5) ? edge + 1 : edge;
  out.in_junction = junction_at(*seg, nearest);

  // Ahead: points edge+1 .. end, then the first successor's points from 1.
  {
    double d = 0;
    MapPoint prev = start;
    const LaneSegment* s = seg;
    std::size_t i = edge + 1;
    int hops = 0;
    while (d <= max_ahead && s) {
      for (; i < s->points.size(); ++i) {
        d += dist(prev, s->points[i]);
        prev = s->points[i];
        if (d > max_ahead) break;
        if (junction_at(*s, i)) {
          out.ahead = d;
          out.ahead_segment = s;
          out.ahead_point = s->points[i];
          break;
        }
      }
      if (out.ahead || d > max_ahead) break;
      const auto& nx = successors(s);
      if (nx.empty() || ++hops > 64) break;
      s = nx.front();
      i = 0;
    }
  }
  // Behind: points edge .. 0, then the first predecessor's points from the end.
  {
    double d = 0;
    MapPoint prev = start;
    const LaneSegment* s = seg;
    std::ptrdiff_t i = static_cast<std::ptrdiff_t>(edge);
    if (nearest == edge + 1) i = static_cast<std::ptrdiff_t>(edge);  // the start lies after P[edge]
    int hops = 0;
    while (d <= max_behind && s) {
      for (; i >= 0; --i) {
        const MapPoint& p = s->points[static_cast<std::size_t>(i)];
        d += dist(prev, p);
        prev = p;
        if (d > max_behind) break;
        if (junction_at(*s, static_cast<std::size_t>(i))) {
          out.behind = d;
          out.behind_segment = s;
          out.behind_point = p;
          break;
        }
      }
      if (out.behind || d > max_behind) break;
      const auto& pv = predecessors(s);
      if (pv.empty() || ++hops > 64) break;
      s = pv.front();
      i = static_cast<std::ptrdiff_t>(s->points.size()) - 1;
    }
  }
  if (out.in_junction) {
    out.ahead = 0.0;
    out.behind = 0.0;
    out.ahead_segment = out.behind_segment = seg;
    out.ahead_point = out.behind_point = start;
  }
  return out;
}

std::optional<LaneProjection> MapContext::project_along(const LaneSegment* seg, std::uint32_t edge, double qx,
                                                        double qy, double max_behind,
                                                        double max_ahead) const {
  if (!seg || seg->points.size() < 2) return std::nullopt;
  // The closest edge so far; lateral offset and heading are computed once, for
  // it, at the end. An edge whose start lies farther from the query than the
  // best distance plus the edge's length cannot be closer (triangle
  // inequality), so it is skipped without projecting.
  struct Best {
    const MapPoint* a = nullptr;
    const MapPoint* b = nullptr;
    double d = std::numeric_limits<double>::infinity();
    double t = 0, t_raw = 0, along_a = 0;
  } best;
  auto try_edge = [&](const MapPoint& a, const MapPoint& b, double len, double along_a) {
    const double ax = qx - a.x, ay = qy - a.y;
    const double reach = best.d + len;
    if (ax * ax + ay * ay > reach * reach) return;
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double l2 = dx * dx + dy * dy;
    if (l2 <= 0) return;
    const double t_raw = (ax * dx + ay * dy) / l2;
    const double t = std::clamp(t_raw, 0.0, 1.0);
    const double ex = qx - (a.x + t * dx), ey = qy - (a.y + t * dy);
    const double d = std::sqrt(ex * ex + ey * ey);
    if (d < best.d) best = {&a, &b, d, t, t_raw, along_a};
  };
  const std::size_t start = std::min<std::size_t>(edge, seg->points.size() - 1);
  // Ahead.
  {
    const LaneSegment* s = seg;
    std::size_t i = start;
    double along = 0;
    int hops = 0;
    while (s && along <= max_ahead) {
      for (; i + 1 < s->points.size() && along <= max_ahead; ++i) {
        const double len = dist(s->points[i], s->points[i + 1]);
        try_edge(s->points[i], s->points[i + 1], len, along);
        along += len;
      }
      if (along > max_ahead) break;
      const auto& nx = successors(s);
      if (nx.empty() || ++hops > 64) break;
      s = nx.front();
      i = 0;
    }
  }
  // Behind (edges walked backwards: along counts down from 0).
  {
    const LaneSegment* s = seg;
    std::size_t i = start;
    double along = 0;
    int hops = 0;
    while (s && along <= max_behind) {
      for (; i >= 1 && along <= max_behind; --i) {
        const double len = dist(s->points[i - 1], s->points[i]);
        try_edge(s->points[i - 1], s->points[i], len, -(along + len));
        along += len;
      }
      if (along > max_behind) break;
      const auto& pv = predecessors(s);
      if (pv.empty() || ++hops > 64) break;
      s = pv.front();
      i = s->points.empty() ? 0 : s->points.size() - 1;
    }
  }
  if (!best.a) return std::nullopt;
  const MapPoint& a = *best.a;
  const MapPoint& b = *best.b;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len = std::sqrt(dx * dx + dy * dy);
  const double ex = qx - (a.x + best.t * dx), ey = qy - (a.y + best.t * dy);
  return LaneProjection{best.d, (dx * ey - dy * ex) / len, best.along_a + best.t * len,
                        std::fabs(best.t_raw - best.t) * len,
                        std::atan2(dy, dx) * 180.0 / 3.14159265358979323846};
}

}  // namespace dmoe::rules
