// Internal to dmoe_rules: the camera-rule engine's per-frame working state
// (CameraRuleEngine::State) and what the rule sources share: the frame's
// cameras, the actors in the ego frame, the ego lane and its neighbours, the
// rules' entry points. The public API is dmoe/rules/camera_rules.h.
//
//   camera_rules.cpp        the frame's cameras: facing / side camera (and the public wrappers)
//   camera_rule_engine.cpp  CameraRuleEngine: per frame, every rule in priority order; triggers
//   ego_lane.cpp            the ego pose, actors, ego lane, neighbours; lane-relative placement
//   rule_emergency.cpp      emergency_vehicle
//   rule_junction_turn.cpp  junction_turn
//   rule_merge.cpp          merge_cut_in (merge_lane.cpp: the joining-lane search on the map)
//   rule_lane_change.cpp    lane_change (obstacles.cpp: obstacles in a lane corridor)
//   active_part.cpp         the active-part detectors that are not camera rules
//   smoothing.cpp           apply_smoothing
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/dataset/lane_index.h"
#include "dmoe/rules/camera_rules.h"

namespace dmoe::rules {
namespace detail {

inline constexpr double kRad = std::numbers::pi / 180.0;
// Seconds per anno frame: Bench2Drive frames are 10 Hz (bench2drive-format.md §1.3).
inline constexpr double kFramePeriod = 0.1;

inline double wrap_deg(double a) { return dataset::LaneIndex::wrap_deg(a); }
inline double finite_or(double v, double d) { return std::isfinite(v) ? v : d; }

// Numeric order of actor ids ("9" < "10"), then text: the tie-break among equidistant actors.
inline bool id_less(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return a.size() < b.size();
  return a < b;
}

// The six camera sensors of a frame, or the nominal rig when any is missing.
struct Cameras {
  std::array<const dataset::Sensor*, 6> s{};
  std::array<dataset::Sensor, 6> rig;  // filled on fallback
  bool fallback = false;

  explicit Cameras(const dataset::AnnoFrame& f);
};

// The camera facing a world point (camera.facing).
FacingResult facing_among(const Cameras& cams, const dataset::Vec3& p, const FacingOptions& o);
// The front-side (rear = false) or rear-side camera on side -1 (left) / +1 (right).
std::optional<CameraLabel> side_among(const Cameras& cams, const SideCameraOptions& o, double ego_yaw,
                                      int side, bool rear);

// Adds the scope's wall time to `acc` when on.
class Stopwatch {
 public:
  Stopwatch(bool on, double& acc) : on_(on), acc_(acc) {
    if (on_) t0_ = std::chrono::steady_clock::now();
  }
  ~Stopwatch() {
    if (on_) acc_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;

 private:
  bool on_;
  double& acc_;
  std::chrono::steady_clock::time_point t0_;
};

struct Actor {
  const dataset::BoundingBox* box;
  double x, y, d;  // ego frame (centre), distance
  double rel_yaw;  // actor yaw - ego yaw, deg in (-180, 180]
  double half_w;   // lateral half-extent of the footprint in the ego frame
};

struct Neighbour {
  bool exists = false;
  bool opposing = false;
  bool known = false;  // direction known (map or lane-id rule)
  std::optional<dataset::LaneKey> key;
};

}  // namespace detail

// Everything computed for one frame.
struct CameraRuleEngine::State {
  const RulesConfig& cfg;
  const MapContext* map;
  const dataset::AnnoFrame& f;
  detail::Cameras cams;
  EngineTiming& timing;
  bool measure;

  dataset::Vec2 ego_p{0, 0};
  double ego_z = 0, ego_yaw = 0, ego_speed = 0;
  dataset::Vec2 fwd{1, 0}, right{0, 1};
  std::vector<detail::Actor> actors;

  // Lane context.
  bool have_lane = false;
  dataset::LaneHit ego_hit;
  std::vector<dataset::LaneHit> hits;
  bool opposing = false;
  double ego_lat = 0;  // ego offset right of its lane centre (ego heading convention)
  detail::Neighbour left, right_n;
  std::optional<JunctionSearch> junction;
  double junction_ahead_limit = -1, junction_behind_limit = -1;
  dataset::LaneKey box_lane{};

  // Engine state carried across frames.
  MergeCache* merge_cache = nullptr;                   // merge lanes per junction path lane
  PlacementCache* placements = nullptr;                // static obstacles' lane offsets
  int* latched_turn = nullptr;                         // junction_turn latch
  std::optional<double> prev_target_off;               // lane_change (c): previous frame's node offset
  const LaneChangeMemory* lane_change_prev = nullptr;  // last frame's lane change
  LaneChangeMemory lane_change_now;                    // this frame's (for the next)
  double dt = detail::kFramePeriod;                    // seconds since that frame
  std::optional<double> target_off;                    // this frame's (for the next)

  State(const RulesConfig& c, const MapContext* m, const dataset::AnnoFrame& frame, EngineTiming& t,
        bool meas)
      : cfg(c), map(m), f(frame), cams(frame), timing(t), measure(meas) {}

  dataset::Vec2 to_ego(double wx, double wy) const {
    const dataset::Vec2 d(wx - ego_p.x(), wy - ego_p.y());
    return {d.dot(fwd), d.dot(right)};
  }

  // The walk to the junction ahead / behind, extended (and cached) to the given limits.
  const JunctionSearch* junction_search(double ahead, double behind);
  // Junction ahead / behind within the given limits.
  std::optional<double> junction_ahead(double limit);
  std::optional<double> junction_behind(double limit);

  // Lateral offset of a world point from the ego lane centre (+ right of the
  // ego heading), using the lane geometry near the point when the map has it;
  // `lane_heading` gets the lane direction there (ego heading convention).
  double lane_lateral(double wx, double wy, double* lane_heading = nullptr, bool* on_lane = nullptr) const;

  // The ego heading relative to its lane's driving direction (ego heading
  // convention: + towards the right), deg; 0 without a lane.
  double heading_to_lane() const {
    if (!have_lane) return 0.0;
    const double lane_h = opposing ? detail::wrap_deg(ego_hit.heading_deg + 180.0) : ego_hit.heading_deg;
    return detail::wrap_deg(ego_yaw - lane_h);
  }
};

namespace detail {

using State = CameraRuleEngine::State;

// The ego pose and the actors in the ego frame.
void compute_ego(State& s);
// The ego lane and its neighbours from the map (have_lane stays false without one).
void compute_lane(State& s);
// No map: neighbours from the ego's OpenDRIVE lane id.
void lane_from_ids(State& s);

inline RuleOutcome not_fired(RuleId r, const char* why) { return {r, false, CameraLabel::kNull, why}; }

// The rules (one file each).
RuleOutcome rule_emergency(State& s, Evidence& ev);
RuleOutcome rule_turn(State& s, Evidence& ev);
RuleOutcome rule_merge(State& s, bool merge_scenario, Evidence& ev);
RuleOutcome rule_lane_change(State& s, Evidence& ev);

// The merge_cut_in joining lane of a junction path lane (merge_lane.cpp).
CameraRuleEngine::MergeLane find_merge_lane(const State& s, const dataset::LaneSegment* path);

// The nearest obstacle whose footprint overlaps the corridor of the lane at
// lateral `centre` (relative to the ego lane centre) between x_min and x_max;
// with queue_check, stopped dynamic vehicles in a queue are skipped (and `why`
// says so).
const Actor* find_obstacle(State& s, double centre, double x_min, double x_max, bool queue_check,
                           const char** why);

// Active-part detectors that are not camera rules.
bool hazard_ahead(const State& s);
bool traffic_control(const State& s);

}  // namespace detail
}  // namespace dmoe::rules
