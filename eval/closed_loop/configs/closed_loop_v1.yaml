# dmoe eval-closed-loop settings, version 1. Absent keys keep the built-in
# defaults (eval/closed_loop/include/dmoe/closed_loop/config.h), which are
# these values. Sources: ../shared/reference/drivemoe-implementation.md §6.2
# (impl) and ../shared/reference/bench2drive-format.md §6.1 (b2d).
version: 1

drivemoe_controller:              # impl §6.2 "PID", DM src/utils/pid.py
  turn: {kp: 1.25, ki: 0.75, kd: 0.3, n: 20}
  speed: {kp: 5.0, ki: 0.5, kd: 1.0, n: 20}
  speed_wp_from: 0                # v_des = 2.0 * |wp[7] - wp[0]|
  speed_wp_to: 7
  speed_factor: 2.0
  brake_speed: 0.1                # brake = v_des < 0.1 or v / v_des > 1.1
  brake_ratio: 1.1
  clip_delta: 0.25
  max_throttle: 0.75
  aim_speed: 5.5                  # aim 5.5 m if v_des < 5.5 else 8.5 m
  aim_slow: 5.5
  aim_fast: 8.5
  min_speed_steer: 0.01           # angle = 0 when v < 0.01
  turn_steer: 0.15                # impl §6.2 "Agent post-processing"
  turn_speed: 4.5
  straight_speed: 7.0
  capped_throttle: 0.05

tcp_controller:                   # impl §6.2 UniAD/VAD, B2DZ team_code/pid_controller.py
  turn: {kp: 0.75, ki: 0.75, kd: 0.3, n: 40}
  speed: {kp: 5.0, ki: 0.5, kd: 1.0, n: 40}
  brake_speed: 0.4
  brake_ratio: 1.1
  clip_delta: 0.25
  max_throttle: 0.75
  speed_factor: 2.0
  aim_dist: 4.0
  angle_thresh: 0.3
  dist_thresh: 10.0
  min_brake: 0.05
  throttle_off_speed: 5.0         # UniAD; null for VAD

timing:                           # impl §6.2 "Timing"
  world_hz: 20
  queue_length: 11
  warmup_ticks: 11
  inference_every: 2
  proprio_indices: [1, 3, 5, 7, 9]
  history_index: -3
  jpeg_quality: 20

vehicle:                          # kinematic bicycle (synth expert's wheelbase and steer scale)
  wheelbase: 2.85
  max_wheel_angle_deg: 70.0
  steer_rate: 2.0
  throttle_accel: 4.0
  brake_decel: 8.0
  drag: 0.05
  rolling: 0.2
  max_speed: 25.0

criteria:                         # b2d §6.1
  penalty_pedestrian: 0.5
  penalty_vehicle: 0.6
  penalty_layout: 0.65
  penalty_red_light: 0.7
  penalty_stop: 0.8
  collision_repeat_s: 5.0
  offroad_max: 30.0
  blocked_speed: 0.1
  blocked_time: 60.0
  min_timeout: 300.0
  timeout_speed: 2.0
  max_ticks: 4000
  min_speed_checkpoints: 20
  traffic_radius: 50.0
  stop_speed: 0.1
  stop_zone: 6.0
  lane_margin: 0.3
  completion_ratio: 0.99
  completion_distance: 10.0
  route_max_length: 200.0
  route_end_margin: 6.0

render:
  width: 400
  height: 225
  sheet_columns: 6
  sheet_max_frames: 36
  sheet_scale: 0.5
