#include "dmoe/closed_loop/vehicle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dmoe::closed_loop {

KinematicEgo::KinematicEgo(const VehicleConfig& c, synth::RoutePath path, double s0)
    : c_(c), path_(std::move(path)), s_(s0) {}

void KinematicEgo::apply(synth::World& w, double dt) {
  synth::Actor& me = w.actor(actor);
  const double max_wheel = c_.max_wheel_angle_deg * std::numbers::pi / 180.0;
  const double target = std::clamp(control_.steer, -1.0, 1.0) * max_wheel;
  wheel_ += std::clamp(target - wheel_, -c_.steer_rate * dt, c_.steer_rate * dt);
  const double v0 = me.speed;
  double a = c_.throttle_accel * std::clamp(control_.throttle, 0.0, 1.0) -
             c_.brake_decel * std::clamp(control_.brake, 0.0, 1.0) - c_.drag * v0 -
             (v0 > 0.0 ? c_.rolling : 0.0);
  const double v1 = std::clamp(v0 + a * dt, 0.0, c_.max_speed);
  const double vm = 0.5 * (v0 + v1);
  const double omega = vm * std::tan(wheel_) / c_.wheelbase;
  const double yaw_mid = me.yaw + 0.5 * omega * dt;
  me.pos += vm * dt * synth::heading_vec(yaw_mid);
  me.yaw += omega * dt;
  me.speed = v1;
  me.accel = (v1 - v0) / dt;
  me.yaw_rate = omega;
  me.steer = std::clamp(control_.steer, -1.0, 1.0);
  me.throttle = std::clamp(control_.throttle, 0.0, 1.0);
  me.brake = std::clamp(control_.brake, 0.0, 1.0);
  std::uint32_t lights = me.lights & ~dataset::light_bits::kBrake;
  if (me.brake > 0.0) lights |= dataset::light_bits::kBrake;
  me.lights = lights;
  const auto pr = path_.project(me.pos, s_, 20.0);
  s_ = pr.s;
}

}  // namespace dmoe::closed_loop
