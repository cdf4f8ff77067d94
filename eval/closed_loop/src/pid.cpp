#include "dmoe/closed_loop/pid.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "dmoe/core/error.h"

namespace dmoe::closed_loop {
namespace {

double degrees(double rad) { return rad * 180.0 / std::numbers::pi; }

}  // namespace

PidController::PidController(const PidGains& g) : g_(g) { reset(); }

void PidController::reset() { window_.assign(static_cast<std::size_t>(g_.n), 0.0); }

double PidController::step(double error) {
  window_.push_back(error);
  window_.pop_front();
  const double integral =
      std::accumulate(window_.begin(), window_.end(), 0.0) / static_cast<double>(window_.size());
  const double derivative =
      window_.size() >= 2 ? window_[window_.size() - 1] - window_[window_.size() - 2] : 0.0;
  return g_.kp * error + g_.ki * integral + g_.kd * derivative;
}

DriveMoeController::DriveMoeController(DriveMoeControllerConfig c) : c_(c), turn_(c.turn), speed_(c.speed) {}

void DriveMoeController::reset() {
  turn_.reset();
  speed_.reset();
}

Control DriveMoeController::control(std::span<const Vec2> wp, double speed, ControlTrace* trace) {
  if (wp.size() <= static_cast<std::size_t>(c_.speed_wp_to))
    throw Error(
        ExitCode::kDataErr, "", "waypoints",
        "the DriveMoE controller needs at least " + std::to_string(c_.speed_wp_to + 1) + " waypoints");
  ControlTrace t;
  t.desired_speed =
      c_.speed_factor *
      (wp[static_cast<std::size_t>(c_.speed_wp_to)] - wp[static_cast<std::size_t>(c_.speed_wp_from)]).norm();
  t.brake = t.desired_speed < c_.brake_speed || speed / t.desired_speed > c_.brake_ratio;
  const double delta = std::clamp(t.desired_speed - speed, 0.0, c_.clip_delta);
  double throttle = std::clamp(speed_.step(delta), 0.0, c_.max_throttle);
  if (t.brake) throttle = 0.0;

  t.aim_distance = t.desired_speed < c_.aim_speed ? c_.aim_slow : c_.aim_fast;
  t.aim = wp.back();
  for (const Vec2& p : wp)
    if (p.norm() >= t.aim_distance) {
      t.aim = p;
      break;
    }
  t.angle = degrees(std::atan2(t.aim.y(), t.aim.x())) / 90.0;
  if (speed < c_.min_speed_steer) t.angle = 0.0;
  Control out;
  out.steer = std::clamp(turn_.step(t.angle), -1.0, 1.0);
  out.brake = t.brake ? 1.0 : 0.0;
  // Agent post-processing.
  out.throttle = std::clamp(throttle, 0.0, c_.max_throttle);
  const double threshold = std::abs(out.steer) > c_.turn_steer ? c_.turn_speed : c_.straight_speed;
  const double max_throttle = speed > threshold ? c_.capped_throttle : c_.max_throttle;
  out.throttle = std::min(out.throttle, max_throttle);
  if (out.brake > 0.5) out.throttle = 0.0;
  if (trace) *trace = t;
  return out;
}

TcpController::TcpController(TcpControllerConfig c) : c_(c), turn_(c.turn), speed_(c.speed) {}

void TcpController::reset() {
  turn_.reset();
  speed_.reset();
}

Control TcpController::control(std::span<const Vec2> wp_ego, const Vec2& target_ego, double speed,
                               ControlTrace* trace) {
  if (wp_ego.size() < 2)
    throw Error(ExitCode::kDataErr, "", "waypoints", "the TCP controller needs at least 2 waypoints");
  // TCP's frame: x right, y forward.
  std::vector<Vec2> wp;
  wp.reserve(wp_ego.size());
  for (const Vec2& p : wp_ego) wp.emplace_back(p.y(), p.x());
  const Vec2 target(target_ego.y(), target_ego.x());
  auto tcp_angle = [](const Vec2& v) {
    return degrees(std::numbers::pi / 2 - std::atan2(v.y(), v.x())) / 90.0;
  };

  ControlTrace t;
  const std::size_t pairs = wp.size() - 1;
  double best_norm = 1e5;
  Vec2 aim = wp[0];
  for (std::size_t i = 0; i < pairs; ++i) {
    t.desired_speed += (wp[i + 1] - wp[i]).norm() * c_.speed_factor;
    const double norm = ((wp[i + 1] + wp[i]) / 2.0).norm();
    if (std::abs(c_.aim_dist - best_norm) > std::abs(c_.aim_dist - norm)) {
      aim = wp[i];
      best_norm = norm;
    }
  }
  t.desired_speed /= static_cast<double>(pairs);
  const Vec2 aim_last = wp[wp.size() - 1] - wp[wp.size() - 2];
  const double angle = tcp_angle(aim), angle_last = tcp_angle(aim_last), angle_target = tcp_angle(target);
  t.used_target = std::abs(angle_target) < std::abs(angle) ||
                  (std::abs(angle_target - angle_last) > c_.angle_thresh && target.y() < c_.dist_thresh);
  t.angle = t.used_target ? angle_target : angle;
  t.aim = Vec2(aim.y(), aim.x());
  t.aim_distance = best_norm;

  Control out;
  out.steer = std::clamp(turn_.step(t.angle), -1.0, 1.0);
  t.brake = t.desired_speed < c_.brake_speed || speed / t.desired_speed > c_.brake_ratio;
  const double delta = std::clamp(t.desired_speed - speed, 0.0, c_.clip_delta);
  out.throttle = std::clamp(speed_.step(delta), 0.0, c_.max_throttle);
  if (t.brake) out.throttle = 0.0;
  out.brake = t.brake ? 1.0 : 0.0;
  // Agent side (uniad_b2d_agent.py / vad_b2d_agent.py).
  if (out.brake < c_.min_brake) out.brake = 0.0;
  if (out.throttle > out.brake) out.brake = 0.0;
  if (c_.throttle_off_speed && speed > *c_.throttle_off_speed) out.throttle = 0.0;
  if (trace) *trace = t;
  return out;
}

}  // namespace dmoe::closed_loop
