#include "dmoe/rules/rule_types.h"

namespace dmoe::rules {

const char* camera_label_name(CameraLabel l) {
  switch (l) {
    case CameraLabel::kNull:
      return "NULL";
    case CameraLabel::kFrontLeft:
      return "CAM_FRONT_LEFT";
    case CameraLabel::kFrontRight:
      return "CAM_FRONT_RIGHT";
    case CameraLabel::kBack:
      return "CAM_BACK";
    case CameraLabel::kBackLeft:
      return "CAM_BACK_LEFT";
    case CameraLabel::kBackRight:
      return "CAM_BACK_RIGHT";
  }
  return "NULL";
}

std::optional<CameraLabel> camera_label_from_name(std::string_view s) {
  for (CameraLabel l : kAllCameraLabels)
    if (s == camera_label_name(l)) return l;
  return std::nullopt;
}

int camera_training_id(CameraLabel l) {
  switch (l) {
    case CameraLabel::kFrontLeft:
      return 0;
    case CameraLabel::kFrontRight:
      return 1;
    case CameraLabel::kNull:
    case CameraLabel::kBack:
      return 2;
    case CameraLabel::kBackLeft:
      return 3;
    case CameraLabel::kBackRight:
      return 4;
  }
  return 2;
}

const char* rule_name(RuleId r) {
  switch (r) {
    case RuleId::kNone:
      return "none";
    case RuleId::kEmergencyVehicle:
      return "emergency_vehicle";
    case RuleId::kJunctionTurn:
      return "junction_turn";
    case RuleId::kMergeCutIn:
      return "merge_cut_in";
    case RuleId::kLaneChange:
      return "lane_change";
  }
  return "none";
}

std::optional<RuleId> rule_from_name(std::string_view s) {
  for (RuleId r : kAllRules)
    if (s == rule_name(r)) return r;
  return std::nullopt;
}

const char* skill_name(Skill s) {
  switch (s) {
    case Skill::kMerging:
      return "MERGING";
    case Skill::kParkingExit:
      return "PARKING_EXIT";
    case Skill::kOvertaking:
      return "OVERTAKING";
    case Skill::kEmergencyBrake:
      return "EMERGENCY_BRAKE";
    case Skill::kGiveway:
      return "GIVEWAY";
    case Skill::kTrafficSign:
      return "TRAFFIC_SIGN";
    case Skill::kNormal:
      return "NORMAL";
  }
  return "NORMAL";
}

std::optional<Skill> skill_from_label(std::string_view s) {
  // drivemoe-implementation.md §3.1 (get_scenario_id).
  if (s == "MERGING" || s == "MERGING_HIGHWAY" || s == "MERGING_JUNCTION") return Skill::kMerging;
  if (s == "PARKING_EXIT") return Skill::kParkingExit;
  if (s == "OVERTAKING") return Skill::kOvertaking;
  if (s == "EMERGENCY_BRAKE") return Skill::kEmergencyBrake;
  if (s == "GIVEWAY" || s == "GIVEWAY_HIGHWAY") return Skill::kGiveway;
  if (s == "TRAFFIC_SIGN" || s == "TRAFFIC_LIGHT") return Skill::kTrafficSign;
  if (s == "NORMAL") return Skill::kNormal;
  return std::nullopt;
}

const char* trigger_name(Trigger t) {
  switch (t) {
    case Trigger::kJunctionTurn:
      return "junction_turn";
    case Trigger::kMergeCutIn:
      return "merge_cut_in";
    case Trigger::kLaneChange:
      return "lane_change";
    case Trigger::kEmergencyVehicle:
      return "emergency_vehicle";
    case Trigger::kHazardAhead:
      return "hazard_ahead";
    case Trigger::kTrafficControl:
      return "traffic_control";
    case Trigger::kJunction:
      return "junction";
    case Trigger::kClipStart:
      return "clip_start";
  }
  return "junction";
}

std::optional<Trigger> trigger_from_name(std::string_view s) {
  for (std::size_t i = 0; i < kTriggerCount; ++i) {
    const auto t = static_cast<Trigger>(i);
    if (s == trigger_name(t)) return t;
  }
  return std::nullopt;
}

}  // namespace dmoe::rules
