// Turns the world at one frame into a dataset::AnnoFrame exactly as
// Bench2Drive's data_collect.py fills it (bench2drive-format.md §2):
//  - x, y: the GNSS position, 1.4 m behind the ego origin along its heading
//    (GNSS mount (-1.4, 0, 0), §3; no noise);
//  - theta = radians(yaw + 90) in [0, 2 pi) (the compass, §2.1); speed = forward speed;
//  - acceleration: IMU in the vehicle frame incl. gravity: [dv/dt, v * yaw_rate, 9.81];
//    angular_velocity: [0, 0, yaw_rate] rad/s (+z = turning right); dv/dt and the
//    yaw rate are the means over the 0.1 s since the previous frame (ImuSample);
//  - boxes within 100 m (2D) of the ego (DIS_*_SAVE, §2.3), in the order ego,
//    dynamic vehicles, static vehicles, walkers, traffic lights, signs (with
//    trigger volume first, then props), ids as strings;
//  - num_points: no LiDAR is simulated; an estimate of the hits of a 64-beam
//    600k pts/s sweep on the box (density / distance^2, 0 beyond 85 m);
//  - sensors: the six cameras, TOP_DOWN (50 m up, pitch -90, FOV 110), the
//    five radars (RADAR_BACK_RIGHT at yaw -90 as in the real rig) and LIDAR_TOP.
#pragma once

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/synth/expert_driver.h"
#include "dmoe/synth/route_planner.h"
#include "dmoe/synth/world.h"

namespace dmoe::synth {

// The ego's mean longitudinal acceleration and yaw rate over the last frame interval.
struct ImuSample {
  double accel = 0.0;
  double yaw_rate = 0.0;
};

struct PlannerOutput {
  RouteNode near, far;
  dataset::Command next_command = dataset::Command::kLaneFollow;
};

class AnnoBuilder {
 public:
  AnnoBuilder(int width, int height, const dataset::Weather& weather, int light_id_base, int sign_id_base);

  dataset::AnnoFrame build(const World& w, const ExpertDriver& ego, const PlannerOutput& plan, const ImuSample& imu,
                           int frame) const;
  // The same for an ego moved by any route-following agent (its path() and
  // progress() decide the affecting light / sign), with the expert-only
  // should_brake / only_ap_brake flags given.
  dataset::AnnoFrame build(const World& w, const Agent& ego, bool should_brake, bool only_ap_brake,
                           const PlannerOutput& plan, const ImuSample& imu, int frame) const;

  // Ego transform helpers (also used by the camera rendering).
  static Mat4 actor_to_world(const Actor& a);
  std::vector<dataset::Sensor> sensors(const Actor& ego) const;
  int light_id(int index) const { return light_base_ + index; }
  int sign_id(int index) const { return sign_base_ + index; }

 private:
  int width_, height_;
  dataset::Weather weather_;
  int light_base_, sign_base_;
};

// theta (compass) from a CARLA yaw in radians: (yaw + pi/2) wrapped to [0, 2 pi).
double compass_from_yaw(double yaw_rad);
// GNSS position of an actor (1.4 m behind its origin).
Vec2 gnss_position(const Actor& a);

}  // namespace dmoe::synth
