// Obstacles for the lane_change rule: what counts as one (static and stopped
// vehicles, slow bicycles, props), whether its footprint overlaps a lane's
// corridor (measured along the ego lane's centre line when there is a map),
// and the stopped vehicles that are a queue rather than an obstacle.
#include <cmath>

#include "camera_rule_state.h"

namespace dmoe::rules::detail {

using dataset::BoundingBox;
using dataset::BoxClass;

namespace {

bool obstacle_kind(const State& s, const BoundingBox& b, bool& dynamic) {
  const LaneChangeOptions& o = s.cfg.camera.lane_change;
  dynamic = false;
  if (b.cls == BoxClass::kTrafficSign) {
    for (const auto& p : o.prop_prefixes)
      if (b.type_id.compare(0, p.size(), p) == 0) return true;
    return false;
  }
  if (b.cls != BoxClass::kVehicle) return false;
  if (b.is_static_vehicle()) return true;
  const double v = finite_or(b.speed, 0.0);
  if (v < o.obstacle_max_speed) {
    dynamic = true;
    return true;
  }
  if (v < o.slow_speed)
    for (const auto& t : o.slow_base_types)
      if (b.base_type == t) return true;
  return false;
}

bool light_not_green(const State& s) {
  for (const BoundingBox& b : s.f.boxes)
    if (b.cls == BoxClass::kTrafficLight && b.affects_ego && b.light &&
        *b.light != dataset::TrafficLightState::kGreen)
      return true;
  return false;
}

// The obstacle centre's lateral offset from the ego lane centre and the lane
// heading there; a static obstacle's lane-based placement is cached per ego
// lane segment (it does not move).
void place_on_lane(State& s, const BoundingBox& b, double& lane_lat, double& lane_h) {
  const bool fixed = b.is_static_vehicle() || b.cls == BoxClass::kTrafficSign;
  if (!fixed || !s.placements) {
    lane_lat = s.lane_lateral(b.center.x(), b.center.y(), &lane_h);
    return;
  }
  CameraRuleEngine::Placement& pc = (*s.placements)[b.id];
  if (pc.seg == s.ego_hit.segment_ptr && pc.opposing == s.opposing && pc.cx == b.center.x() &&
      pc.cy == b.center.y()) {
    lane_lat = pc.lateral;
    lane_h = pc.heading;
    return;
  }
  bool on_lane = false;
  lane_lat = s.lane_lateral(b.center.x(), b.center.y(), &lane_h, &on_lane);
  // Cache only a lane-based placement (the ego-frame fallback changes as the ego moves).
  pc = on_lane ? CameraRuleEngine::Placement{b.center.x(), b.center.y(), s.ego_hit.segment_ptr,
                                             s.opposing,   lane_lat,     lane_h}
               : CameraRuleEngine::Placement{};
}

// Whether the actor's footprint reaches within corridor_half_width of the lane
// at lateral `centre` (relative to the ego lane centre).
bool in_corridor(State& s, const Actor& a, double centre) {
  const LaneChangeOptions& o = s.cfg.camera.lane_change;
  // Cheap prefilter in the frame of the ego lane's direction (the ego itself
  // may head 10-15 degrees off it during a lane change), with room for the
  // lane to curve (prefilter_curve_slack per metre ahead), then the lane
  // geometry near the obstacle.
  double approx = a.y + s.ego_lat - centre;
  if (s.have_lane) {
    const double r = s.heading_to_lane() * kRad;
    approx = a.x * std::sin(r) + a.y * std::cos(r) + s.ego_lat - centre;
  }
  if (std::fabs(approx) - a.half_w > o.corridor_half_width +
                                         o.prefilter_slack * s.cfg.camera.lane.lane_width +
                                         o.prefilter_curve_slack * std::fabs(a.x))
    return false;
  double lat = approx, half_w = a.half_w;
  if (s.have_lane && s.map) {
    Stopwatch sw(s.measure, s.timing.map_s);
    double lane_h = s.ego_yaw, lane_lat = 0;
    place_on_lane(s, *a.box, lane_lat, lane_h);
    lat = lane_lat - centre;
    // The footprint across the lane at the obstacle (on a curve the ego heading differs).
    const double ry = (finite_or(a.box->rotation.z(), 0.0) - lane_h) * kRad;
    half_w = std::fabs(a.box->extent.y() * std::cos(ry)) + std::fabs(a.box->extent.x() * std::sin(ry));
  }
  return !(std::fabs(lat) - half_w > o.corridor_half_width);
}

// A stopped dynamic vehicle waiting at a light that is not green or just before a junction.
bool in_queue(State& s, const Actor& a, const char** why) {
  const LaneChangeOptions& o = s.cfg.camera.lane_change;
  if (o.queue_light_not_green && light_not_green(s)) {
    if (why) *why = "queue_at_light";
    return true;
  }
  if (s.have_lane) {
    const auto j = s.junction_ahead(a.x + o.queue_junction_distance);
    if (j && *j - a.x <= o.queue_junction_distance) {
      if (why) *why = "queue_at_junction";
      return true;
    }
  }
  return false;
}

}  // namespace

const Actor* find_obstacle(State& s, double centre, double x_min, double x_max, bool queue_check,
                           const char** why) {
  const Actor* best = nullptr;
  for (const Actor& a : s.actors) {
    if (a.x < x_min || a.x > x_max) continue;
    bool dynamic = false;
    if (!obstacle_kind(s, *a.box, dynamic)) continue;
    if (!in_corridor(s, a, centre)) continue;
    if (queue_check && dynamic && in_queue(s, a, why)) continue;
    if (!best || a.x < best->x || (a.x == best->x && id_less(a.box->id, best->box->id))) best = &a;
  }
  return best;
}

}  // namespace dmoe::rules::detail
