// Rule "lane_change" (paper rule 2): (a) the route's lane-change command,
// (b) an obstacle ahead in the ego lane, (c) the ego not in the route's target
// lane, (d) a lane change in progress -> the rear-side camera of that side
// into a same-direction lane, the front-side camera when the opposing lane is
// involved (camera.lane_change).
#include <cmath>

#include "camera_rule_state.h"

namespace dmoe::rules::detail {

using dataset::Command;
using dataset::Vec2;

namespace {

// The lane change found so far.
struct Change {
  int side = 0;
  const char* reason = nullptr;
  bool opposing = false;
  const char* dir = "unknown";
};

// The near route node in the ego frame (on the lane centre of the route).
struct RouteNode {
  Vec2 p;
  double off = 0;   // lateral offset, + right
  bool ok = false;  // usable: finite and not too far behind
};

// The direction of the neighbour lane on side `sd`, when known.
void set_dir(const State& s, Change& c, int sd, Evidence& ev) {
  const Neighbour& n = sd < 0 ? s.left : s.right_n;
  if (n.known && n.exists) {
    c.opposing = n.opposing;
    c.dir = c.opposing ? "opposing" : "same";
    if (n.key) ev.target_lane = n.key;
  }
}

// A lane change towards side `sd` (an ego in an opposing lane involves it).
void change_to(const State& s, Change& c, int sd, const char* reason, Evidence& ev) {
  c.side = sd;
  c.reason = reason;
  set_dir(s, c, sd, ev);
  if (s.opposing) c.opposing = true, c.dir = "opposing";
}

// The ego's offset to the route node shrinking (no lane to measure the heading against).
bool closing_on_node(const State& s, const RouteNode& node, const LaneChangeOptions& o) {
  return node.ok && s.prev_target_off && s.dt > 0 &&
         (std::fabs(*s.prev_target_off) - std::fabs(node.off)) / s.dt >= o.return_min_rate;
}

// (a) the route's lane-change command, once the ego steers that way (on a
// lane): a command the ego does not follow yet (before it starts, or while it
// waits for a gap) is no lane change, as for (c).
void by_command(const State& s, const LaneChangeOptions& o, Change& c, const char*& why, Evidence& ev) {
  const Command cmd = s.f.command_near;
  if (!o.use_command || (cmd != Command::kChangeLaneLeft && cmd != Command::kChangeLaneRight)) return;
  const int cside = cmd == Command::kChangeLaneLeft ? -1 : 1;
  if (s.have_lane && cside * s.heading_to_lane() < o.command_min_heading) {
    why = "lane_change_not_started";
    return;
  }
  change_to(s, c, cside, "change_lane_command", ev);
}

// (b) an obstacle ahead in the ego lane: bypass on the left when a left lane exists.
void by_obstacle(State& s, const LaneChangeOptions& o, Change& c, const char*& why, Evidence& ev) {
  const Actor* ob = find_obstacle(s, 0.0, 0.0, o.obstacle_distance, true, &why);
  if (!ob) return;
  const bool l = s.left.exists, r = s.right_n.exists;
  change_to(s, c, (l || !r) ? -1 : 1, "obstacle_ahead", ev);
  ev.actor_id = ob->box->id;
  ev.distance = ob->d;
  ev.x = ob->x;
  ev.y = ob->y;
}

// (c) the ego not in the route's target lane: the near route node more than
// half a lane plus a margin beside the ego. Returns the obstacle blocking the
// target lane, if any.
const Actor* by_target_lane(State& s, const LaneChangeOptions& o, const RouteNode& node, Change& c,
                            const char*& why, Evidence& ev) {
  const double w = s.cfg.camera.lane.lane_width;
  if (!node.ok || !(std::fabs(node.off) > 0.5 * w + o.target_lane_margin)) return nullptr;
  const int tside = node.off < 0 ? -1 : 1;
  ev.x = node.p.x();
  ev.y = node.p.y();
  const double centre = node.off + s.ego_lat;  // the target lane centre, relative to the ego lane centre
  const Actor* block = find_obstacle(s, centre, -o.return_clear_behind, o.return_clear_ahead, false, nullptr);
  // Moving towards the target lane: heading relative to the lane (map), or the
  // offset shrinking since the last frame (no map). An ego on no driving
  // lane of the map or beside its lane (e.g. a parking spot) counts as moving.
  bool moving = true;
  if (s.have_lane && std::fabs(s.ego_lat) <= 0.5 * w + o.target_lane_margin) {
    moving = tside * s.heading_to_lane() >= o.return_min_heading;
  } else if (!s.map && s.prev_target_off && s.dt > 0) {
    moving = closing_on_node(s, node, o);
  }
  if (!block && moving) {
    change_to(s, c, tside, "not_in_target_lane", ev);
  } else if (s.opposing && o.occupy_opposing) {
    c.side = -tside;  // the side the ego moved to
    c.reason = "occupying_opposing_lane";
    c.opposing = true;
    c.dir = "opposing";
    if (block) {
      ev.actor_id = block->box->id;
      ev.distance = block->d;
    }
  } else {
    why = block ? "target_lane_blocked" : "not_moving_to_target_lane";
  }
  return block;
}

// (d) a lane change in progress (hysteresis): the trigger that started it
// ends before the ego has arrived (the obstacle leaves the ego lane as the
// ego crosses the lane boundary, the command moves on, the route node comes
// within the margin). Keep the last frame's lane change while the ego still
// heads towards its side relative to the lane (no lane: while it closes on
// the route node and is still more than target_lane_margin away from it).
std::optional<RuleOutcome> in_progress(State& s, const LaneChangeOptions& o, const RouteNode& node,
                                       Evidence& ev) {
  const CameraRuleEngine::LaneChangeMemory* prev = s.lane_change_prev;
  if (!o.continue_while_moving || !prev || !prev->fired || prev->side == 0) return std::nullopt;
  const bool moving = s.have_lane ? prev->side * s.heading_to_lane() >= o.continue_min_heading
                                  : closing_on_node(s, node, o) && std::fabs(node.off) > o.target_lane_margin;
  if (!moving) return std::nullopt;
  s.lane_change_now = *prev;
  ev.side = prev->side;
  ev.direction = prev->direction;
  ev.camera = prev->opposing ? "front_side" : "rear_side";
  ev.target_lane = prev->target_lane;
  ev.actor_id.clear();
  ev.distance.reset();
  return RuleOutcome{RuleId::kLaneChange, true, prev->label, "lane_change_in_progress"};
}

}  // namespace

RuleOutcome rule_lane_change(State& s, Evidence& ev) {
  const LaneChangeOptions& o = s.cfg.camera.lane_change;
  Change c;
  const char* why = "no_lane_change";

  RouteNode node;
  node.p = s.to_ego(s.f.x_command_near, s.f.y_command_near);
  node.off = node.p.y();
  node.ok = std::isfinite(node.off) && node.p.x() > -o.node_max_behind;
  if (node.ok) s.target_off = node.off;

  by_command(s, o, c, why, ev);
  if (!c.reason) by_obstacle(s, o, c, why, ev);
  const Actor* block = c.reason ? nullptr : by_target_lane(s, o, node, c, why, ev);
  if (!c.reason)
    if (auto kept = in_progress(s, o, node, ev)) return *kept;
  if (!c.reason) {
    if (block) {
      ev.actor_id = block->box->id;
      ev.distance = block->d;
    }
    return not_fired(RuleId::kLaneChange, why);
  }
  const auto label = side_among(s.cams, s.cfg.camera.side_camera, s.ego_yaw, c.side, !c.opposing);
  ev.side = c.side;
  ev.direction = c.dir;
  ev.camera = c.opposing ? "front_side" : "rear_side";
  if (!label) return not_fired(RuleId::kLaneChange, "no_side_camera");
  s.lane_change_now = {true, c.side, *label, c.opposing, c.dir, ev.target_lane};
  return {RuleId::kLaneChange, true, *label, c.reason};
}

}  // namespace dmoe::rules::detail
