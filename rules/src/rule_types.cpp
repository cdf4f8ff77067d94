#include "dmoe/rules/rule_types.h"

namespace dmoe::rules {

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
