// Each camera rule on hand-built frames (map + boxes + command), with ties,
// priorities, smoothing and the degraded no-map mode.
#include "dmoe/rules/camera_rules.h"

#include <gtest/gtest.h>

#include "rule_test_support.h"

namespace {

using dmoe::dataset::Command;
using dmoe::dataset::TrafficLightState;
using dmoe::rules::CameraLabel;
using dmoe::rules::FrameResult;
using dmoe::rules::RuleId;
using dmoe::rules::RulesConfig;
using namespace dmoe::rules::testing;

const RulesConfig& cfg() {
  static const RulesConfig c = RulesConfig::defaults();
  return c;
}

FrameResult one(const dmoe::dataset::AnnoFrame& f, const dmoe::rules::MapContext* map,
                const std::string& scenario = "Accident", const RulesConfig& c = cfg()) {
  auto rs = dmoe::rules::label_frames(c, map, scenario, {f});
  return rs.at(0);
}

const char* reason_of(const FrameResult& r, RuleId id) {
  for (std::size_t i = 0; i < r.considered_count; ++i)
    if (r.considered[i].rule == id) return r.considered[i].reason;
  return "?";
}

// ---------------------------------------------------------------- geometry

TEST(CameraGeometry, SideCamerasComeFromSensorYaws) {
  for (double yaw : {0.0, 37.0, -120.0, 179.0}) {
    const auto f = FrameBuilder(10, 20, yaw).build();
    EXPECT_EQ(dmoe::rules::side_camera(f, -1, false), CameraLabel::kFrontLeft) << yaw;
    EXPECT_EQ(dmoe::rules::side_camera(f, +1, false), CameraLabel::kFrontRight) << yaw;
    EXPECT_EQ(dmoe::rules::side_camera(f, -1, true), CameraLabel::kBackLeft) << yaw;
    EXPECT_EQ(dmoe::rules::side_camera(f, +1, true), CameraLabel::kBackRight) << yaw;
  }
  // A rig whose "CAM_FRONT_LEFT" is mounted looking right: the yaw decides, not the name.
  auto f = FrameBuilder(0, 0, 0).build();
  for (auto& s : f.sensors)
    if (s.name == "CAM_FRONT_LEFT") s.rotation.z() = 40.0;
  for (auto& s : f.sensors)
    if (s.name == "CAM_FRONT_RIGHT") s.rotation.z() = -40.0;
  EXPECT_EQ(dmoe::rules::side_camera(f, -1, false), CameraLabel::kFrontRight);
}

TEST(CameraGeometry, SideCameraYawWindowsComeFromTheConfig) {
  const auto f = FrameBuilder(0, 0, 0).build();
  dmoe::rules::SideCameraOptions o;
  o.front_min_yaw = 60.0;  // FL/FR are mounted at -/+55 degrees
  EXPECT_FALSE(dmoe::rules::side_camera(f, -1, false, o).has_value());
  EXPECT_EQ(dmoe::rules::side_camera(f, -1, true, o), CameraLabel::kBackLeft);
  o.rear_max_yaw = 100.0;  // BL/BR at -/+110
  EXPECT_FALSE(dmoe::rules::side_camera(f, +1, true, o).has_value());
  // The engine reads camera.side_camera: a turn without a front-side camera does not fire.
  auto map = junction_map();
  RulesConfig c = RulesConfig::defaults();
  c.camera.side_camera.front_min_yaw = 60.0;
  const auto r = one(FrameBuilder(105, 0, 0).command(Command::kRight), map.get(), "Accident", c);
  EXPECT_EQ(r.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(r, RuleId::kJunctionTurn), "no_side_camera");
}

TEST(CameraGeometry, FacingPicksTheMostCentralView) {
  const auto f = FrameBuilder(0, 0, 0).build();
  const auto& o = cfg().camera.facing;
  auto at = [&](double bearing_deg, double r = 20.0) {
    const double a = bearing_deg * M_PI / 180.0;
    return dmoe::rules::camera_facing(f, Vec3(r * std::cos(a), r * std::sin(a), 1.6), o);
  };
  EXPECT_EQ(at(0).camera, "CAM_FRONT");
  EXPECT_FALSE(at(0).label.has_value());
  EXPECT_EQ(at(-60).label, CameraLabel::kFrontLeft);
  EXPECT_EQ(at(60).label, CameraLabel::kFrontRight);
  EXPECT_EQ(at(-115).label, CameraLabel::kBackLeft);
  EXPECT_EQ(at(115).label, CameraLabel::kBackRight);
  EXPECT_EQ(at(180).label, CameraLabel::kBack);
  EXPECT_EQ(at(150).label, CameraLabel::kBack);  // margin: deep inside the 110-degree back view
}

TEST(CameraGeometry, TiesGoToTheTieOrder) {
  // A point on the bisector of FL (-55) and BL (-110), both 70-degree views:
  // equal margins; the camera mounts are 0.05 m apart in x so the bearings
  // differ by ~0.1 degree -> use a generous tie epsilon.
  const auto f = FrameBuilder(0, 0, 0).build();
  RulesConfig c = RulesConfig::defaults();
  c.camera.facing.tie_epsilon = 0.5;
  const double a = -82.5 * M_PI / 180.0;
  const Vec3 p(30 * std::cos(a), 30 * std::sin(a), 1.6);
  EXPECT_EQ(dmoe::rules::camera_facing(f, p, c.camera.facing).label, CameraLabel::kFrontLeft);
  c.camera.facing.tie_order = {"CAM_BACK_LEFT",  "CAM_FRONT_LEFT", "CAM_FRONT_RIGHT",
                               "CAM_BACK_RIGHT", "CAM_BACK",       "CAM_FRONT"};
  EXPECT_EQ(dmoe::rules::camera_facing(f, p, c.camera.facing).label, CameraLabel::kBackLeft);
}

// ---------------------------------------------------------------- defaults

TEST(CameraRules, PlainLaneFollowingIsNull) {
  auto map = two_way_road();
  const auto r =
      one(FrameBuilder(50, 0, 0).vehicle("7", 80, 0, 0, 8.0).vehicle("8", 60, -3.5, 180, 8.0), map.get());
  EXPECT_EQ(r.label, CameraLabel::kNull);
  EXPECT_EQ(r.rule, RuleId::kNone);
  EXPECT_TRUE(r.map);
  ASSERT_TRUE(r.ego_lane.has_value());
  EXPECT_EQ(r.ego_lane->road, 1);
  EXPECT_EQ(r.ego_lane->lane, -1);
  EXPECT_EQ(r.considered_count, 4);
  EXPECT_STREQ(reason_of(r, RuleId::kLaneChange), "no_lane_change");
  EXPECT_STREQ(reason_of(r, RuleId::kMergeCutIn), "scenario_not_listed");
  const auto n = one(FrameBuilder(50, 0, 0), nullptr);
  EXPECT_EQ(n.label, CameraLabel::kNull);
  EXPECT_FALSE(n.map);
}

// ---------------------------------------------------------------- junction turn

TEST(JunctionTurn, LeftAndRightInTheJunction) {
  auto map = junction_map();
  const auto l = one(FrameBuilder(103, -0.3, -10).command(Command::kLeft), map.get());
  EXPECT_EQ(l.label, CameraLabel::kFrontLeft);
  EXPECT_EQ(l.rule, RuleId::kJunctionTurn);
  EXPECT_TRUE(l.in_junction);
  EXPECT_EQ(l.evidence.side, -1);
  const auto r = one(FrameBuilder(105, 0, 0).command(Command::kRight), map.get());
  EXPECT_EQ(r.label, CameraLabel::kFrontRight);
}

TEST(JunctionTurn, ExtendDistanceBeforeTheJunction) {
  auto map = junction_map();
  const auto near = one(FrameBuilder(94, 0, 0).command(Command::kLeft), map.get());  // 6 m before
  EXPECT_EQ(near.label, CameraLabel::kFrontLeft);
  ASSERT_TRUE(near.evidence.distance.has_value());
  EXPECT_NEAR(*near.evidence.distance, 6.0, 0.6);
  const auto far = one(FrameBuilder(80, 0, 0).command(Command::kLeft), map.get());  // 20 m before
  EXPECT_EQ(far.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(far, RuleId::kJunctionTurn), "not_in_junction");
  const auto straight = one(FrameBuilder(105, 0, 0).command(Command::kStraight), map.get());
  EXPECT_EQ(straight.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(straight, RuleId::kJunctionTurn), "no_turn_command");
  // command_far only counts when configured.
  const auto f = FrameBuilder(105, 0, 0).command_far(Command::kLeft).build();
  EXPECT_EQ(one(f, map.get()).label, CameraLabel::kNull);
  RulesConfig c = RulesConfig::defaults();
  c.camera.junction_turn.use_command_far = true;
  EXPECT_EQ(one(f, map.get(), "Accident", c).label, CameraLabel::kFrontLeft);
}

TEST(JunctionTurn, NoMapFiresOnTheCommandAloneWhenConfigured) {
  const auto f = FrameBuilder(80, 0, 0).command(Command::kRight).build();
  const auto r = one(f, nullptr);
  EXPECT_EQ(r.label, CameraLabel::kFrontRight);
  EXPECT_STREQ(r.reason, "turn_command_no_map");
  RulesConfig c = RulesConfig::defaults();
  c.camera.junction_turn.fire_without_map = false;
  const auto n = one(f, nullptr, "Accident", c);
  EXPECT_EQ(n.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(n, RuleId::kJunctionTurn), "no_map");
}

// ---------------------------------------------------------------- lane change

// (The ego steers 4 degrees towards the side: the command counts once it
// heads camera.lane_change.command_min_heading that way.)
TEST(LaneChange, CommandIntoSameDirectionLaneIsRearSide) {
  auto map = two_lane_road();
  const auto r = one(FrameBuilder(50, 3.5, -4).command(Command::kChangeLaneLeft), map.get());
  EXPECT_EQ(r.label, CameraLabel::kBackLeft);
  EXPECT_STREQ(r.reason, "change_lane_command");
  EXPECT_STREQ(r.evidence.direction, "same");
  const auto s = one(FrameBuilder(50, 0, 4).command(Command::kChangeLaneRight), map.get());
  EXPECT_EQ(s.label, CameraLabel::kBackRight);
}

TEST(LaneChange, IntoTheOpposingLaneIsFrontSide) {
  auto map = two_way_road();
  const auto r = one(FrameBuilder(50, 0, -4).command(Command::kChangeLaneLeft), map.get());
  EXPECT_EQ(r.label, CameraLabel::kFrontLeft);
  EXPECT_STREQ(r.evidence.direction, "opposing");
}

TEST(LaneChange, ACommandTheEgoDoesNotFollowYetIsNoLaneChange) {
  auto map = two_lane_road();
  // Still straight in its lane (before it starts, or waiting for a gap): nothing.
  const auto w = one(FrameBuilder(50, 3.5, 0).command(Command::kChangeLaneLeft), map.get());
  EXPECT_EQ(w.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(w, RuleId::kLaneChange), "lane_change_not_started");
  // Steering the other way does not count either.
  EXPECT_EQ(one(FrameBuilder(50, 3.5, 3).command(Command::kChangeLaneLeft), map.get()).label,
            CameraLabel::kNull);
  // command_min_heading 0: the command alone fires (the paper's wording).
  RulesConfig c = RulesConfig::defaults();
  c.camera.lane_change.command_min_heading = 0.0;
  EXPECT_EQ(one(FrameBuilder(50, 3.5, 0).command(Command::kChangeLaneLeft), map.get(), "LaneChange", c).label,
            CameraLabel::kBackLeft);
  // Without a lane to measure the heading against, the command alone fires.
  EXPECT_EQ(one(FrameBuilder(50, 0, 0).lane_ids(7, -2).command(Command::kChangeLaneLeft), nullptr).label,
            CameraLabel::kBackLeft);
}

TEST(LaneChange, ALaneChangeInProgressKeepsItsLabelUntilTheEgoSettles) {
  auto map = two_lane_road();
  // Right lane (y = 3.5) to the left lane (y = 0): the command, then the
  // command gone while the ego still crosses (route node beside it, within the
  // margin), into the left lane, then straightening out.
  std::vector<dmoe::dataset::AnnoFrame> frames = {
      FrameBuilder(50, 3.4, -8, 8, 0).command(Command::kChangeLaneLeft),
      FrameBuilder(51, 2.4, -9, 8, 1).route_node(55, 0.2),
      FrameBuilder(52, 1.2, -7, 8, 2).route_node(56, 0.1),
      FrameBuilder(53, 0.5, -4, 8, 3).route_node(57, 0),
      FrameBuilder(54, 0.2, -2, 8, 4).route_node(58, 0),
      FrameBuilder(55, 0.1, -5, 8, 5).route_node(59, 0)};
  const auto rs = dmoe::rules::label_frames(cfg(), map.get(), "LaneChange", frames);
  EXPECT_STREQ(rs[0].reason, "change_lane_command");
  for (int i = 1; i <= 3; ++i) {
    EXPECT_EQ(rs[static_cast<std::size_t>(i)].label, CameraLabel::kBackLeft) << i;
    EXPECT_STREQ(rs[static_cast<std::size_t>(i)].reason, "lane_change_in_progress") << i;
    EXPECT_EQ(rs[static_cast<std::size_t>(i)].evidence.side, -1) << i;
  }
  EXPECT_EQ(rs[2].ego_lane->lane, -1);  // crossed into the left lane
  // Heading within continue_min_heading of the lane: settled.
  EXPECT_EQ(rs[4].label, CameraLabel::kNull);
  // Settled once: heading left again later starts nothing by itself.
  EXPECT_EQ(rs[5].label, CameraLabel::kNull);
  // Off: the command frame only.
  RulesConfig c = RulesConfig::defaults();
  c.camera.lane_change.continue_while_moving = false;
  const auto off = dmoe::rules::label_frames(c, map.get(), "LaneChange", frames);
  EXPECT_EQ(off[0].label, CameraLabel::kBackLeft);
  EXPECT_EQ(off[1].label, CameraLabel::kNull);
  // No map: the lane change goes on while the ego closes on the route node.
  std::vector<dmoe::dataset::AnnoFrame> nm = {
      FrameBuilder(50, 3.5, -8, 8, 0).lane_ids(7, -2).command(Command::kChangeLaneLeft).route_node(54, 0),
      FrameBuilder(51, 2.5, -8, 8, 1).lane_ids(7, -2).route_node(55, 0),
      FrameBuilder(52, 1.5, -8, 8, 2).lane_ids(7, -1).route_node(56, 0),
      FrameBuilder(53, 1.5, 0, 8, 3).lane_ids(7, -1).route_node(57, 0)};
  const auto n = dmoe::rules::label_frames(cfg(), nullptr, "LaneChange", nm);
  EXPECT_EQ(n[1].label, CameraLabel::kBackLeft);
  EXPECT_STREQ(n[1].reason, "lane_change_in_progress");
  EXPECT_EQ(n[2].label, CameraLabel::kBackLeft);
  EXPECT_EQ(n[3].label, CameraLabel::kNull);  // no longer closing in
}

TEST(LaneChange, ObstacleAheadInTheEgoLane) {
  auto two_lane = two_lane_road();
  auto two_way = two_way_road();
  // A static (parked) vehicle 15 m ahead in the right lane of a one-way road: pass on the left, same
  // direction.
  const auto a =
      one(FrameBuilder(50, 3.5, 0).vehicle("9", 65, 3.5, 0, 0, "SM_Parked", "", true), two_lane.get());
  EXPECT_EQ(a.label, CameraLabel::kBackLeft);
  EXPECT_STREQ(a.reason, "obstacle_ahead");
  EXPECT_EQ(a.evidence.actor_id, "9");
  // Left lane: no left neighbour, pass on the right.
  const auto b = one(FrameBuilder(50, 0, 0).prop("5", 62, 0.5), two_lane.get());
  EXPECT_EQ(b.label, CameraLabel::kBackRight);
  // Two-way road: the bypass uses the opposing lane -> front-left.
  const auto c = one(FrameBuilder(50, 0, 0).vehicle("9", 70, 0.4, 0, 0.0), two_way.get());
  EXPECT_EQ(c.label, CameraLabel::kFrontLeft);
  EXPECT_STREQ(c.evidence.direction, "opposing");
  // A slow bicycle at the side of the lane is an obstacle, a moving car is not.
  EXPECT_EQ(one(FrameBuilder(50, 0, 0).vehicle("4", 62, 1.2, 0, 2.5, "vehicle.bh.crossbike", "bicycle"),
                two_way.get())
                .label,
            CameraLabel::kFrontLeft);
  EXPECT_EQ(one(FrameBuilder(50, 0, 0).vehicle("4", 62, 0, 0, 6.0), two_way.get()).label, CameraLabel::kNull);
  // Too far, or in the other lane.
  EXPECT_EQ(one(FrameBuilder(50, 0, 0).vehicle("9", 95, 0, 0, 0, "SM_Parked", "", true), two_way.get()).label,
            CameraLabel::kNull);
  EXPECT_EQ(one(FrameBuilder(50, 0, 0).vehicle("9", 60, -3.5, 180, 0.0), two_way.get()).label,
            CameraLabel::kNull);
  // Behind the ego: not ahead.
  EXPECT_EQ(one(FrameBuilder(50, 0, 0).prop("5", 45, 0), two_way.get()).label, CameraLabel::kNull);
  // The ego already steering 12 degrees off its lane (starting to bypass): the
  // cone 30 m ahead is 6 m to the right in the ego frame but still in the lane.
  const auto d = one(FrameBuilder(50, 3.0, -12).prop("5", 80, 3.5), two_lane.get());
  EXPECT_EQ(d.label, CameraLabel::kBackLeft);
  EXPECT_STREQ(d.reason, "obstacle_ahead");
}

TEST(LaneChange, QueuesAreNotObstacles) {
  auto map = junction_map();
  // A stopped car 4 m before the junction: a queue.
  const auto q = one(FrameBuilder(85, 0, 0).vehicle("9", 96, 0, 0, 0.0), map.get());
  EXPECT_EQ(q.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(q, RuleId::kLaneChange), "queue_at_junction");
  // Far from the junction but a red light affects the ego.
  auto road = two_way_road();
  const auto r =
      one(FrameBuilder(50, 0, 0).vehicle("9", 60, 0, 0, 0.0).light("3", 90, 2, TrafficLightState::kRed, true),
          road.get());
  EXPECT_EQ(r.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(r, RuleId::kLaneChange), "queue_at_light");
  // Green light: an obstacle again.
  EXPECT_EQ(one(FrameBuilder(50, 0, 0)
                    .vehicle("9", 60, 0, 0, 0.0)
                    .light("3", 90, 2, TrafficLightState::kGreen, true),
                road.get())
                .label,
            CameraLabel::kFrontLeft);
}

TEST(LaneChange, NotInTheTargetLaneAndTheReturn) {
  auto map = two_lane_road();
  // Ego in the left lane heading back right, route in the right lane, right lane clear -> rear-right.
  const auto a = one(FrameBuilder(50, 0, 4).route_node(54, 3.5), map.get());
  EXPECT_EQ(a.label, CameraLabel::kBackRight);
  EXPECT_STREQ(a.reason, "not_in_target_lane");
  // Not heading towards it (e.g. staying in the other lane): nothing.
  const auto s0 = one(FrameBuilder(50, 0, 0).route_node(54, 3.5), map.get());
  EXPECT_EQ(s0.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(s0, RuleId::kLaneChange), "not_moving_to_target_lane");
  // The obstacle still beside the ego in the target lane, or not yet passed: passing, NULL.
  const auto b =
      one(FrameBuilder(50, 0, 4).route_node(54, 3.5).vehicle("9", 49, 3.5, 0, 0, "SM", "", true), map.get());
  EXPECT_EQ(b.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(b, RuleId::kLaneChange), "target_lane_blocked");
  EXPECT_EQ(
      one(FrameBuilder(50, 0, 4).route_node(54, 3.5).vehicle("9", 75, 3.5, 0, 0, "SM", "", true), map.get())
          .label,
      CameraLabel::kNull);
  // Obstacle far enough behind: the return starts.
  EXPECT_EQ(
      one(FrameBuilder(50, 0, 4).route_node(54, 3.5).vehicle("9", 40, 3.5, 0, 0, "SM", "", true), map.get())
          .label,
      CameraLabel::kBackRight);
}

TEST(LaneChange, OccupyingAndLeavingTheOpposingLane) {
  auto map = two_way_road();
  // Ego in the opposing lane (y = -3.5, heading +x), own lane blocked beside it.
  const auto occ = one(FrameBuilder(50, -3.5, 0).route_node(54, 0).vehicle("9", 52, 0, 0, 0.0), map.get());
  EXPECT_TRUE(occ.ego_opposing);
  EXPECT_EQ(occ.label, CameraLabel::kFrontLeft);
  EXPECT_STREQ(occ.reason, "occupying_opposing_lane");
  // Own lane clear, heading back: return to the right through the front-right view.
  const auto ret = one(FrameBuilder(50, -3.5, 5).route_node(54, 0).vehicle("9", 30, 0, 0, 0.0), map.get());
  EXPECT_EQ(ret.label, CameraLabel::kFrontRight);
  EXPECT_STREQ(ret.reason, "not_in_target_lane");
  // Clear but still driving straight in the opposing lane: front-left, as while passing.
  EXPECT_EQ(one(FrameBuilder(50, -3.5, 0).route_node(54, 0).vehicle("9", 30, 0, 0, 0.0), map.get()).label,
            CameraLabel::kFrontLeft);
}

TEST(LaneChange, NoMapUsesLaneIdsAndTheEgoFrame) {
  // Lane -1 of a two-way road: left neighbour is the opposing lane 1.
  const auto a = one(FrameBuilder(50, 0, 0).lane_ids(7, -1).vehicle("9", 62, 0.2, 0, 0.0), nullptr);
  EXPECT_EQ(a.label, CameraLabel::kFrontLeft);
  EXPECT_FALSE(a.map);
  // Lane -2: left neighbour -1 runs the same way.
  const auto b = one(FrameBuilder(50, 0, 0).lane_ids(7, -2).command(Command::kChangeLaneLeft), nullptr);
  EXPECT_EQ(b.label, CameraLabel::kBackLeft);
  // The lane id changes sign on the same road: the ego is in the opposing lane.
  // Back towards the route node (its offset shrinks): the return, front-right.
  std::vector<dmoe::dataset::AnnoFrame> frames = {
      FrameBuilder(50, 0, 0, 8, 0).lane_ids(7, -1),
      FrameBuilder(55, -3.5, 0, 8, 1).lane_ids(7, 1).route_node(59, 0),
      FrameBuilder(56, -3.3, 0, 8, 2).lane_ids(7, 1).route_node(60, 0)};
  const auto rs = dmoe::rules::label_frames(cfg(), nullptr, "AccidentTwoWays", frames);
  EXPECT_FALSE(rs[0].ego_opposing);
  EXPECT_TRUE(rs[1].ego_opposing);
  EXPECT_EQ(rs[1].label, CameraLabel::kFrontLeft);
  EXPECT_STREQ(rs[1].reason, "occupying_opposing_lane");
  EXPECT_EQ(rs[2].label, CameraLabel::kFrontRight);
  EXPECT_STREQ(rs[2].reason, "not_in_target_lane");
}

// ---------------------------------------------------------------- emergency vehicle

TEST(EmergencyVehicle, TheCameraFacingAnApproachingOne) {
  auto map = two_lane_road();
  // Ambulance 15 m behind-left, faster than the ego, same heading: approaching.
  const auto a =
      one(FrameBuilder(50, 3.5, 0, 8).vehicle("30", 36, -1.5, 0, 16, "vehicle.ford.ambulance", "van"),
          map.get(), "YieldToEmergencyVehicle");
  EXPECT_EQ(a.rule, RuleId::kEmergencyVehicle);
  EXPECT_EQ(a.label, CameraLabel::kBack);  // most central in the wide back view
  EXPECT_EQ(a.evidence.actor_id, "30");
  // Beside-left, about to pass.
  EXPECT_EQ(one(FrameBuilder(50, 3.5, 0, 8).vehicle("30", 47, -1.5, 0, 16, "vehicle.ford.ambulance", "van"),
                map.get())
                .label,
            CameraLabel::kBackLeft);
  // Beside-right.
  EXPECT_EQ(
      one(FrameBuilder(50, 0, 0, 8).vehicle("30", 47.5, 3.5, 0, 16, "vehicle.dodge.charger_police_2020"),
          map.get())
          .label,
      CameraLabel::kBackRight);
  // Crossing ahead-right in a junction, heading across the ego's path.
  EXPECT_EQ(
      one(FrameBuilder(50, 0, 0, 2).vehicle("30", 58, 12, -90, 12, "vehicle.carlamotors.firetruck", "truck"),
          map.get())
          .label,
      CameraLabel::kFrontRight);
}

TEST(EmergencyVehicle, StoppedMovingAwayTooFarOrInFront) {
  auto map = two_way_road();
  // The stopped police car of an Accident scenario.
  const auto s = one(FrameBuilder(50, 0, 0).vehicle("30", 40, 3, 0, 0.0, "vehicle.dodge.charger_police_2020"),
                     map.get());
  EXPECT_NE(s.rule, RuleId::kEmergencyVehicle);
  EXPECT_STREQ(reason_of(s, RuleId::kEmergencyVehicle), "too_slow");
  // Passed and driving away ahead.
  const auto away =
      one(FrameBuilder(50, 0, 0, 8).vehicle("30", 70, 0, 0, 16, "vehicle.ford.ambulance"), map.get());
  EXPECT_STREQ(reason_of(away, RuleId::kEmergencyVehicle), "not_approaching");
  // Still beside the ego while it passes: keeps firing.
  const auto beside =
      one(FrameBuilder(50, 0, 0, 8).vehicle("30", 55, 3.5, 0, 16, "vehicle.ford.ambulance"), map.get());
  EXPECT_EQ(beside.rule, RuleId::kEmergencyVehicle);
  EXPECT_EQ(beside.label, CameraLabel::kFrontRight);
  // Too far.
  const auto far =
      one(FrameBuilder(50, 0, 0, 8).vehicle("30", -20, 0, 0, 20, "vehicle.ford.ambulance"), map.get());
  EXPECT_STREQ(reason_of(far, RuleId::kEmergencyVehicle), "too_far");
  // Oncoming straight ahead: the front camera faces it, which is never a label.
  const auto front =
      one(FrameBuilder(50, 0, 0, 8).vehicle("30", 80, -3.5, 180, 15, "vehicle.ford.ambulance"), map.get());
  EXPECT_EQ(front.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(front, RuleId::kEmergencyVehicle), "in_front_view");
  // Not an emergency type.
  const auto car =
      one(FrameBuilder(50, 0, 0, 8).vehicle("30", 40, 3, 0, 16, "vehicle.tesla.model3"), map.get());
  EXPECT_STREQ(reason_of(car, RuleId::kEmergencyVehicle), "no_emergency_vehicle");
}

TEST(EmergencyVehicle, EquidistantTieGoesToTheLowerId) {
  const auto r = one(FrameBuilder(50, 0, 0, 8)
                         .vehicle("12", 48, -3.5, 0, 16, "vehicle.ford.ambulance")
                         .vehicle("11", 48, 3.5, 0, 16, "vehicle.ford.ambulance"),
                     nullptr);
  EXPECT_EQ(r.evidence.actor_id, "11");
  EXPECT_EQ(r.label, CameraLabel::kBackRight);
}

// ---------------------------------------------------------------- merge / cut-in

TEST(MergeCutIn, MergeLocationAheadThenBehind) {
  auto map = on_ramp_map();
  const auto ahead = one(FrameBuilder(90, 0, 0, 15), map.get(), "HighwayCutIn");
  EXPECT_EQ(ahead.rule, RuleId::kMergeCutIn);
  EXPECT_EQ(ahead.label, CameraLabel::kFrontRight);
  EXPECT_STREQ(ahead.reason, "merge_location");
  ASSERT_TRUE(ahead.evidence.merge_x.has_value());
  EXPECT_NEAR(*ahead.evidence.merge_x, 130.0, 0.6);
  const auto behind = one(FrameBuilder(140, 0, 0, 15), map.get(), "HighwayCutIn");
  EXPECT_EQ(behind.label, CameraLabel::kBackRight);
  // Far before the junction: nothing to merge yet.
  const auto early = one(FrameBuilder(20, 0, 0, 15), map.get(), "HighwayCutIn");
  EXPECT_EQ(early.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(early, RuleId::kMergeCutIn), "no_junction_near");
  // The same frame under a scenario that is not a merge: not fired.
  const auto other = one(FrameBuilder(90, 0, 0, 15), map.get(), "ParkingCutIn");
  EXPECT_STREQ(reason_of(other, RuleId::kMergeCutIn), "scenario_not_listed");
}

TEST(MergeCutIn, EgoOnTheRampSeesTheMainLineOnItsLeft) {
  auto map = on_ramp_map();
  // On the ramp connector heading to (130, 0): the main-line connector joins from the left.
  const double yaw = std::atan2(0 - 6, 130 - 100) * 180 / M_PI;
  const auto r = one(FrameBuilder(110, 4, yaw, 12), map.get(), "MergerIntoSlowTraffic");
  EXPECT_EQ(r.rule, RuleId::kMergeCutIn);
  EXPECT_TRUE(r.label == CameraLabel::kFrontLeft || r.label == CameraLabel::kBackLeft)
      << dmoe::labels::camera_label_name(r.label);
  EXPECT_EQ(r.evidence.side, -1);
}

TEST(MergeCutIn, NoMapUsesAConvergingVehicle) {
  // A car ahead-right heading left towards the ego's lane.
  const auto r = one(FrameBuilder(50, 0, 0, 15).vehicle("40", 62, 5, -12, 13), nullptr, "HighwayCutIn");
  EXPECT_EQ(r.label, CameraLabel::kFrontRight);
  EXPECT_STREQ(r.reason, "converging_vehicle");
  EXPECT_EQ(r.evidence.actor_id, "40");
  // Parallel traffic does not converge.
  EXPECT_EQ(one(FrameBuilder(50, 0, 0, 15).vehicle("40", 62, 5, 0, 13), nullptr, "HighwayCutIn").label,
            CameraLabel::kNull);
  // Behind-left, converging: rear-left.
  EXPECT_EQ(one(FrameBuilder(50, 0, 0, 15).vehicle("41", 42, -4, 10, 16), nullptr, "HighwayCutIn").label,
            CameraLabel::kBackLeft);
  // Converging at most max_converge_angle off the ego heading.
  RulesConfig c = RulesConfig::defaults();
  c.camera.merge_cut_in.max_converge_angle = 10.0;
  const auto steep =
      one(FrameBuilder(50, 0, 0, 15).vehicle("40", 62, 5, -12, 13), nullptr, "HighwayCutIn", c);
  EXPECT_EQ(steep.label, CameraLabel::kNull);
  EXPECT_STREQ(reason_of(steep, RuleId::kMergeCutIn), "no_merge_location");
}

// ---------------------------------------------------------------- priority

TEST(Priority, FirstFiringRuleWinsAndAllAreRecorded) {
  auto map = junction_map();
  const auto f = FrameBuilder(105, 0, 0, 5)
                     .command(Command::kLeft)
                     .vehicle("30", 103, 3.5, 0, 14, "vehicle.ford.ambulance")
                     .build();
  const auto r = one(f, map.get());
  EXPECT_EQ(r.rule, RuleId::kEmergencyVehicle);
  EXPECT_EQ(r.label, CameraLabel::kBackRight);
  EXPECT_TRUE(r.considered[0].fired);
  EXPECT_TRUE(r.considered[1].fired);  // the turn fired too
  EXPECT_EQ(r.considered[1].label, CameraLabel::kFrontLeft);
  EXPECT_TRUE(r.triggers.test(static_cast<std::size_t>(dmoe::rules::Trigger::kJunctionTurn)));
  EXPECT_TRUE(r.triggers.test(static_cast<std::size_t>(dmoe::rules::Trigger::kEmergencyVehicle)));
  RulesConfig c = RulesConfig::defaults();
  c.camera.priority = {RuleId::kJunctionTurn, RuleId::kEmergencyVehicle};
  const auto t = one(f, map.get(), "Accident", c);
  EXPECT_EQ(t.rule, RuleId::kJunctionTurn);
  EXPECT_EQ(t.label, CameraLabel::kFrontLeft);
  EXPECT_EQ(t.considered_count, 2);
  // Disabled: the emergency vehicle alone no longer labels.
  c.camera.priority = {RuleId::kLaneChange};
  EXPECT_EQ(one(f, map.get(), "Accident", c).label, CameraLabel::kNull);
}

// ---------------------------------------------------------------- fallbacks, triggers

TEST(CameraRules, FrameWithoutSensorsUsesTheNominalRig) {
  auto map = two_lane_road();
  const auto r = one(FrameBuilder(50, 3.5, -4).command(Command::kChangeLaneLeft).no_sensors(), map.get());
  EXPECT_TRUE(r.rig_fallback);
  EXPECT_EQ(r.label, CameraLabel::kBackLeft);
}

TEST(CameraRules, EgoFarFromAnyLaneDegradesLikeNoMap) {
  auto map = two_way_road();
  const auto r = one(FrameBuilder(50, 40, 0).command(Command::kLeft), map.get());
  EXPECT_FALSE(r.map);
  EXPECT_EQ(r.label, CameraLabel::kFrontLeft);
  EXPECT_STREQ(r.reason, "turn_command_no_ego_lane");
}

TEST(CameraRules, ActivePartTriggers) {
  auto map = junction_map();
  using dmoe::rules::Trigger;
  const auto w = one(FrameBuilder(50, 0, 0).walker("60", 60, 0.5), map.get());
  EXPECT_TRUE(w.triggers.test(static_cast<std::size_t>(Trigger::kHazardAhead)));
  EXPECT_TRUE(w.triggers.test(static_cast<std::size_t>(Trigger::kClipStart)));
  const auto follow = one(FrameBuilder(50, 0, 0).vehicle("61", 60, 0, 0, 8), map.get());
  EXPECT_FALSE(
      follow.triggers.test(static_cast<std::size_t>(Trigger::kHazardAhead)));  // a lead car is no hazard
  const auto cross = one(FrameBuilder(50, 0, 0).vehicle("61", 60, 0, 90, 8), map.get());
  EXPECT_TRUE(cross.triggers.test(static_cast<std::size_t>(Trigger::kHazardAhead)));
  const auto tl = one(FrameBuilder(50, 0, 0).light("3", 70, 2, TrafficLightState::kRed, true), map.get());
  EXPECT_TRUE(tl.triggers.test(static_cast<std::size_t>(Trigger::kTrafficControl)));
  const auto j = one(FrameBuilder(104, 0, 0), map.get());
  EXPECT_TRUE(j.triggers.test(static_cast<std::size_t>(Trigger::kJunction)));
  const auto nj = one(FrameBuilder(50, 0, 0), map.get());
  EXPECT_FALSE(nj.triggers.test(static_cast<std::size_t>(Trigger::kJunction)));
}

// ---------------------------------------------------------------- smoothing

std::vector<FrameResult> raw(const std::string& s) {
  std::vector<FrameResult> v;
  for (char c : s) {
    FrameResult r;
    r.raw = c == 'L' ? CameraLabel::kBackLeft : (c == 'R' ? CameraLabel::kBackRight : CameraLabel::kNull);
    v.push_back(r);
  }
  return v;
}
std::string labels(const std::vector<FrameResult>& v) {
  std::string s;
  for (const auto& r : v)
    s += r.label == CameraLabel::kBackLeft ? 'L' : (r.label == CameraLabel::kBackRight ? 'R' : '.');
  return s;
}

TEST(Smoothing, FillGapsHoldAndMinimumRuns) {
  dmoe::rules::SmoothingOptions o;
  o.hold_frames = 0;
  o.fill_gap_frames = 2;
  o.min_run_frames = 1;
  auto v = raw("LL..LL...LLR.R");
  dmoe::rules::apply_smoothing(v, o);
  EXPECT_EQ(labels(v), "LLLLLL...LLRRR");
  EXPECT_STREQ(v[2].smoothing, "fill_gap");
  o.fill_gap_frames = 0;
  o.min_run_frames = 3;
  v = raw("LL..LLL.R");
  dmoe::rules::apply_smoothing(v, o);
  EXPECT_EQ(labels(v), "....LLL..");
  o.min_run_frames = 1;
  o.hold_frames = 2;
  v = raw("L.....R..");
  dmoe::rules::apply_smoothing(v, o);
  EXPECT_EQ(labels(v), "LLL...RRR");
}

}  // namespace
