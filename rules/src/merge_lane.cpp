// The merge_cut_in joining lane on the map: another same-direction junction
// lane near a junction path lane's ends that shares a successor (merge) or a
// predecessor (diverge) with it, and the side of the path it joins from. A
// function of the map only (the engine caches it per path lane).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "camera_rule_state.h"

namespace dmoe::rules::detail {

using dataset::LaneHit;
using dataset::LaneSegment;
using dataset::MapPoint;

namespace {

// Centre lines within `radius` of the start and of the end of `path`, each once.
std::vector<LaneHit> lanes_near_ends(const State& s, const LaneSegment* path, double radius) {
  Stopwatch sw(s.measure, s.timing.map_s);
  const MapPoint& a0 = path->points.front();
  std::vector<LaneHit> near = s.map->index().lanes_within(a0.x, a0.y, radius);
  for (LaneHit& h : s.map->index().lanes_within(path->points.back().x, path->points.back().y, radius)) {
    bool dup = false;
    for (const LaneHit& k : near) dup = dup || k.segment_ptr == h.segment_ptr;
    if (!dup) near.push_back(std::move(h));
  }
  return near;
}

bool shares_any(const std::vector<const LaneSegment*>& a, const std::vector<const LaneSegment*>& b) {
  bool any = false;
  for (const auto* x : a)
    for (const auto* y : b) any = any || x == y;
  return any;
}

// Heading of the polyline's edge starting at point i, deg.
double edge_heading(const std::vector<MapPoint>& v, std::size_t i) {
  return std::atan2(v[i + 1].y - v[i].y, v[i + 1].x - v[i].x) / kRad;
}

// The point about `distance` of arc from the end (from_end) or the start of a polyline.
std::size_t walk_back(const std::vector<MapPoint>& v, bool from_end, double distance) {
  double acc = 0;
  std::size_t i = from_end ? v.size() - 1 : 0;
  while (acc < distance) {
    const std::size_t nx = from_end ? (i == 0 ? 0 : i - 1) : std::min(i + 1, v.size() - 1);
    if (nx == i) break;
    acc += std::hypot(v[nx].x - v[i].x, v[nx].y - v[i].y);
    i = nx;
  }
  return i;
}

// Where the joining lane q lies relative to the path pp (-1 left, +1 right),
// `distance` before (merge) / after (diverge) the meeting point.
int joining_side(const std::vector<MapPoint>& q, const std::vector<MapPoint>& pp, bool merges,
                 double distance) {
  const std::size_t iq = walk_back(q, merges, distance), ip = walk_back(pp, merges, distance);
  const std::size_t ip2 = std::min(ip + 1, pp.size() - 1), ip1 = ip2 == ip ? (ip > 0 ? ip - 1 : ip) : ip;
  const double dx = pp[ip2].x - pp[ip1].x, dy = pp[ip2].y - pp[ip1].y;
  const double ex = q[iq].x - pp[ip].x, ey = q[iq].y - pp[ip].y;
  return (dx * ey - dy * ex) < 0 ? -1 : 1;
}

}  // namespace

CameraRuleEngine::MergeLane find_merge_lane(const State& s, const LaneSegment* path) {
  const MergeCutInOptions& o = s.cfg.camera.merge_cut_in;
  CameraRuleEngine::MergeLane ml;
  const auto& next = s.map->successors(path);
  const auto& prev = s.map->predecessors(path);
  const std::vector<LaneHit> near = lanes_near_ends(s, path, o.search_radius);
  const auto& pp = path->points;
  double best_d = std::numeric_limits<double>::infinity();
  for (const LaneHit& h : near) {
    const LaneSegment* seg = h.segment_ptr;
    if (seg == path || seg == s.ego_hit.segment_ptr || seg->points.size() < 2) continue;
    const bool merges = shares_any(s.map->successors(seg), next);
    const bool diverges = shares_any(s.map->predecessors(seg), prev);
    if (!merges && !diverges) continue;
    // Same direction where they meet: compare headings near the meeting end.
    const auto& q = seg->points;
    const std::size_t qa = merges ? q.size() - 2 : 0, pa = merges ? pp.size() - 2 : 0;
    const double hq = edge_heading(q, qa);
    const double hp = pp.size() >= 2 ? edge_heading(pp, pa) : hq;
    if (dataset::LaneIndex::heading_difference_deg(hq, hp) > o.same_heading_tolerance) continue;
    const MapPoint& m = merges ? q.back() : q.front();
    const MapPoint& pm = merges ? pp.back() : pp.front();
    const double d = std::hypot(m.x - pm.x, m.y - pm.y);
    if (d >= best_d) continue;
    best_d = d;
    ml.lane = seg;
    ml.merges = merges;
    ml.side = joining_side(q, pp, merges, o.side_sample_distance);
  }
  return ml;
}

}  // namespace dmoe::rules::detail
