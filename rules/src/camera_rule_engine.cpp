// CameraRuleEngine: per frame, the ego and its lane, every enabled rule in
// priority order (the first that fires gives the label), the active-part
// triggers; finish() smooths the clip.
#include <algorithm>
#include <chrono>

#include "camera_rule_state.h"
#include "dmoe/dataset/scenario_types.h"

namespace dmoe::rules {
namespace {

using dataset::Command;
using State = CameraRuleEngine::State;

RuleOutcome run_rule(RuleId id, State& s, bool merge_scenario, Evidence& ev) {
  switch (id) {
    case RuleId::kEmergencyVehicle:
      return detail::rule_emergency(s, ev);
    case RuleId::kJunctionTurn:
      return detail::rule_turn(s, ev);
    case RuleId::kMergeCutIn:
      return detail::rule_merge(s, merge_scenario, ev);
    case RuleId::kLaneChange:
      return detail::rule_lane_change(s, ev);
    case RuleId::kNone:
      break;
  }
  return {};
}

// The active-part trigger of a camera rule.
Trigger trigger_of(RuleId id) {
  switch (id) {
    case RuleId::kEmergencyVehicle:
      return Trigger::kEmergencyVehicle;
    case RuleId::kJunctionTurn:
      return Trigger::kJunctionTurn;
    case RuleId::kMergeCutIn:
      return Trigger::kMergeCutIn;
    case RuleId::kLaneChange:
    case RuleId::kNone:  // never fires
      break;
  }
  return Trigger::kLaneChange;
}

// Every enabled rule, in priority order: all are recorded (and raise their
// trigger when they fire), the first that fires gives the raw label.
void evaluate_rules(State& s, bool merge_scenario, FrameResult& r) {
  std::array<Evidence, 4> evs;
  const auto& priority = s.cfg.camera.priority;
  for (std::size_t i = 0; i < priority.size(); ++i) {
    const RuleId id = priority[i];
    const RuleOutcome o = run_rule(id, s, merge_scenario, evs[i]);
    r.considered[r.considered_count++] = o;
    if (!o.fired) continue;
    r.triggers.set(static_cast<std::size_t>(trigger_of(id)));
    if (r.rule == RuleId::kNone) {
      r.rule = id;
      r.raw = o.label;
      r.reason = o.reason;
      r.evidence = std::move(evs[i]);
    }
  }
}

// The triggers that are not camera rules: junction membership (also recorded
// for the provenance), hazard ahead, traffic control, the clip's first frame.
void context_triggers(State& s, bool clip_start, FrameResult& r) {
  bool junction = false;
  if (s.have_lane) {
    const double ext = s.cfg.camera.junction_turn.extend_distance;
    junction = s.ego_hit.is_junction || s.junction_ahead(ext) || s.junction_behind(ext);
    r.in_junction = s.ego_hit.is_junction;
  } else {
    // No map: CARLA assigns LEFT/RIGHT/STRAIGHT only to route nodes at junctions.
    const Command c = s.f.command_near;
    junction = c == Command::kLeft || c == Command::kRight || c == Command::kStraight;
  }
  if (junction) r.triggers.set(static_cast<std::size_t>(Trigger::kJunction));
  if (detail::hazard_ahead(s)) r.triggers.set(static_cast<std::size_t>(Trigger::kHazardAhead));
  if (detail::traffic_control(s)) r.triggers.set(static_cast<std::size_t>(Trigger::kTrafficControl));
  if (clip_start) r.triggers.set(static_cast<std::size_t>(Trigger::kClipStart));
}

}  // namespace

CameraRuleEngine::CameraRuleEngine(const RulesConfig& config, const MapContext* map,
                                   std::string_view scenario, bool measure_time)
    : cfg_(config), map_(map), measure_(measure_time) {
  if (const auto c = dataset::canonical_scenario_type(scenario)) {
    const auto& list = cfg_.camera.merge_cut_in.scenarios;
    merge_scenario_ = std::find(list.begin(), list.end(), *c) != list.end();
  }
}

void CameraRuleEngine::opposing_without_map(State& s) {
  const std::int64_t road = s.f.ego().road_id, lane = s.f.ego().lane_id;
  const int sign = lane < 0 ? -1 : (lane > 0 ? 1 : 0);
  if (sign == 0) return;
  if (have_own_ && road == own_road_ && sign != own_sign_) {
    s.opposing = true;
  } else {
    own_road_ = road;
    own_sign_ = sign;
    have_own_ = true;
  }
}

void CameraRuleEngine::add(const dataset::AnnoFrame& frame) {
  FrameResult r;
  r.frame = frame.index >= 0 ? frame.index : static_cast<int>(results_.size());
  if (frame.boxes.empty()) {
    r.reason = "no_ego_box";
    lane_change_prev_ = {};
    results_.push_back(std::move(r));
    return;
  }
  const auto t0 = measure_ ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  const double map_before = timing_.map_s;
  State s(cfg_, map_, frame, timing_, measure_);
  s.merge_cache = &merge_cache_;
  s.placements = &placement_cache_;
  s.latched_turn = &latched_turn_;
  s.prev_target_off = prev_target_off_;
  s.lane_change_prev = &lane_change_prev_;
  if (!results_.empty()) s.dt = detail::kFramePeriod * std::max(1, r.frame - prev_index_);
  detail::compute_ego(s);
  detail::compute_lane(s);
  if (!s.have_lane) {
    detail::lane_from_ids(s);
    opposing_without_map(s);
  }
  r.map = s.have_lane;
  r.rig_fallback = s.cams.fallback;
  r.ego_lane = s.have_lane ? std::optional<dataset::LaneKey>(s.ego_hit.lane)
                           : std::optional<dataset::LaneKey>(s.box_lane);
  r.ego_opposing = s.opposing;

  evaluate_rules(s, merge_scenario_, r);
  r.label = r.raw;
  prev_target_off_ = s.target_off;
  lane_change_prev_ = s.lane_change_now;
  prev_index_ = r.frame;
  context_triggers(s, results_.empty(), r);

  if (measure_) {
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timing_.rules_s += total - (timing_.map_s - map_before);
  }
  results_.push_back(std::move(r));
}

std::vector<FrameResult> CameraRuleEngine::finish() {
  apply_smoothing(results_, cfg_.camera.smoothing);
  std::vector<FrameResult> out;
  out.swap(results_);
  have_own_ = false;
  latched_turn_ = 0;
  prev_target_off_.reset();
  lane_change_prev_ = {};
  merge_cache_.clear();
  placement_cache_.clear();
  return out;
}

std::vector<FrameResult> label_frames(const RulesConfig& config, const MapContext* map,
                                      std::string_view scenario,
                                      const std::vector<dataset::AnnoFrame>& frames) {
  CameraRuleEngine e(config, map, scenario);
  for (const auto& f : frames) e.add(f);
  return e.finish();
}

}  // namespace dmoe::rules
