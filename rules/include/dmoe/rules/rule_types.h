// Vocabulary shared by the rule engines: camera labels (Vision router), the
// camera rules, the seven released skill classes (Action router) and the
// triggers of a scenario's active part.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <optional>
#include <string_view>

namespace dmoe::rules {

// One label per frame (drivemoe-implementation.md §2.1). The strings are the
// upstream file values; NULL = no critical view (trains as the back view).
enum class CameraLabel : std::uint8_t { kNull, kFrontLeft, kFrontRight, kBack, kBackLeft, kBackRight };
inline constexpr std::array<CameraLabel, 6> kAllCameraLabels = {
    CameraLabel::kNull, CameraLabel::kFrontLeft, CameraLabel::kFrontRight,
    CameraLabel::kBack, CameraLabel::kBackLeft,  CameraLabel::kBackRight};
const char* camera_label_name(CameraLabel l);  // "NULL", "CAM_FRONT_LEFT", ...
std::optional<CameraLabel> camera_label_from_name(std::string_view s);
// Upstream get_cam_id (§2.1): FL 0, FR 1, BACK 2 (NULL too), BL 3, BR 4.
int camera_training_id(CameraLabel l);

// The camera rules (paper appendix "Annotation for Router"; issue 4 rules 1-4).
enum class RuleId : std::uint8_t { kNone, kEmergencyVehicle, kJunctionTurn, kMergeCutIn, kLaneChange };
inline constexpr std::array<RuleId, 4> kAllRules = {RuleId::kEmergencyVehicle, RuleId::kJunctionTurn,
                                                    RuleId::kMergeCutIn, RuleId::kLaneChange};
const char* rule_name(
    RuleId r);  // "none", "emergency_vehicle", "junction_turn", "merge_cut_in", "lane_change"
std::optional<RuleId> rule_from_name(std::string_view s);

// The seven released per-frame skill classes with their upstream ids
// (get_scenario_id, drivemoe-implementation.md §3.1).
enum class Skill : std::uint8_t {
  kMerging = 0,
  kParkingExit = 1,
  kOvertaking = 2,
  kEmergencyBrake = 3,
  kGiveway = 4,
  kTrafficSign = 5,
  kNormal = 6,
};
inline constexpr std::array<Skill, 7> kAllSkills = {
    Skill::kMerging, Skill::kParkingExit, Skill::kOvertaking, Skill::kEmergencyBrake,
    Skill::kGiveway, Skill::kTrafficSign, Skill::kNormal};
const char* skill_name(Skill s);  // "MERGING", "PARKING_EXIT", ..., "NORMAL"
// Accepts every string of the §3.1 table (MERGING_HIGHWAY, GIVEWAY_HIGHWAY,
// TRAFFIC_LIGHT -> TRAFFIC_SIGN as get_scenario_id does, ...).
std::optional<Skill> skill_from_label(std::string_view s);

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
