// The closed-loop settings, versioned in eval/closed_loop/configs/closed_loop_v1.yaml
// (read with core/yaml_reader.h: unknown keys are errors, absent keys keep
// these defaults). Every default is the reference value; the comments cite
// ../shared/reference/drivemoe-implementation.md §6.2 ("impl §6.2") and
// ../shared/reference/bench2drive-format.md §6.1 ("b2d §6.1").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::closed_loop {

// PIDController(K_P, K_I, K_D, n) of DM src/utils/pid.py (impl §6.2).
struct PidGains {
  double kp = 1.0, ki = 0.0, kd = 0.0;
  int n = 20;  // window of the integral (deque prefilled with n zeros)
};

// DriveMoE's controller (impl §6.2 "PID" and "Agent post-processing").
struct DriveMoeControllerConfig {
  PidGains turn{1.25, 0.75, 0.3, 20};
  PidGains speed{5.0, 0.5, 1.0, 20};
  int speed_wp_from = 0, speed_wp_to = 7;  // v_des = speed_factor * |wp[7] - wp[0]|
  double speed_factor = 2.0;
  double brake_speed = 0.1;    // brake when v_des < 0.1 ...
  double brake_ratio = 1.1;    // ... or v / v_des > 1.1
  double clip_delta = 0.25;    // delta = clip(v_des - v, 0, 0.25)
  double max_throttle = 0.75;  // throttle clipped to [0, 0.75]
  double aim_speed = 5.5;      // aim distance: 5.5 m if v_des < 5.5 else 8.5 m
  double aim_slow = 5.5, aim_fast = 8.5;
  double min_speed_steer = 0.01;  // angle = 0 when v < 0.01
  // Post-processing: speed threshold 4.5 m/s if |steer| > 0.15 else 7.0 m/s;
  // above it max throttle 0.05, else 0.75; brake > 0.5 -> throttle 0.
  double turn_steer = 0.15, turn_speed = 4.5, straight_speed = 7.0;
  double capped_throttle = 0.05;
  void validate(const std::string& source) const;
};

// The TCP-style controller of the UniAD / VAD Bench2Drive agents (impl §6.2
// "Comparison with the Bench2Drive baselines", B2DZ team_code/pid_controller.py).
struct TcpControllerConfig {
  PidGains turn{0.75, 0.75, 0.3, 40};
  PidGains speed{5.0, 0.5, 1.0, 40};
  double brake_speed = 0.4, brake_ratio = 1.1, clip_delta = 0.25, max_throttle = 0.75;
  double speed_factor = 2.0;  // v_des = mean segment length x 2 (2 Hz waypoints)
  double aim_dist = 4.0;      // the waypoint whose segment midpoint norm is closest to 4 m
  double angle_thresh = 0.3;  // target angle overrides when |target - last segment| > 0.3 ...
  double dist_thresh = 10.0;  // ... while the target is < 10 m ahead
  // Agent side (uniad_b2d_agent.py): brake < 0.05 -> 0; throttle > brake -> brake 0;
  // UniAD sets throttle 0 when speed > 5 m/s (null: off, as VAD).
  double min_brake = 0.05;
  std::optional<double> throttle_off_speed = 5.0;
  void validate(const std::string& source) const;
};

// The DriveMoE agent's clock (impl §6.2 "Timing").
struct TimingConfig {
  int world_hz = 20;                                // CARLA runs at 20 Hz
  int queue_length = 11;                            // queue of 11 ticks
  int warmup_ticks = 11;                            // full brake for the first 11 ticks
  int inference_every = 2;                          // inference every 2nd tick (10 Hz)
  std::vector<int> proprio_indices{1, 3, 5, 7, 9};  // queue indices of the proprio frames
  int history_index = -3;                           // front history image = queue[-3]
  int jpeg_quality = 20;                            // re-encode of every camera
  void validate(const std::string& source) const;
};

// The ego's kinematic vehicle (controls -> motion). Not in the references: a
// bicycle model with the synth expert's wheelbase and steer scale
// (synth/src/expert_driver.cpp: 2.85 m, steer = wheel angle / 70 deg).
struct VehicleConfig {
  double wheelbase = 2.85;
  double max_wheel_angle_deg = 70.0;
  double steer_rate = 2.0;      // rad/s at the wheels
  double throttle_accel = 4.0;  // m/s^2 at throttle 1
  double brake_decel = 8.0;     // m/s^2 at brake 1
  double drag = 0.05;           // 1/s: a = ... - drag * v
  double rolling = 0.2;         // m/s^2 resistance while moving
  double max_speed = 25.0;
  void validate(const std::string& source) const;
};

// The leaderboard's criteria (b2d §6.1) and the route definition.
struct CriteriaConfig {
  // Penalty coefficients, per event (b2d §6.1).
  double penalty_pedestrian = 0.5, penalty_vehicle = 0.6, penalty_layout = 0.65;
  double penalty_red_light = 0.7, penalty_stop = 0.8;
  double collision_repeat_s = 5.0;    // the same actor counts again after this time
  double offroad_max = 30.0;          // InRouteTest: deviation beyond 30 m ends the route
  double blocked_speed = 0.1;         // ActorBlockedTest: speed < 0.1 m/s ...
  double blocked_time = 60.0;         // ... for 60 s ends the route
  double min_timeout = 300.0;         // RouteTimeoutBehavior: at least 300 s
  double timeout_speed = 2.0;         // m/s: route timeout = max(min_timeout, length / timeout_speed)
  int max_ticks = 4000;               // B2D TickRuntime: > 4000 ticks (200 s) ends the route
  int min_speed_checkpoints = 20;     // MinimumSpeedRouteTest: 20 checkpoints
  double traffic_radius = 50.0;       // "surrounding traffic" for the min-speed messages
  double stop_speed = 0.1;            // RunningStopTest: a stop is speed < 0.1 m/s ...
  double stop_zone = 6.0;             // ... within the last 6 m before the stop line
  double lane_margin = 0.3;           // outside the driving lanes: > half width + margin from a centre line
  double completion_ratio = 0.99;     // route done: > 99 % passed ...
  double completion_distance = 10.0;  // ... and within 10 m of its end
  double route_max_length = 200.0;    // closed-loop routes: at most this long (m) ...
  double route_end_margin = 6.0;      // ... and ending this far before the ego path's end
  void validate(const std::string& source) const;
};

// Cameras the harness renders (the model agent's input resolution).
struct RenderConfig {
  int width = 400, height = 225;
  int sheet_columns = 6;
  int sheet_max_frames = 36;
  double sheet_scale = 0.5;
  void validate(const std::string& source) const;
};

struct ClosedLoopConfig {
  int version = 1;
  DriveMoeControllerConfig drivemoe;
  TcpControllerConfig tcp;
  TimingConfig timing;
  VehicleConfig vehicle;
  CriteriaConfig criteria;
  RenderConfig render;
  std::string source = "<defaults>";
  // Error(kConfig, source, "<section>.<key>") for an out-of-range value.
  void validate() const;
};

// Parses and validates a config (Error(kConfig) naming the file and key).
ClosedLoopConfig parse_closed_loop_config(const std::string& text, const std::string& source);
ClosedLoopConfig load_closed_loop_config(const std::filesystem::path& path);
// Every setting (for the resume hash and the summary); the key order is fixed.
Json config_json(const ClosedLoopConfig& c);

}  // namespace dmoe::closed_loop
