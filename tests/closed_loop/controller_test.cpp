// The controllers against hand-computed steps (drivemoe-implementation.md §6.2).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "dmoe/closed_loop/config.h"
#include "dmoe/closed_loop/pid.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"

namespace dmoe::closed_loop {
namespace {

double deg(double r) { return r * 180.0 / std::numbers::pi; }

std::vector<Vec2> straight(double spacing) {
  std::vector<Vec2> w;
  for (int i = 0; i < 10; ++i) w.emplace_back(spacing * (i + 1), 0.0);
  return w;
}

TEST(Pid, MeanOfWindowAndDifference) {
  PidController pid({2.0, 1.0, 0.5, 4});
  // Window [0 0 0 1]: 2*1 + 1*(1/4) + 0.5*(1-0).
  EXPECT_DOUBLE_EQ(pid.step(1.0), 2.0 + 0.25 + 0.5);
  // [0 0 1 3]: 6 + 1 + 0.5*2.
  EXPECT_DOUBLE_EQ(pid.step(3.0), 6.0 + 1.0 + 1.0);
  pid.step(0.0);
  pid.step(0.0);
  // [0 0 0 -2] after the 1 and 3 left the window (n = 4): the integral only sees the last 4.
  EXPECT_DOUBLE_EQ(pid.step(-2.0), -4.0 + (3.0 + 0.0 + 0.0 - 2.0) / 4.0 - 1.0);
}

TEST(DriveMoeController, ThrottleSeveralTicks) {
  DriveMoeController c{DriveMoeControllerConfig{}};
  ControlTrace t;
  // v_des = 2 * |wp7 - wp0| = 2 * 3.5 = 7; v = 6.9: delta 0.1.
  Control u = c.control(straight(0.5), 6.9, &t);
  EXPECT_DOUBLE_EQ(t.desired_speed, 7.0);
  EXPECT_FALSE(t.brake);
  EXPECT_NEAR(u.throttle, 5.0 * 0.1 + 0.5 * 0.1 / 20 + 1.0 * 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(u.brake, 0.0);
  EXPECT_DOUBLE_EQ(t.aim_distance, 8.5);  // v_des >= 5.5
  EXPECT_EQ(t.aim, Vec2(5.0, 0.0));       // none as far as 8.5 m: the last
  EXPECT_DOUBLE_EQ(u.steer, 0.0);
  u = c.control(straight(0.5), 6.9);
  EXPECT_NEAR(u.throttle, 0.5 + 0.5 * 0.2 / 20, 1e-12);
  u = c.control(straight(0.5), 7.0);  // delta 0: 0.5 * 0.2/20 + 1 * (0 - 0.1) < 0 -> 0
  EXPECT_DOUBLE_EQ(u.throttle, 0.0);
}

TEST(DriveMoeController, FastAimSteerAndSpeedCap) {
  DriveMoeController c{DriveMoeControllerConfig{}};
  const std::vector<Vec2> wp = {{1, 0}, {2, 0},   {3, 0.5}, {4, 1}, {5, 2},
                                {6, 3}, {6.5, 4}, {7, 5},   {7, 6}, {7, 7}};
  ControlTrace t;
  Control u = c.control(wp, 10.0, &t);
  EXPECT_NEAR(t.desired_speed, 2.0 * std::sqrt(61.0), 1e-12);
  EXPECT_EQ(t.aim, Vec2(7, 5));  // first with |wp| >= 8.5
  const double a = deg(std::atan2(5.0, 7.0)) / 90.0;
  EXPECT_NEAR(t.angle, a, 1e-12);
  EXPECT_NEAR(u.steer, a * (1.25 + 0.75 / 20 + 0.3), 1e-12);
  // |steer| > 0.15 -> threshold 4.5 m/s; 10 > 4.5 -> max throttle 0.05.
  EXPECT_DOUBLE_EQ(u.throttle, 0.05);
  u = c.control(wp, 10.0);
  EXPECT_NEAR(u.steer, a * (1.25 + 0.75 * 2 / 20), 1e-12);
}

TEST(DriveMoeController, SlowAim) {
  DriveMoeController c{DriveMoeControllerConfig{}};
  std::vector<Vec2> wp = straight(0.3);
  wp[8] = {5, 3};
  wp[9] = {9, 0};
  ControlTrace t;
  const Control u = c.control(wp, 3.0, &t);
  EXPECT_NEAR(t.desired_speed, 4.2, 1e-12);
  EXPECT_DOUBLE_EQ(t.aim_distance, 5.5);
  EXPECT_EQ(t.aim, Vec2(5, 3));
  EXPECT_NEAR(u.steer, deg(std::atan2(3.0, 5.0)) / 90.0 * 1.5875, 1e-12);
  EXPECT_DOUBLE_EQ(u.throttle, 0.75);  // 3 m/s below the 4.5 m/s threshold: cap 0.75
}

TEST(DriveMoeController, BrakeRules) {
  DriveMoeController c{DriveMoeControllerConfig{}};
  Control u = c.control(straight(0.001), 0.0);  // v_des = 0.014 < 0.1
  EXPECT_DOUBLE_EQ(u.brake, 1.0);
  EXPECT_DOUBLE_EQ(u.throttle, 0.0);
  DriveMoeController d{DriveMoeControllerConfig{}};
  u = d.control(straight(0.5), 8.0);  // 8 / 7 > 1.1
  EXPECT_DOUBLE_EQ(u.brake, 1.0);
  EXPECT_DOUBLE_EQ(u.throttle, 0.0);
  // Standing still: the angle is 0 whatever the waypoints.
  DriveMoeController e{DriveMoeControllerConfig{}};
  const std::vector<Vec2> wp = {{1, 1}, {2, 2}, {3, 3}, {4, 4}, {5, 5},
                                {6, 6}, {7, 7}, {8, 8}, {9, 9}, {10, 10}};
  u = e.control(wp, 0.0);
  EXPECT_DOUBLE_EQ(u.steer, 0.0);
  EXPECT_THROW(e.control(std::vector<Vec2>(5, Vec2::Zero()), 1.0), Error);
}

TEST(TcpController, StraightAndThrottle) {
  TcpController c{TcpControllerConfig{}};
  const std::vector<Vec2> wp = {{2, 0}, {4, 0}, {6, 0}, {8, 0}};
  ControlTrace t;
  Control u = c.control(wp, Vec2(20, 5), 3.0, &t);
  EXPECT_DOUBLE_EQ(t.desired_speed, 4.0);
  EXPECT_EQ(t.aim, Vec2(2, 0));  // segment midpoint norms 3, 5, 7: the first is closest to 4 (ties keep it)
  EXPECT_FALSE(
      t.used_target);  // |target angle| 0.156 is not below 0 and differs from the last segment by < 0.3
  EXPECT_DOUBLE_EQ(u.steer, 0.0);
  EXPECT_DOUBLE_EQ(u.throttle, 0.75);  // 5*0.25 + 0.5*0.25/40 + 0.25 clipped
  EXPECT_DOUBLE_EQ(u.brake, 0.0);
  u = c.control(wp, Vec2(20, 5), 3.9);  // delta 0.1: 0.5 + 0.5*0.35/40 + (0.1 - 0.25)
  EXPECT_NEAR(u.throttle, 0.5 + 0.5 * 0.35 / 40 - 0.15, 1e-12);
}

TEST(TcpController, TargetOverrideBrakeAndUniadCap) {
  TcpController c{TcpControllerConfig{}};
  const std::vector<Vec2> wp = {{2, 0}, {4, 1}, {6, 3}, {7, 5}};
  ControlTrace t;
  const Control u = c.control(wp, Vec2(8, 3), 6.0, &t);
  EXPECT_NEAR(t.desired_speed, 2.0 * (2 * std::sqrt(5.0) + std::sqrt(8.0)) / 3.0, 1e-12);
  EXPECT_TRUE(t.used_target);  // |0.228 - 0.705| > 0.3 with the target 8 m ahead (< 10)
  const double at = (90.0 - deg(std::atan2(8.0, 3.0))) / 90.0;
  EXPECT_NEAR(t.angle, at, 1e-12);
  EXPECT_NEAR(u.steer, at * (0.75 + 0.75 / 40 + 0.3), 1e-12);
  EXPECT_DOUBLE_EQ(u.brake, 1.0);  // 6 / 4.87 > 1.1
  EXPECT_DOUBLE_EQ(u.throttle, 0.0);
  // Below 5 m/s the throttle stays; above UniAD's 5 m/s it is off, the brake 0 (< 0.05).
  TcpController d{TcpControllerConfig{}};
  const Control v = d.control(std::vector<Vec2>{{2, 0}, {4, 0}, {6, 0}, {8, 0}}, Vec2(20, 0), 3.5);
  EXPECT_DOUBLE_EQ(v.brake, 0.0);
  EXPECT_GT(v.throttle, 0.0);
  const Control w = d.control(std::vector<Vec2>{{4, 0}, {8, 0}, {12, 0}, {16, 0}}, Vec2(20, 0), 5.5);
  EXPECT_DOUBLE_EQ(w.throttle, 0.0);
  EXPECT_DOUBLE_EQ(w.brake, 0.0);
}

TEST(ClosedLoopConfig, ShippedYamlIsTheDefaults) {
  const ClosedLoopConfig shipped =
      load_closed_loop_config(std::string(DMOE_SOURCE_DIR) + "/eval/closed_loop/configs/closed_loop_v1.yaml");
  EXPECT_EQ(config_json(shipped).dump(), config_json(ClosedLoopConfig{}).dump());
}

TEST(ClosedLoopConfig, ErrorsNameTheKey) {
  try {
    parse_closed_loop_config("drivemoe_controller:\n  trun: {kp: 1}\n", "x.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("drivemoe_controller.trun"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_closed_loop_config("timing:\n  jpeg_quality: 0\n", "x.yaml"), Error);
  const ClosedLoopConfig c =
      parse_closed_loop_config("tcp_controller:\n  throttle_off_speed: null\n", "x.yaml");
  EXPECT_FALSE(c.tcp.throttle_off_speed.has_value());
}

}  // namespace
}  // namespace dmoe::closed_loop
