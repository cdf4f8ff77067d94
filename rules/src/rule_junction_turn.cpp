// Rule "junction_turn" (paper rule 1): turning left / right in (or within
// extend_distance of) a junction -> the front-side camera of that side
// (camera.junction_turn).
#include "camera_rule_state.h"

namespace dmoe::rules::detail {

using dataset::Command;

namespace {
bool is_turn(Command c) { return c == Command::kLeft || c == Command::kRight; }
}  // namespace

RuleOutcome rule_turn(State& s, Evidence& ev) {
  const JunctionTurnOptions& o = s.cfg.camera.junction_turn;
  Command cmd = s.f.command_near;
  if (!is_turn(cmd) && o.use_command_far) cmd = s.f.command_far;
  const bool in_j = s.have_lane && s.ego_hit.is_junction;
  int& latch = *s.latched_turn;
  if (!in_j) latch = 0;
  const char* reason = "turn_in_junction";
  if (!is_turn(cmd)) {
    // The near route node leaves the turn before the ego does: inside the junction, keep the last turn.
    if (!(o.latch_in_junction && in_j && latch != 0))
      return not_fired(RuleId::kJunctionTurn, "no_turn_command");
    cmd = latch < 0 ? Command::kLeft : Command::kRight;
    reason = "turn_in_junction_latched";
  }
  const int side = cmd == Command::kLeft ? -1 : 1;
  if (in_j) latch = side;
  if (s.have_lane) {
    std::optional<double> d;
    if (s.ego_hit.is_junction) d = 0.0;
    if (!d) d = s.junction_ahead(o.extend_distance);
    if (!d) d = s.junction_behind(o.extend_distance);
    if (!d) return not_fired(RuleId::kJunctionTurn, "not_in_junction");
    ev.distance = *d;
  } else {
    if (!o.fire_without_map) return not_fired(RuleId::kJunctionTurn, s.map ? "no_ego_lane" : "no_map");
    reason = s.map ? "turn_command_no_ego_lane" : "turn_command_no_map";
  }
  const auto label = side_among(s.cams, s.cfg.camera.side_camera, s.ego_yaw, side, false);
  if (!label) return not_fired(RuleId::kJunctionTurn, "no_side_camera");
  ev.side = side;
  ev.camera = "front_side";
  const dataset::Vec2 exit = s.to_ego(s.f.x_command_far, s.f.y_command_far);
  ev.x = exit.x();
  ev.y = exit.y();
  return {RuleId::kJunctionTurn, true, *label, reason};
}

}  // namespace dmoe::rules::detail
