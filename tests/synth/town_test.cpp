// Towns: lane topology, neighbours, junction connectors and conflicts, signals,
// trigger volumes, nearest-lane queries; every town builds.
#include "dmoe/synth/town.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/synth/route_path.h"
#include "dmoe/synth/route_planner.h"

namespace dmoe::synth {
namespace {

bool has(const std::vector<LaneKey>& v, LaneKey k) { return std::find(v.begin(), v.end(), k) != v.end(); }

TEST(Town, EveryNamedTownBuildsAndUnknownNamesFail) {
  for (const auto& n : town_names()) {
    const Town t = build_town(n, 1.0);
    EXPECT_EQ(t.name, n);
    EXPECT_GT(t.lanes.size(), 50u);
    EXPECT_EQ(t.lights.size(), 4u);
  }
  EXPECT_THROW(build_town("Town99"), Error);
  EXPECT_THROW(build_town("Town12", 0.0), Error);
}

TEST(Town, UrbanJunctionTopologyAndNeighbours) {
  const Town t = build_town("Town03", 0.5);
  const UrbanSite& u = t.urban;
  for (int a = 0; a < 4; ++a) {
    const Lane& in1 = t.lane({u.arm_road[a], 1});
    // Inbound lane 1 goes straight or turns left; lane 2 straight or right.
    EXPECT_TRUE(has(in1.successors, u.conn[a][0]));
    EXPECT_TRUE(has(in1.successors, u.conn[a][2]));
    EXPECT_TRUE(has(t.lane({u.arm_road[a], 2}).successors, u.conn[a][3]));
    const Lane& left = t.lane(u.conn[a][2]);
    EXPECT_TRUE(left.in_junction);
    EXPECT_EQ(left.turn, Turn::kLeft);
    EXPECT_EQ(left.priority, 1);
    EXPECT_TRUE(has(left.successors, LaneKey{u.arm_road[(a + 1) % 4], -1}));
    // A left turn crosses the opposite arm's straight movement.
    const auto& cf = t.conflicts.at(u.conn[a][2]);
    EXPECT_TRUE(std::any_of(cf.begin(), cf.end(), [&](const ConflictSpec& c) { return c.other == u.conn[(a + 2) % 4][0]; }));
    // The turn really turns left: heading decreases by ~90 degrees (left-handed frame).
    const double dyaw = std::remainder(left.yaw.back() - left.yaw.front(), 2 * M_PI);
    EXPECT_NEAR(dyaw, -M_PI / 2, 0.05);
    EXPECT_NEAR(std::remainder(t.lane(u.conn[a][3]).yaw.back() - t.lane(u.conn[a][3]).yaw.front(), 2 * M_PI), M_PI / 2, 0.05);
    // Lights govern the approach lanes.
    EXPECT_EQ(in1.light_id, u.light[a]);
    // Two-way neighbours: -1's left is +1 (opposite direction), -1's right is -2.
    const Lane& out1 = t.lane({u.arm_road[a], -1});
    ASSERT_TRUE(out1.left.has_value());
    EXPECT_EQ(*out1.left, (LaneKey{u.arm_road[a], 1}));
    EXPECT_EQ(*out1.right, (LaneKey{u.arm_road[a], -2}));
    EXPECT_EQ(out1.left_marking, MarkingType::kSolidSolid);
    EXPECT_EQ(out1.left_color, MarkingColor::kYellow);
    EXPECT_EQ(out1.right_marking, MarkingType::kBroken);
  }
  // The parking lane: right neighbour of -2 on the parking arm, not a driving lane.
  const Lane& p2 = t.lane({u.arm_road[u.parking_arm], -2});
  ASSERT_TRUE(p2.right.has_value());
  EXPECT_EQ(t.lane(*p2.right).type, LaneType::kParking);
  // Trigger volumes: one per light and the stop sign.
  int lights = 0, stops = 0;
  for (const auto& tv : t.trigger_volumes) (tv.type == "TrafficLight" ? lights : stops)++;
  EXPECT_EQ(lights, 4);
  EXPECT_EQ(stops, 1);
}

TEST(Town, TJunctionStopSignAndHighwayRamps) {
  const Town t = build_town("Town13", 0.5);
  const TSite& ts = t.tjunction;
  const Lane& stem_in = t.lane({ts.stem_road, 1});
  EXPECT_EQ(stem_in.stop_sign_id, ts.stop_sign);
  EXPECT_EQ(t.signs[static_cast<std::size_t>(ts.stop_sign)].type_id, "traffic.stop");
  EXPECT_EQ(t.lane(ts.stem_to_w).priority, 2);
  EXPECT_EQ(t.lane(ts.w_to_e).priority, 0);
  const HighwaySite& h = t.highway;
  const Lane& h2_3 = t.lane({h.h2, -3});
  EXPECT_TRUE(has(h2_3.predecessors, h.ramp_conn));
  EXPECT_EQ(t.lane(h.ramp_conn).role, ConnectorRole::kMerge);
  EXPECT_TRUE(has(h2_3.successors, h.exit_conn));
  EXPECT_EQ(t.lane(h.exit_conn).role, ConnectorRole::kExit);
  // One-way highway: no opposite lanes, -1 has no left neighbour.
  EXPECT_FALSE(t.lane({h.h1, -1}).left.has_value());
  EXPECT_EQ(*t.lane({h.h1, -1}).right, (LaneKey{h.h1, -2}));
  // Nearest lane: a point on lane -2's centre maps to it.
  const Lane& l2 = t.lane({h.h1, -2});
  const auto hit = t.nearest_lane(l2.pose_at(100.0).p);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->key, l2.key);
  EXPECT_NEAR(hit->s, 100.0, 0.6);
  EXPECT_FALSE(t.nearest_lane(Vec2(1e6, 1e6)).has_value());
}

TEST(RoutePlanner, TcpPlannerAndCommands) {
  const Town t = build_town("Town12", 0.5);
  const UrbanSite& u = t.urban;
  const RoutePath path(t, {{u.arm_road[0], 1}, u.conn[0][2], {u.arm_road[1], -1}});
  EXPECT_THROW(RoutePath(t, {{u.arm_road[0], 1}, {u.arm_road[2], -1}}), Error);  // not successors
  const auto dense = dense_plan(path, LateralProfile(), {}, 0.0);
  ASSERT_GT(dense.size(), 100u);
  const auto sparse = downsample_plan(dense, 50.0);
  bool left = false;
  for (const auto& n : dense) left |= n.cmd == dataset::Command::kLeft;
  EXPECT_TRUE(left);
  for (std::size_t i = 1; i < sparse.size(); ++i) EXPECT_LE((sparse[i].p - sparse[i - 1].p).norm(), 51.5);
  TcpRoutePlanner near(4.0, 50.0);
  near.set_route(dense);
  // The planner is stepped as the ego drives (it only looks 50 m down the route).
  for (double s = 0.0; s < 100.0; s += 1.0) near.run_step(path.pose_at(s).p);
  const Vec2 pos = path.pose_at(100.0).p;
  const RouteNode& n = near.run_step(pos);
  const double d = (n.p - pos).norm();
  EXPECT_GT(d, 4.0);
  EXPECT_LT(d, 6.0);
}

TEST(LateralProfile, SmoothTransitions) {
  LateralProfile p(0.0);
  p.add(10.0, 30.0, -3.5);
  EXPECT_DOUBLE_EQ(p.at(5.0), 0.0);
  EXPECT_NEAR(p.at(20.0), -1.75, 1e-9);
  EXPECT_DOUBLE_EQ(p.at(40.0), -3.5);
  EXPECT_TRUE(p.changing(10.0));
  EXPECT_FALSE(p.changing(30.0));
  EXPECT_EQ(p.direction_at(15.0), -1);
  p.add(50.0, 60.0, 0.0);
  EXPECT_EQ(p.direction_at(55.0), 1);
  EXPECT_DOUBLE_EQ(p.at(70.0), 0.0);
  EXPECT_DOUBLE_EQ(p.last_end(), 60.0);
}

}  // namespace
}  // namespace dmoe::synth
