// The road network of a synthetic town, OpenDRIVE/CARLA-like: roads made of
// lanes with (road_id, lane_id) ids (negative lane_id = right of the road's
// reference line, driving along it; positive = left, driving against it),
// lane centre lines sampled along the reference line at a fixed step (0.05 m
// by default, as Bench2Drive's HD maps: bench2drive-format.md §4), junction
// connector roads, successors, left/right neighbours, lane markings, traffic
// lights and signs with trigger volumes.
//
// World frame: CARLA (left-handed, x/y horizontal, z up, metres). Headings
// (yaw) are measured from +x towards +y, so an increasing yaw is a right turn.
// The "right" unit vector of heading h is (-sin h, cos h).
#pragma once

#include <Eigen/Core>
#include <compare>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/synth/scene.h"

namespace dmoe::synth {

using dataset::Mat3;
using dataset::Mat4;

struct LaneKey {
  int road = 0;
  int lane = 0;
  friend auto operator<=>(const LaneKey&, const LaneKey&) = default;
};

enum class LaneType : std::uint8_t { kDriving, kParking };

// carla.LaneMarkingType / LaneMarkingColor as str() prints them (bench2drive-format.md §4).
enum class MarkingType : std::uint8_t { kNone, kBroken, kSolid, kSolidSolid, kCurb };
enum class MarkingColor : std::uint8_t { kWhite, kYellow };
const char* marking_type_name(MarkingType t);    // "NONE", "Broken", "Solid", "SolidSolid", "Curb"
const char* marking_color_name(MarkingColor c);  // "White", "Yellow"

// Movement of a junction connector lane.
enum class Turn : std::uint8_t { kNone, kStraight, kLeft, kRight };
// Special connectors of a highway junction.
enum class ConnectorRole : std::uint8_t { kNormal, kMerge, kExit };

struct Pose2 {
  Vec2 p = Vec2::Zero();
  double yaw = 0.0;  // radians
};

inline Vec2 heading_vec(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }
inline Vec2 right_vec(double yaw) { return {-std::sin(yaw), std::cos(yaw)}; }

struct Lane {
  LaneKey key;
  LaneType type = LaneType::kDriving;
  double width = 3.5;
  bool in_junction = false;  // connector lanes of a junction (every point is_junction)
  int junction_id = -1;
  Turn turn = Turn::kNone;
  ConnectorRole role = ConnectorRole::kNormal;
  double speed_limit = 8.3;  // m/s

  // Centre line in the driving direction: points, headings (rad) and the
  // cumulative arc length of this centre line (s[0] = 0).
  std::vector<Vec2> pts;
  std::vector<double> yaw;
  std::vector<double> s;

  std::vector<LaneKey> successors, predecessors;
  std::optional<LaneKey> left, right;  // neighbours w.r.t. the driving direction
  MarkingType left_marking = MarkingType::kNone, right_marking = MarkingType::kNone;
  MarkingColor left_color = MarkingColor::kWhite, right_color = MarkingColor::kWhite;

  int priority = 0;       // junction connectors: lower yields to nothing, higher yields to lower
  int light_id = -1;      // traffic light stopping traffic at the end of this lane
  int stop_sign_id = -1;  // stop sign at the end of this lane

  double length() const { return s.empty() ? 0.0 : s.back(); }
  // Pose at arc length `at` (clamped to the lane), linear between samples.
  Pose2 pose_at(double at) const;
  std::size_t index_at(double at) const;  // sample index i with s[i] <= at < s[i+1]
};

struct Road {
  int id = 0;
  bool junction = false;
  int junction_id = -1;
  std::vector<int> lane_ids;  // in map order
};

// A trigger volume as the HD map stores it (bench2drive-format.md §4).
struct MapTriggerVolume {
  int road_id = 0;
  std::string type;  // "StopSign" | "TrafficLight"
  std::vector<Vec3> points;
  Vec3 parent_location = Vec3::Zero();
};

struct TrafficLightSpec {
  int index = 0;        // index in Town::lights
  int junction_id = -1;
  int group = 0;        // signal phase group within the junction
  Vec3 head = Vec3::Zero();  // light head (box centre), world
  double yaw_deg = 0.0;      // facing the approaching traffic
  std::vector<LaneKey> lanes;  // approach lanes stopped by this light (at their end)
  Vec3 trigger_location = Vec3::Zero();
  Vec3 trigger_extent = Vec3::Zero();  // half sizes
  double trigger_yaw_deg = 0.0;
  LaneKey own_lane;  // nearest driving lane (for road_id/lane_id)
};

// Signs with a trigger volume (stop, speed limits).
struct SignSpec {
  int index = 0;
  std::string type_id;  // "traffic.stop", "traffic.speed_limit.30", ...
  bool stop = false;
  Vec3 location = Vec3::Zero();
  double yaw_deg = 0.0;
  Vec3 extent = Vec3::Zero();
  Vec3 trigger_location = Vec3::Zero();
  Vec3 trigger_extent = Vec3::Zero();
  double trigger_yaw_deg = 0.0;
  std::vector<LaneKey> lanes;  // lanes whose end the sign governs (stop signs)
  LaneKey own_lane;
};

// Named places the scenarios use.
struct UrbanSite {  // 4-way signalised junction, 2+2 lanes per arm, parking on arm 0
  int junction_id = -1;
  double lane_width = 3.5;
  int arm_road[4] = {0, 0, 0, 0};  // arm k leaves the junction at heading base + k*90 deg
  // connector lane from arm a's inbound lanes: [a][0] straight (+1->-1), [a][1] straight (+2->-2),
  // [a][2] left (+1 -> arm a+1, -1), [a][3] right (+2 -> arm a+3, -2)
  LaneKey conn[4][4];
  int parking_arm = 0;  // arm whose outbound side has a parking lane (lane -3)
  int light[4] = {-1, -1, -1, -1};  // light of each arm's approach
};
struct TSite {  // T junction, 1+1 lanes, stop sign on the stem
  int junction_id = -1;
  double lane_width = 3.5;
  int east_road = 0, west_road = 0, stem_road = 0;  // arms leave the junction east (0), west (180), stem (90)
  LaneKey e_to_w, w_to_e, w_to_stem /*right*/, e_to_stem /*left*/, stem_to_e /*right*/, stem_to_w /*left*/;
  int stop_sign = -1;
};
struct HighwaySite {  // one-way 3-lane highway with an on-ramp merge and an exit ramp
  double lane_width = 3.6;
  int h1 = 0, h2 = 0, h3 = 0, ramp_in = 0, ramp_out = 0;
  int merge_junction = -1, exit_junction = -1;
  LaneKey merge_conn[3];  // h1 -k -> h2 -k
  LaneKey ramp_conn;      // ramp_in -1 -> h2 -3 (merge)
  LaneKey exit_through[3];
  LaneKey exit_conn;  // h2 -3 -> ramp_out -1
};

// Two connectors of one junction whose centre lines cross or converge.
struct ConflictSpec {
  LaneKey other;
  double s_self = 0.0;   // arc length of the conflict point on this connector
  double s_other = 0.0;  // ... and on the other one
};

struct LaneHit {
  LaneKey key;
  double s = 0.0;
  double distance = 0.0;
};

class Town {
 public:
  std::string name;
  double step = 0.05;  // centre-line sampling (m)
  std::vector<Lane> lanes;
  std::vector<Road> roads;  // sorted by id
  std::vector<TrafficLightSpec> lights;
  std::vector<SignSpec> signs;
  std::vector<MapTriggerVolume> trigger_volumes;
  UrbanSite urban;
  TSite tjunction;
  HighwaySite highway;
  StaticScene scene;  // ground, markings, stop-sign posts for the renderer
  std::map<LaneKey, std::vector<ConflictSpec>> conflicts;  // per connector (urban and T junctions)

  const Lane& lane(LaneKey k) const;  // throws Error(kSoftware) if absent
  const Lane* find_lane(LaneKey k) const;
  const Road* find_road(int id) const;

  // Nearest driving-lane centre point to `p` (CARLA map.get_waypoint with
  // project_to_road); nullopt when nothing lies within max_distance.
  std::optional<LaneHit> nearest_lane(const Vec2& p, double max_distance = 30.0) const;

  // Builds the spatial index and the junction conflicts; call once after the lanes are final.
  void finalize();

 private:
  void compute_conflicts();
  std::map<LaneKey, int> index_;
  // Uniform grid (cell kGridCell m) of (lane index, sample index) about every metre.
  std::unordered_map<std::int64_t, std::vector<std::pair<int, int>>> grid_;
};

// The towns this world knows ("Town01" ... "Town15" style names).
const std::vector<std::string>& town_names();
// Builds a town by name. `step` is the centre-line sampling (default 0.05 m as §4).
// Throws Error(kUsage) for an unknown name.
Town build_town(const std::string& name, double step = 0.05);

}  // namespace dmoe::synth
