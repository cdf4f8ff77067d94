// Vocabulary of the rule engines: the camera rules and the triggers of a
// scenario's active part, on top of the label vocabulary (camera labels,
// the seven released skill classes) of dmoe_labels.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <optional>
#include <string_view>

#include "dmoe/labels/camera_label.h"
#include "dmoe/labels/skill_classes.h"

namespace dmoe::rules {

// The label vocabulary is dmoe_labels' (dmoe/labels/camera_label.h,
// skill_classes.h); the rules' code uses these names of it unqualified.
using labels::CameraLabel;
using labels::kAllSkills;
using labels::Skill;
using labels::skill_name;

// The camera rules (paper appendix "Annotation for Router"; issue 4 rules 1-4).
enum class RuleId : std::uint8_t { kNone, kEmergencyVehicle, kJunctionTurn, kMergeCutIn, kLaneChange };
inline constexpr std::array<RuleId, 4> kAllRules = {RuleId::kEmergencyVehicle, RuleId::kJunctionTurn,
                                                    RuleId::kMergeCutIn, RuleId::kLaneChange};
const char* rule_name(
    RuleId r);  // "none", "emergency_vehicle", "junction_turn", "merge_cut_in", "lane_change"
std::optional<RuleId> rule_from_name(std::string_view s);

// Per-frame detectors that can open a scenario's active part (drivemoe7).
enum class Trigger : std::uint8_t {
  kJunctionTurn,
  kMergeCutIn,
  kLaneChange,
  kEmergencyVehicle,
  kHazardAhead,
  kTrafficControl,
  kJunction,
  kClipStart,
};
inline constexpr std::size_t kTriggerCount = 8;
const char* trigger_name(Trigger t);  // "junction_turn", ..., "clip_start"
std::optional<Trigger> trigger_from_name(std::string_view s);
using TriggerSet = std::bitset<kTriggerCount>;  // bit i = Trigger i

}  // namespace dmoe::rules
