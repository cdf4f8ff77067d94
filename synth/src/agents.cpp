#include "dmoe/synth/agents.h"

#include <algorithm>
#include <cmath>

#include "synth_math.h"

namespace dmoe::synth {

VehicleAgent::VehicleAgent(RoutePath path, double s0, double v0, DriveParams params, LateralProfile prof)
    : path_(std::move(path)), prof_(std::move(prof)), s_(s0), v_(v0), params_(params) {}

void VehicleAgent::plan(const World& w, double dt) {
  const Actor& self = w.actor(actor);
  if (self.parked || hold) {
    a_cmd_ = v_ > 0 ? -std::min(6.0, v_ / dt) : 0.0;
    return;
  }
  if (forced_speed >= 0.0) {
    a_cmd_ = std::clamp((forced_speed - v_) / 1.0, -6.0, 3.0);
    return;
  }
  DriveContext c{w, actor, path_, prof_, s_, v_, params_};
  const std::vector<Hazard> hz = find_hazards(c, mem_, dt);
  const Lane& lane = path_.lane_ref(path_.lane_index_at(s_));
  const double v0 = std::min({params_.cruise, lane.speed_limit, curvature_speed(path_, s_, params_.cruise)});
  a_cmd_ = idm_accel(c, v0, hz, nullptr);
}

void VehicleAgent::apply(World& w, double dt) {
  Actor& a = w.actor(actor);
  double v_new = std::max(0.0, v_ + a_cmd_ * dt);
  const double acc = (v_new - v_) / dt;
  s_ += 0.5 * (v_ + v_new) * dt;
  v_ = v_new;
  const Pose2 q = offset_pose(path_, prof_, s_);
  a.yaw_rate = dt > 0 ? wrap_pi(q.yaw - a.yaw) / dt : 0.0;
  a.pos = q.p;
  a.yaw = q.yaw;
  a.speed = v_;
  a.accel = acc;
  a.brake = acc < -0.5 ? std::min(1.0, -acc / 8.0) : (v_ < 0.05 && !a.parked ? 1.0 : 0.0);
  a.throttle = acc > 0.05 ? std::min(1.0, 0.3 + acc / 3.0) : (v_ > 0.5 && acc > -0.5 ? 0.3 : 0.0);
  std::uint32_t lights = a.lights & ~(dataset::light_bits::kBrake | dataset::light_bits::kLeftBlinker |
                                      dataset::light_bits::kRightBlinker);
  if (acc < -1.0 || (v_ < 0.05 && !a.parked)) lights |= dataset::light_bits::kBrake;
  const int dir = prof_.direction_at(s_ + 3.0);
  if (dir < 0) lights |= dataset::light_bits::kLeftBlinker;
  if (dir > 0) lights |= dataset::light_bits::kRightBlinker;
  if (a.parked) lights = a.lights;
  a.lights = lights;
  if (despawn_at_end && s_ >= path_.length() - 0.5) a.alive = false;
}

WalkerAgent::WalkerAgent(std::vector<Vec2> waypoints, double speed, std::function<bool(const World&)> start,
                         bool despawn_at_end)
    : wp_(std::move(waypoints)), speed_(speed), start_(std::move(start)), despawn_(despawn_at_end) {}

void WalkerAgent::plan(const World& w, double) {
  if (!started_ && (!start_ || start_(w))) started_ = true;
}

void WalkerAgent::apply(World& w, double dt) {
  Actor& a = w.actor(actor);
  if (!started_ || next_ >= wp_.size()) {
    a.speed = 0.0;
    if (started_ && despawn_) a.alive = false;
    return;
  }
  double step = speed_ * dt;
  while (step > 0 && next_ < wp_.size()) {
    const Vec2 d = wp_[next_] - a.pos;
    const double len = d.norm();
    if (len <= step) {
      a.pos = wp_[next_];
      step -= len;
      ++next_;
    } else {
      a.pos += d / len * step;
      a.yaw = std::atan2(d.y(), d.x());
      step = 0;
    }
  }
  a.speed = next_ < wp_.size() ? speed_ : 0.0;
}

}  // namespace dmoe::synth
