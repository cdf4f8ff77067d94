// The versioned rules config (rules/config/rules_v1.yaml documents every key
// and its default). Loading and validation happen in ONE place: parse_* fills
// a RulesConfig (unknown keys and wrong types are errors), validate() checks
// every range and cross-field constraint; both throw
//   Error(ExitCode::kConfig = 78, <file>, <key path, e.g. "camera.lane.max_distance">, <why>).
// The config hash is sha256 of canonical_text(), the compact JSON of the
// validated values in a fixed key order — comments, key order and number
// spelling in the YAML do not change it.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/rules/rule_types.h"

namespace dmoe::rules {

inline constexpr int kRulesSchemaVersion = 1;

enum class FacingScore : std::uint8_t { kMargin, kRatio };

struct FacingOptions {
  FacingScore score = FacingScore::kMargin;
  double tie_epsilon = 1e-6;  // degrees (margin) or ratio units
  // Sensor names in tie-break order (every one of the six cameras once).
  std::vector<std::string> tie_order = {"CAM_FRONT_LEFT", "CAM_FRONT_RIGHT", "CAM_BACK_LEFT",
                                        "CAM_BACK_RIGHT", "CAM_BACK",        "CAM_FRONT"};
};

// "The front-side / rear-side camera of a side": a camera whose yaw relative to
// the ego lies on that side, in (front_min_yaw, 90) / (90, rear_max_yaw) degrees.
struct SideCameraOptions {
  double front_min_yaw = 10.0;  // clear of CAM_FRONT (0; FL/FR at +-55, bench2drive-format.md §3)
  double rear_max_yaw = 170.0;  // clear of CAM_BACK (180; BL/BR at +-110)
};

struct LaneOptions {
  double lane_width = 3.5;  // B2DVL CARLA_LANE_WIDTH (drivemoe-implementation.md §2.2)
  double max_distance = 2.5;
  double search_radius = 7.0;
  double heading_tolerance = 45.0;
  double opposite_angle = 120.0;  // B2DVL OPPOSITE_ANGLE_THRESHOLD
  // Neighbour lanes: a centre line within neighbour_max_along lane widths
  // along and neighbour_min_offset..neighbour_max_offset lane widths across.
  double neighbour_min_offset = 0.5;
  double neighbour_max_offset = 1.5;
  double neighbour_max_along = 1.0;
  // A point placed on the ego lane: the walk along it reaches projection_slack
  // lane widths past the point; a point beyond projection_max_distance lane
  // widths of the centre line, or more than projection_max_overshoot metres
  // past the walked ends, is placed in the ego frame instead.
  double projection_slack = 2.0;
  double projection_max_distance = 2.0;
  double projection_max_overshoot = 1.0;
};

struct JunctionTurnOptions {
  double extend_distance = 8.0;  // B2DVL JUNCTION_EXTEND_DISTANCE
  bool latch_in_junction = true;
  bool use_command_far = false;
  bool fire_without_map = true;
};

struct LaneChangeOptions {
  bool use_command = true;
  double command_min_heading = 1.0;  // the command counts once the ego heads this much (deg) that way
  double obstacle_distance = 40.0;
  double corridor_half_width = 1.5;
  // The cheap prefilter before the lane-based test: prefilter_slack lane widths
  // of extra room, plus prefilter_curve_slack metres per metre ahead (tan 15 deg).
  double prefilter_slack = 1.0;
  double prefilter_curve_slack = 0.27;
  double obstacle_max_speed = 0.5;
  std::vector<std::string> slow_base_types = {"bicycle"};
  double slow_speed = 4.0;
  std::vector<std::string> prop_prefixes = {"static.prop."};
  double queue_junction_distance = 10.0;
  bool queue_light_not_green = true;
  double target_lane_margin = 0.75;
  double node_max_behind = 1.0;      // (c) the near route node counts while at most this far behind the ego
  double return_clear_behind = 6.0;  // B2DVL LANE_CHANGE_PARKING_EXIT_BACK_DANGER_DISTANCE
  double return_clear_ahead = 40.0;
  double return_min_heading = 1.5;
  double return_min_rate = 0.1;
  bool occupy_opposing = true;
  bool continue_while_moving = true;  // a lane change in progress keeps its label until the ego settles
  double continue_min_heading = 3.0;  // ... while heading at least this much (deg) towards that side
};

struct MergeCutInOptions {
  std::vector<std::string> scenarios = {"HighwayCutIn",          "HighwayExit",
                                        "InterurbanActorFlow",   "InterurbanAdvancedActorFlow",
                                        "MergerIntoSlowTraffic", "MergerIntoSlowTrafficV2",
                                        "EnterActorFlow"};  // canonical XML types after validation
  double junction_ahead = 40.0;
  double junction_behind = 30.0;
  double location_ahead = 60.0;
  double search_radius = 15.0;
  double same_heading_tolerance = 60.0;
  double max_lateral = 7.5;    // B2DVL HIGHWAY_MEET y window
  double max_distance = 20.0;  // B2DVL HIGHWAY_MEET_MAX_DISTANCE
  double min_actor_speed = 1.0;
  double min_converge_angle = 3.0;
  double max_converge_angle = 90.0;    // ... and at most this much off the ego heading (not oncoming)
  double side_sample_distance = 10.0;  // the joining lane's side, this far before / after the meeting point
};

struct EmergencyVehicleOptions {
  double max_distance = 60.0;
  double min_speed = 3.0;
  bool require_approaching = true;
  double min_closing_speed = 0.5;
  double keep_while_beside = 10.0;
};

struct SmoothingOptions {
  int hold_frames = 0;
  int fill_gap_frames = 2;
  int min_run_frames = 1;
};

struct CameraRulesOptions {
  std::vector<RuleId> priority = {RuleId::kEmergencyVehicle, RuleId::kJunctionTurn, RuleId::kMergeCutIn,
                                  RuleId::kLaneChange};
  FacingOptions facing;
  SideCameraOptions side_camera;
  LaneOptions lane;
  JunctionTurnOptions junction_turn;
  LaneChangeOptions lane_change;
  MergeCutInOptions merge_cut_in;
  EmergencyVehicleOptions emergency_vehicle;
  SmoothingOptions smoothing;
};

struct ActivePartOptions {
  int pre_frames = 10;
  int post_frames = 10;
  bool no_trigger_whole_clip = true;  // "whole_clip" (true) | "none" (false)
  double hazard_distance = 20.0;
  double hazard_corridor_half_width = 2.25;  // B2DVL FRONT_Y_OFFSET
  double hazard_crossing_angle = 30.0;
  double traffic_control_distance = 30.0;
  // Triggers per class, indexed by Skill (NORMAL has none).
  std::array<std::vector<Trigger>, 7> triggers = {{
      {Trigger::kJunctionTurn, Trigger::kMergeCutIn, Trigger::kLaneChange},  // MERGING
      {Trigger::kClipStart, Trigger::kLaneChange},                           // PARKING_EXIT
      {Trigger::kLaneChange},                                                // OVERTAKING
      {Trigger::kHazardAhead, Trigger::kEmergencyVehicle},                   // EMERGENCY_BRAKE
      {Trigger::kEmergencyVehicle, Trigger::kHazardAhead, Trigger::kJunctionTurn,
       Trigger::kLaneChange},                          // GIVEWAY
      {Trigger::kTrafficControl, Trigger::kJunction},  // TRAFFIC_SIGN
      {},                                              // NORMAL
  }};
};

// Fallback label per scheme for an unknown scenario name or NoScenario.
struct SkillFallback {
  std::vector<std::string> b2d5 = {};  // ability names
  std::string drivemoe6 = "TRAFFIC_SIGN";
  std::string drivemoe7 = "NORMAL";
  std::string scenario13 = "TRAFFIC_SIGN";
  std::string scenario44 = "UNKNOWN";
};

struct SkillRulesOptions {
  ActivePartOptions active_part;
  SkillFallback fallback;
};

struct RulesConfig {
  int schema_version = kRulesSchemaVersion;
  std::string name = "rules_v1";
  CameraRulesOptions camera;
  SkillRulesOptions skills;

  std::string source = "<built-in rules_v1>";  // where it was read from (not hashed)

  // The built-in defaults: identical to rules/config/rules_v1.yaml (tested).
  static RulesConfig defaults();
  bool rule_enabled(RuleId r) const;
  int rule_rank(RuleId r) const;  // position in camera.priority; -1 when disabled
};

// Reads and validates a YAML config. Error(kNoInput) when the file is missing.
RulesConfig load_rules_config(const std::filesystem::path& path);
// Parses YAML text; `source` names it in errors. Keys absent from the text keep
// their defaults except schema_version, which is required.
RulesConfig parse_rules_config(std::string_view yaml_text, const std::string& source);
// The one validation routine (ranges, lists, cross-field rules); throws
// Error(kConfig, cfg.source, key, message). parse/load call it.
void validate(RulesConfig& cfg);

// Canonical JSON of every hashed value (fixed key order).
Json to_json(const RulesConfig& cfg);
std::string canonical_text(const RulesConfig& cfg);
std::string config_hash(const RulesConfig& cfg);  // sha256_hex(canonical_text(cfg))

}  // namespace dmoe::rules
