// The ego of a frame: its pose, the actors in its frame, its lane and the
// neighbour lanes (map, else the OpenDRIVE lane id), the walk to the junction
// and the placement of a point relative to the ego lane.
#include <algorithm>
#include <cmath>
#include <limits>

#include "camera_rule_state.h"

namespace dmoe::rules {

using dataset::LaneHit;
using dataset::LaneIndex;
using dataset::Vec2;

const JunctionSearch* CameraRuleEngine::State::junction_search(double ahead, double behind) {
  if (!have_lane || !map) return nullptr;
  if (!junction || ahead > junction_ahead_limit || behind > junction_behind_limit) {
    detail::Stopwatch sw(measure, timing.map_s);
    const double a = std::max(ahead, junction_ahead_limit), b = std::max(behind, junction_behind_limit);
    junction = map->find_junction(ego_hit.segment_ptr, ego_hit.edge, ego_hit.t, a, b);
    junction_ahead_limit = a;
    junction_behind_limit = b;
  }
  return &*junction;
}

std::optional<double> CameraRuleEngine::State::junction_ahead(double limit) {
  const JunctionSearch* j = junction_search(limit, 0);
  if (!j || !j->ahead || *j->ahead > limit) return std::nullopt;
  return j->ahead;
}

std::optional<double> CameraRuleEngine::State::junction_behind(double limit) {
  const JunctionSearch* j = junction_search(0, limit);
  if (!j || !j->behind || *j->behind > limit) return std::nullopt;
  return j->behind;
}

double CameraRuleEngine::State::lane_lateral(double wx, double wy, double* lane_heading,
                                             bool* on_lane) const {
  const Vec2 e = to_ego(wx, wy);
  if (lane_heading) *lane_heading = ego_yaw;
  if (on_lane) *on_lane = false;
  if (have_lane && map) {
    const LaneOptions& o = cfg.camera.lane;
    const double slack = o.projection_slack * o.lane_width;
    const double ahead = std::max(0.0, opposing ? -e.x() : e.x()) + slack;
    const double behind = std::max(0.0, opposing ? e.x() : -e.x()) + slack;
    const auto pr = map->project_along(ego_hit.segment_ptr, ego_hit.edge, wx, wy, behind, ahead);
    if (pr && pr->overshoot < o.projection_max_overshoot &&
        pr->distance <= o.projection_max_distance * o.lane_width) {
      if (lane_heading)
        *lane_heading = opposing ? detail::wrap_deg(pr->heading_deg + 180.0) : pr->heading_deg;
      if (on_lane) *on_lane = true;
      return opposing ? -pr->lateral : pr->lateral;
    }
  }
  return e.y() + ego_lat;
}

namespace detail {
namespace {

// The heading-compatible lane within max_distance: the box's own lane first,
// else the nearest; else the nearest of any heading; nullptr when none.
const LaneHit* pick_ego_lane(const State& s, const LaneOptions& o) {
  const LaneHit* pick = nullptr;
  for (const LaneHit& h : s.hits) {
    if (h.distance > o.max_distance) break;  // sorted by distance
    if (LaneIndex::heading_difference_deg(h.heading_deg, s.ego_yaw) > o.heading_tolerance) continue;
    if (!pick) pick = &h;
    if (h.lane == s.box_lane) {
      pick = &h;
      break;
    }
  }
  if (!pick && !s.hits.empty() && s.hits.front().distance <= o.max_distance) pick = &s.hits.front();
  return pick;
}

// The lane centre beside the ego on `side` nearest to one lane width away.
Neighbour find_neighbour(const State& s, const LaneOptions& o, int side) {
  Neighbour n;
  double best = std::numeric_limits<double>::infinity();
  for (const LaneHit& h : s.hits) {
    if (h.segment_ptr == s.ego_hit.segment_ptr) continue;
    const Vec2 e = s.to_ego(h.x, h.y);
    const double lat = e.y() + s.ego_lat;
    if (std::fabs(e.x()) > o.neighbour_max_along * o.lane_width) continue;
    if (side * lat < o.neighbour_min_offset * o.lane_width ||
        side * lat > o.neighbour_max_offset * o.lane_width)
      continue;
    const double err = std::fabs(side * lat - o.lane_width);
    if (err < best) {
      best = err;
      n.exists = true;
      n.known = true;
      n.key = h.lane;
      n.opposing = LaneIndex::heading_difference_deg(h.heading_deg, s.ego_yaw) > o.opposite_angle;
    }
  }
  return n;
}

}  // namespace

void compute_ego(State& s) {
  const dataset::BoundingBox& ego = s.f.ego();
  s.ego_p = Vec2(ego.location.x(), ego.location.y());
  s.ego_z = ego.location.z();
  s.ego_yaw = wrap_deg(finite_or(ego.rotation.z(), 0.0));
  s.ego_speed = finite_or(s.f.speed, finite_or(ego.speed, 0.0));
  s.fwd = Vec2(std::cos(s.ego_yaw * kRad), std::sin(s.ego_yaw * kRad));
  s.right = Vec2(-s.fwd.y(), s.fwd.x());
  s.box_lane = {static_cast<std::int32_t>(ego.road_id), static_cast<std::int32_t>(ego.lane_id)};
  s.actors.clear();
  s.actors.reserve(s.f.boxes.size());
  for (std::size_t i = 1; i < s.f.boxes.size(); ++i) {
    const dataset::BoundingBox& b = s.f.boxes[i];
    if (b.cls == dataset::BoxClass::kEgoVehicle) continue;
    const dataset::Vec3& c = b.center;
    if (!std::isfinite(c.x()) || !std::isfinite(c.y())) continue;
    const Vec2 e = s.to_ego(c.x(), c.y());
    Actor a;
    a.box = &b;
    a.x = e.x();
    a.y = e.y();
    a.d = e.norm();
    a.rel_yaw = wrap_deg(finite_or(b.rotation.z(), 0.0) - s.ego_yaw);
    const double ry = a.rel_yaw * kRad;
    a.half_w = std::fabs(b.extent.y() * std::cos(ry)) + std::fabs(b.extent.x() * std::sin(ry));
    s.actors.push_back(a);
  }
}

void compute_lane(State& s) {
  if (!s.map) return;
  const LaneOptions& o = s.cfg.camera.lane;
  {
    Stopwatch sw(s.measure, s.timing.map_s);
    s.hits = s.map->index().lanes_within(s.ego_p.x(), s.ego_p.y(), o.search_radius);
  }
  const LaneHit* pick = pick_ego_lane(s, o);
  if (!pick) return;
  s.have_lane = true;
  s.ego_hit = *pick;
  s.opposing = LaneIndex::heading_difference_deg(pick->heading_deg, s.ego_yaw) > o.opposite_angle;
  s.ego_lat = s.opposing ? -pick->lateral_offset : pick->lateral_offset;
  s.left = find_neighbour(s, o, -1);
  s.right_n = find_neighbour(s, o, 1);
}

// No map: neighbours from the ego's OpenDRIVE lane id (the left neighbour of
// lane ±1 across the reference line is the opposing lane).
void lane_from_ids(State& s) {
  const std::int64_t id = s.f.ego().lane_id;
  s.left = Neighbour{};
  s.right_n = Neighbour{};
  if (id == 0) return;
  s.left.known = s.right_n.known = true;
  s.left.exists = s.right_n.exists = true;  // unknown: assume a lane exists
  s.left.opposing = (id == 1 || id == -1);
  s.right_n.opposing = false;
}

}  // namespace detail
}  // namespace dmoe::rules
