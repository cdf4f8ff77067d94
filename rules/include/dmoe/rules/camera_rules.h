// The camera-view rule engine (Vision-router labels), per frame over a clip's
// anno frames in order, with the clip's HD map when there is one.
//
// Rules (paper appendix "Annotation for Router", drivemoe-implementation.md
// §2.2; thresholds and priority in rules/config/rules_v1.yaml):
//   emergency_vehicle  an ambulance / firetruck / police car (type_id) moving
//                      fast enough, close enough and approaching -> the camera
//                      facing it.
//   junction_turn      ego in (or within extend_distance of) a junction and the
//                      command LEFT/RIGHT -> the front-side camera of that side.
//   merge_cut_in       (listed scenario types only) the merge location — where
//                      another same-direction lane joins or leaves the ego's
//                      lane at the junction ahead/behind, else a converging
//                      vehicle beside the ego -> the side camera facing it
//                      (front-side when it is ahead, rear-side when behind).
//   lane_change        command CHANGELANELEFT/RIGHT, an obstacle ahead in the
//                      ego lane, or the near route node outside the ego lane
//                      -> rear-side camera of that side into a same-direction
//                      lane, front-side camera when the opposing lane is
//                      involved (entering it, driving in it, leaving it);
//                      a lane change in progress keeps its label while the ego
//                      still heads towards that side (continue_while_moving).
// Every rule is evaluated on every frame (the drivemoe7 active part needs
// them all); the label is the first rule in priority order that fires, NULL
// when none does. Then the smoothing of the config is applied.
//
// Cameras come from the frame's `sensors` (yaw and FOV): the camera facing a
// point is the one whose view holds it most centrally (camera.facing), the
// front-side / rear-side camera of a side is the camera on that side (sign of
// its yaw relative to the ego) ahead of / behind the lateral axis, within the
// yaw windows of camera.side_camera. CAM_FRONT
// is always an input and never a label: when it faces the point best, the rule
// does not fire. A frame without camera sensors falls back to the Bench2Drive
// rig (camera_rig.h, §3) and says so in its evidence.
//
// Without a map (degraded mode, recorded per frame as map=false): the ego lane
// and its neighbours come from the ego box's road_id / lane_id (OpenDRIVE:
// the left neighbour of lane ±1 is the opposing lane), "in a junction" is
// unknown (junction_turn fires on the command alone when fire_without_map),
// the ego counts as in the opposing lane when its lane_id changes sign on the
// same road_id, obstacles and route nodes are placed in the ego frame, and
// merge_cut_in uses converging vehicles only.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/dataset/hd_map.h"
#include "dmoe/rules/map_context.h"
#include "dmoe/rules/rule_types.h"
#include "dmoe/rules/rules_config.h"

namespace dmoe::rules {

// Why a rule fired or did not, as a short stable code (e.g. "fired:obstacle_ahead",
// "no_turn_command", "not_in_junction", "scenario_not_listed").
struct RuleOutcome {
  RuleId rule = RuleId::kNone;
  bool fired = false;
  CameraLabel label = CameraLabel::kNull;
  const char* reason = "";
};

// What the fired rule looked at. Fields not used by that rule stay unset.
struct Evidence {
  std::string actor_id;            // EV, obstacle or merging vehicle
  std::optional<double> distance;  // to the actor / merge location / junction, m
  std::optional<double> x, y;      // the faced point in the ego frame (x fwd, y right), m
  std::optional<double> bearing;   // of the faced point in the chosen camera, deg
  std::optional<dataset::LaneKey> target_lane;
  std::optional<double> merge_x, merge_y;  // merge location, world
  int side = 0;                            // -1 left, +1 right
  const char* direction = "";              // "same" | "opposing" | "unknown"
  const char* camera = "";                 // "facing" | "front_side" | "rear_side"
};

struct FrameResult {
  int frame = -1;                          // anno frame index
  CameraLabel raw = CameraLabel::kNull;    // first firing rule's label
  CameraLabel label = CameraLabel::kNull;  // after smoothing
  RuleId rule = RuleId::kNone;             // rule of `raw`
  const char* reason = "none";
  const char* smoothing = "";               // "", "hold", "fill_gap", "min_run"
  std::array<RuleOutcome, 4> considered{};  // every enabled rule, in priority order
  std::uint8_t considered_count = 0;
  Evidence evidence;
  TriggerSet triggers;  // active-part detectors that fired on this frame
  // Lane context.
  bool map = false;           // a map was used for this frame
  bool rig_fallback = false;  // no camera sensors: nominal rig used
  std::optional<dataset::LaneKey> ego_lane;
  bool in_junction = false;
  bool ego_opposing = false;
};

// Time spent in map queries vs the rest of the rules, seconds (when enabled).
struct EngineTiming {
  double map_s = 0;
  double rules_s = 0;
};

class CameraRuleEngine {
 public:
  // `map` may be null (degraded mode). `scenario` is the clip's scenario name
  // (any spelling canonical_scenario_type accepts). The config must outlive the engine.
  CameraRuleEngine(const RulesConfig& config, const MapContext* map, std::string_view scenario,
                   bool measure_time = false);

  // Evaluates one frame (call in clip order).
  void add(const dataset::AnnoFrame& frame);
  // Applies the smoothing and returns every frame's result (the engine is then empty).
  std::vector<FrameResult> finish();

  const EngineTiming& timing() const { return timing_; }
  std::size_t size() const { return results_.size(); }

  struct State;  // per-frame working state (implementation detail)
  struct MergeLane {
    const dataset::LaneSegment* lane = nullptr;  // nullptr: none
    bool merges = false;                         // joins (true) or leaves (false) the path
    int side = 0;                                // -1 left, +1 right of the path
  };
  using MergeCache = std::unordered_map<const dataset::LaneSegment*, MergeLane>;
  // Lane-relative placement of a static obstacle (parked vehicle, prop): it does
  // not move, so it is computed once per ego lane segment.
  struct Placement {
    double cx = 0, cy = 0;                      // the obstacle centre it was computed for
    const dataset::LaneSegment* seg = nullptr;  // the ego lane segment it was computed on
    bool opposing = false;
    double lateral = 0, heading = 0;
  };
  using PlacementCache = std::unordered_map<std::string, Placement>;
  // A frame's lane change (fired or in progress), carried to the next frame.
  struct LaneChangeMemory {
    bool fired = false;
    int side = 0;
    CameraLabel label = CameraLabel::kNull;
    bool opposing = false;
    const char* direction = "";
    std::optional<dataset::LaneKey> target_lane;
  };

 private:
  // No map: the ego counts as in the opposing lane when its lane_id changes sign on the same road_id.
  void opposing_without_map(State& s);

  const RulesConfig& cfg_;
  const MapContext* map_;
  bool merge_scenario_ = false;
  bool measure_ = false;
  // No-map opposing-lane tracking (lane_id sign on the current road).
  std::int64_t own_road_ = 0;
  int own_sign_ = 0;
  bool have_own_ = false;
  std::vector<FrameResult> results_;
  EngineTiming timing_;
  MergeCache merge_cache_;  // joining lane per junction path lane (a function of the map only)
  PlacementCache placement_cache_;
  int latched_turn_ = 0;                   // junction_turn latch: -1 left, +1 right, 0 none
  LaneChangeMemory lane_change_prev_;      // lane_change: the previous frame's outcome
  std::optional<double> prev_target_off_;  // lane_change (c): last frame's route-node offset
  int prev_index_ = 0;
};

// Convenience: every frame of a clip at once.
std::vector<FrameResult> label_frames(const RulesConfig& config, const MapContext* map,
                                      std::string_view scenario,
                                      const std::vector<dataset::AnnoFrame>& frames);

// The smoothing alone (camera.smoothing), on results whose `raw` is set.
void apply_smoothing(std::vector<FrameResult>& results, const SmoothingOptions& options);

// --- the camera geometry used by the rules (exposed for tests) ---
struct FacingResult {
  std::string_view camera;           // sensor name of the winner ("CAM_FRONT" possible)
  std::optional<CameraLabel> label;  // nullopt when the winner is CAM_FRONT
  double bearing = 0;                // in the winner, deg
  double score = 0;
};
// The camera facing a world point, from the frame's camera sensors.
FacingResult camera_facing(const dataset::AnnoFrame& frame, const dataset::Vec3& world_point,
                           const FacingOptions& options);
// Front-side (rear = false) or rear-side camera on side -1 (left) / +1 (right).
std::optional<CameraLabel> side_camera(const dataset::AnnoFrame& frame, int side, bool rear,
                                       const SideCameraOptions& options = {});

}  // namespace dmoe::rules
