// Rule "merge_cut_in" (paper rule 3, listed scenario types only): the side
// camera facing the merge location — where another same-direction lane joins
// or leaves the ego's path at the junction ahead / behind (map), else a
// converging vehicle beside the ego (camera.merge_cut_in).
#include <cmath>

#include "camera_rule_state.h"

namespace dmoe::rules::detail {

using dataset::BoundingBox;
using dataset::BoxClass;
using dataset::LaneSegment;
using dataset::Vec2;

namespace {

// The ego's path lane in the junction: the one it is on, else the first
// junction lane within junction_ahead, else the last within junction_behind.
const LaneSegment* junction_path(State& s, const MergeCutInOptions& o) {
  const JunctionSearch* j = s.junction_search(o.junction_ahead, o.junction_behind);
  if (j && j->in_junction) return s.ego_hit.segment_ptr;
  if (j && j->ahead && *j->ahead <= o.junction_ahead) return j->ahead_segment;
  if (j && j->behind && *j->behind <= o.junction_behind) return j->behind_segment;
  return nullptr;
}

CameraRuleEngine::MergeLane merge_lane_of(State& s, const LaneSegment* path) {
  if (s.merge_cache) {
    const auto it = s.merge_cache->find(path);
    if (it != s.merge_cache->end()) return it->second;
  }
  const CameraRuleEngine::MergeLane ml = find_merge_lane(s, path);
  if (s.merge_cache) (*s.merge_cache)[path] = ml;
  return ml;
}

// 1. The merge location on the map; nullopt (and `why`) when there is none in reach.
std::optional<RuleOutcome> merge_on_map(State& s, Evidence& ev, const char*& why) {
  const MergeCutInOptions& o = s.cfg.camera.merge_cut_in;
  const LaneSegment* path = junction_path(s, o);
  if (!path) {
    why = "no_junction_near";
    return std::nullopt;
  }
  const CameraRuleEngine::MergeLane ml = merge_lane_of(s, path);
  if (!ml.lane) {
    why = "no_joining_lane";
    return std::nullopt;
  }
  const dataset::MapPoint& m = ml.merges ? ml.lane->points.back() : ml.lane->points.front();
  const Vec2 loc = s.to_ego(m.x, m.y);
  const bool rear = loc.x() < 0;
  // Too far only when the ego is not yet on the junction lane (on it, it is merging now).
  const bool on_path = path == s.ego_hit.segment_ptr;
  if (!on_path && (rear ? -loc.x() > o.junction_behind : loc.x() > o.location_ahead)) {
    why = "merge_location_too_far";
    return std::nullopt;
  }
  const auto label = side_among(s.cams, s.cfg.camera.side_camera, s.ego_yaw, ml.side, rear);
  ev.merge_x = m.x;
  ev.merge_y = m.y;
  ev.x = loc.x();
  ev.y = loc.y();
  ev.distance = loc.norm();
  ev.side = ml.side;
  ev.camera = rear ? "rear_side" : "front_side";
  ev.target_lane = s.map->key_of(ml.lane);
  if (!label) return not_fired(RuleId::kMergeCutIn, "no_side_camera");
  return RuleOutcome{RuleId::kMergeCutIn, true, *label, ml.merges ? "merge_location" : "diverge_location"};
}

// 2. The nearest vehicle beside the ego (outside its lane) converging on the ego's line.
const Actor* converging_vehicle(const State& s, const MergeCutInOptions& o) {
  const double w = s.cfg.camera.lane.lane_width;
  const Actor* best = nullptr;
  for (const Actor& a : s.actors) {
    const BoundingBox& b = *a.box;
    if (b.cls != BoxClass::kVehicle || b.is_static_vehicle()) continue;
    if (finite_or(b.speed, 0.0) < o.min_actor_speed) continue;
    if (std::fabs(a.x) > o.max_distance) continue;
    const double lat = a.y + s.ego_lat;
    if (std::fabs(lat) <= 0.5 * w || std::fabs(lat) > o.max_lateral) continue;
    // Converging: heading towards the ego's line (left of ego heading when on the right).
    const bool converging = lat > 0 ? a.rel_yaw <= -o.min_converge_angle : a.rel_yaw >= o.min_converge_angle;
    if (!converging || std::fabs(a.rel_yaw) > o.max_converge_angle) continue;
    if (!best || a.d < best->d || (a.d == best->d && id_less(b.id, best->box->id))) best = &a;
  }
  return best;
}

// The side camera facing a world point (front-side ahead, rear-side behind).
RuleOutcome place(State& s, double wx, double wy, const char* reason, Evidence& ev) {
  const Vec2 e = s.to_ego(wx, wy);
  const int side = e.y() < 0 ? -1 : 1;
  const bool rear = e.x() < 0;
  const auto label = side_among(s.cams, s.cfg.camera.side_camera, s.ego_yaw, side, rear);
  ev.merge_x = wx;
  ev.merge_y = wy;
  ev.x = e.x();
  ev.y = e.y();
  ev.distance = e.norm();
  ev.side = side;
  ev.camera = rear ? "rear_side" : "front_side";
  if (!label) return not_fired(RuleId::kMergeCutIn, "no_side_camera");
  return {RuleId::kMergeCutIn, true, *label, reason};
}

}  // namespace

RuleOutcome rule_merge(State& s, bool merge_scenario, Evidence& ev) {
  if (!merge_scenario) return not_fired(RuleId::kMergeCutIn, "scenario_not_listed");
  const char* why = "no_merge_location";
  if (s.have_lane && s.map)
    if (auto fired = merge_on_map(s, ev, why)) return *fired;
  const Actor* best = converging_vehicle(s, s.cfg.camera.merge_cut_in);
  if (!best) return not_fired(RuleId::kMergeCutIn, why);
  ev.actor_id = best->box->id;
  return place(s, best->box->center.x(), best->box->center.y(), "converging_vehicle", ev);
}

}  // namespace dmoe::rules::detail
