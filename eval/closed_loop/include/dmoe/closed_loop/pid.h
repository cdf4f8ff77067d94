// The controllers that turn predicted waypoints into CARLA controls
// (../shared/reference/drivemoe-implementation.md §6.2):
//  - PidController: DM src/utils/pid.py — integral = the mean of the last n
//    errors over a window prefilled with n zeros (the only anti-windup),
//    derivative = e_t - e_{t-1} over that window (e_0 - 0 on the first step);
//  - DriveMoeController: the DriveMoE agent's aim-distance PID with its
//    post-processing (speed caps, brake rule);
//  - TcpController: the TCP-style controller of the UniAD / VAD Bench2Drive
//    agents, with their agent-side post-processing.
// Waypoints are in the DriveMoE ego frame: x forward, y right, metres.
#pragma once

#include <deque>
#include <optional>
#include <span>

#include "dmoe/closed_loop/config.h"
#include "dmoe/dataset/anno_frame.h"
#include "dmoe/dataset/geometry.h"

namespace dmoe::closed_loop {

using Vec2 = dataset::Vec2;

// A CARLA VehicleControl: steer in [-1, 1] (> 0 right), throttle and brake in [0, 1].
struct Control {
  double steer = 0.0, throttle = 0.0, brake = 0.0;
  static Control full_brake() { return {0.0, 0.0, 1.0}; }
};

class PidController {
 public:
  explicit PidController(const PidGains& g);
  double step(double error);
  void reset();

 private:
  PidGains g_;
  std::deque<double> window_;
};

// What a controller decided besides the control (for replays and tests).
struct ControlTrace {
  double desired_speed = 0.0;
  double aim_distance = 0.0;  // DriveMoE; TCP: the aim's segment-midpoint norm
  Vec2 aim = Vec2::Zero();
  double angle = 0.0;  // the steering PID's input
  bool brake = false;
  bool used_target = false;  // TCP: the target-point angle overrode
};

class DriveMoeController {
 public:
  explicit DriveMoeController(DriveMoeControllerConfig c);
  // One inference step: `waypoints` (at least speed_wp_to + 1, 0.1 s apart),
  // `speed` the measured speed (m/s). Includes the agent post-processing.
  Control control(std::span<const Vec2> waypoints, double speed, ControlTrace* trace = nullptr);
  void reset();
  const DriveMoeControllerConfig& config() const { return c_; }

 private:
  DriveMoeControllerConfig c_;
  PidController turn_, speed_;
};

class TcpController {
 public:
  explicit TcpController(TcpControllerConfig c);
  // `waypoints` (at least 2, 0.5 s apart) and the route's `target` point, both
  // in the ego frame (x forward, y right): converted to TCP's frame (x right,
  // y forward) inside, where angles are deg(pi/2 - atan2(y, x)) / 90.
  Control control(std::span<const Vec2> waypoints, const Vec2& target, double speed,
                  ControlTrace* trace = nullptr);
  void reset();

 private:
  TcpControllerConfig c_;
  PidController turn_, speed_;
};

}  // namespace dmoe::closed_loop
