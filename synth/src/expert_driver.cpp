#include "dmoe/synth/expert_driver.h"

#include <algorithm>
#include <cmath>

#include "synth_math.h"

namespace dmoe::synth {
namespace {
constexpr double kWheelbase = 2.85;                 // m, Lincoln MKZ
constexpr double kMaxSteerAngle = 70.0 * kRadPerDeg;  // steer = wheel angle / 70 deg (real frame: steer -0.5 at ~35 deg)
constexpr double kMaxWheelAngle = 0.65;            // rad, what the expert commands at most
constexpr double kSteerRate = 0.9;                 // rad/s at the wheels

bool is_obstacle(const Actor& a) {
  return a.alive && (a.cls == ActorClass::kProp || a.cls == ActorClass::kStaticVehicle || a.parked);
}
}  // namespace

ExpertDriver::ExpertDriver(RoutePath path, LateralProfile prof, double s0, ExpertConfig cfg, DriveParams params)
    : path_(std::move(path)), prof_(std::move(prof)), s_(s0), cfg_(std::move(cfg)), params_(params) {}

bool ExpertDriver::should_brake() const { return a_cmd_ < -0.5 && binding_.kind != HazardKind::kNone; }

bool ExpertDriver::only_ap_brake() const {
  return should_brake() && (binding_.kind == HazardKind::kRedLight || binding_.kind == HazardKind::kStopSign ||
                            binding_.kind == HazardKind::kYield);
}

double ExpertDriver::change_length() const { return std::clamp(2.0 * v_ + 8.0, 10.0, 26.0); }

ExpertDriver::LaneRel ExpertDriver::lane_at_offset(const World& w, double s, double d) const {
  const Pose2 c = path_.pose_at(s);
  const Vec2 p = c.p + d * right_vec(c.yaw);
  const auto hit = w.town().nearest_lane(p, 0.45 * cfg_.lane_width);
  if (!hit) return LaneRel::kNone;
  const Lane& l = w.town().lane(hit->key);
  if (l.type != LaneType::kDriving) return LaneRel::kNone;
  const double cy = std::cos(l.pose_at(hit->s).yaw - c.yaw);
  if (cy > 0.5) return LaneRel::kSame;
  if (cy < -0.5) return LaneRel::kOpposite;
  return LaneRel::kNone;
}

bool ExpertDriver::oncoming_clear(const World& w, double d, double pass_length) const {
  // Time to cover pass_length from the current speed, accelerating at ~1.5 m/s^2 up to the cruise speed.
  const double v = std::max(v_, 0.0), vc = std::max(cfg_.cruise, v + 0.1), acc = 1.5;
  const double d_acc = (vc * vc - v * v) / (2.0 * acc);
  const double t_pass = pass_length <= d_acc ? (-v + std::sqrt(v * v + 2.0 * acc * pass_length)) / acc
                                             : (vc - v) / acc + (pass_length - d_acc) / vc;
  const Actor& me = w.actor(actor);
  for (int i = 0; i < static_cast<int>(w.actors().size()); ++i) {
    if (i == actor) continue;
    const Actor& a = w.actor(i);
    if (!a.alive || a.cls != ActorClass::kVehicle || a.parked) continue;
    const Vec2 rel = a.pos - me.pos;
    const double dist = rel.norm();
    if (dist > 400.0) continue;
    const double along = rel.dot(heading_vec(me.yaw));
    const auto pr = path_.project(a.pos, s_ + along, 0.5 * dist + 10.0);
    if (std::abs(pr.d - d) > 0.5 * cfg_.lane_width + a.extent.y()) continue;
    const double vrel = a.speed * std::cos(a.yaw - path_.yaw_at(pr.s));
    if (vrel >= 0.5) continue;  // moving our way: not oncoming
    const double need = pass_length + std::max(0.0, -vrel) * t_pass + 15.0;
    if (pr.s - s_ > -8.0 && pr.s - s_ < need) return false;
  }
  return true;
}

void ExpertDriver::decide(const World& w, const std::vector<Hazard>& hz, double dt) {
  const Actor& me = w.actor(actor);
  const double lw = cfg_.lane_width;
  const double d_now = prof_.at(s_);
  speed_cap_ = 1e9;

  // 0. Leaving a parking spot: wait for a gap behind, then steer out slowly.
  if (cfg_.parking_exit && park_phase_ < 2) {
    if (park_phase_ == 0) {
      park_time_ += dt;
      speed_cap_ = 0.0;
      if (park_time_ > 1.0 && !band_occupied(w, actor, path_, s_, 0.0, 0.0, 35.0, 8.0)) {
        prof_.add(s_, s_ + 9.0, 0.0);
        park_phase_ = 1;
      }
    } else {
      speed_cap_ = 3.5;
      if (s_ >= prof_.last_end() && std::abs(prof_.at(s_)) < 0.2) {
        park_phase_ = 2;
        speed_cap_ = 1e9;
      }
    }
    return;
  }

  // 1. An emergency vehicle approaching from behind in our lane: make room.
  if (cfg_.yield_emergency && ev_actor_ < 0 && !ev_done_ && ot_phase_ == Phase::kNone) {
    for (int i = 0; i < static_cast<int>(w.actors().size()); ++i) {
      const Actor& a = w.actor(i);
      if (i == actor || !a.alive || !a.emergency || !a.siren || a.parked) continue;
      const Vec2 rel = a.pos - me.pos;
      const double along = rel.dot(heading_vec(me.yaw));
      if (along > -2.0) continue;
      const auto pr = path_.project(a.pos, s_ + along, 0.5 * std::abs(along) + 10.0);
      const double behind = s_ - pr.s;
      if (behind <= 0.0 || behind > 45.0 || std::abs(pr.d - d_now) > 2.0 || a.speed < v_ + 1.0) continue;
      const double len = change_length();
      ev_home_ = d_now;
      if (lane_at_offset(w, s_ + len, d_now + lw) == LaneRel::kSame &&
          !band_occupied(w, actor, path_, s_, v_, d_now + lw, 10.0, 15.0)) {
        prof_.add(s_, s_ + len, d_now + lw);
        ev_side_ = +1;
      } else if (lane_at_offset(w, s_ + len, d_now - lw) == LaneRel::kSame &&
                 !band_occupied(w, actor, path_, s_, v_, d_now - lw, 10.0, 15.0)) {
        prof_.add(s_, s_ + len, d_now - lw);
        ev_side_ = -1;
      } else {
        prof_.add(s_, s_ + 12.0, d_now + 0.9);
        ev_side_ = +1;
        ev_pull_aside_ = true;
      }
      ev_actor_ = i;
      break;
    }
  }
  if (ev_actor_ >= 0 && !ev_done_) {
    const Actor& ev = w.actor(ev_actor_);
    const Vec2 rel = ev.pos - me.pos;
    const double along = rel.dot(heading_vec(me.yaw));
    const auto pr = path_.project(ev.pos, s_ + along, 0.5 * std::abs(along) + 10.0);
    if (!ev.alive || pr.s > s_ + me.extent.x() + ev.extent.x() + 4.0) {
      ev_done_ = true;
      if (ev_pull_aside_) prof_.add(s_, s_ + 12.0, ev_home_);
    } else if (ev_pull_aside_) {
      speed_cap_ = 3.0;
    }
  }
  const bool ev_active = ev_actor_ >= 0 && !ev_done_;

  // 2. Lane changes the route asks for.
  if (change_dir_ != 0 && s_ >= change_end_) change_dir_ = 0;
  if (change_dir_ == 0 && !ev_active && ot_phase_ == Phase::kNone && next_change_ < cfg_.lane_changes.size()) {
    const PlannedLaneChange& pc = cfg_.lane_changes[next_change_];
    if (s_ >= pc.s_min) {
      const double target = prof_.final_value() + pc.direction * lw;
      const double len = change_length();
      if (!band_occupied(w, actor, path_, s_, v_, target, 18.0, 12.0)) {
        prof_.add(s_, s_ + len, target);
        change_dir_ = pc.direction;
        change_end_ = s_ + len;
        changes_done_.push_back({s_, s_ + len, pc.direction});
        ++next_change_;
      } else if (s_ > pc.s_latest) {
        speed_cap_ = std::max(3.0, 0.6 * cfg_.cruise);
      }
    }
  }

  // 3. Overtaking a stationary obstacle.
  if (ot_phase_ == Phase::kNone && (cfg_.overtake_same || cfg_.overtake_opposite) && change_dir_ == 0 && !ev_active) {
    const Hazard* st = nullptr;
    for (const auto& h : hz)
      if (h.kind == HazardKind::kStatic && h.gap < 35.0) st = &h;
    if (st) {
      // The cluster of obstacles in our lane starting at this one.
      struct Ob {
        double a, b;
        int id;
      };
      std::vector<Ob> obs;
      for (int i = 0; i < static_cast<int>(w.actors().size()); ++i) {
        const Actor& a = w.actor(i);
        if (i == actor || !is_obstacle(a)) continue;
        const Vec2 rel = a.pos - me.pos;
        const double dist = rel.norm();
        if (dist > 80.0) continue;
        const auto pr = path_.project(a.pos, s_ + dist, 0.5 * dist + 8.0);
        const double yaw = path_.yaw_at(pr.s);
        if (std::abs(pr.d - d_now) > 0.5 * lw + half_width_across(a, yaw)) continue;
        const double hl = half_length_along(a, yaw);
        obs.push_back({pr.s - hl, pr.s + hl, i});
      }
      std::sort(obs.begin(), obs.end(), [](const Ob& x, const Ob& y) { return x.a < y.a || (x.a == y.a && x.id < y.id); });
      double end = st->s;
      std::vector<int> ids;
      for (const Ob& o : obs) {
        if (o.b < st->s - 3.0) continue;
        if (o.a > end + 15.0) break;
        end = std::max(end, o.b);
        ids.push_back(o.id);
      }
      const double s_clear = end + 4.0;
      const double d_left = d_now - lw;
      const LaneRel rel = lane_at_offset(w, st->s, d_left);
      const bool allowed = (rel == LaneRel::kSame && cfg_.overtake_same) ||
                           (rel == LaneRel::kOpposite && cfg_.overtake_opposite);
      if (allowed) {
        const double len = v_ < 1.0 ? 10.0 : change_length();
        const bool room = st->gap >= 0.55 * len || (v_ < 1.0 && st->gap > 4.0);
        bool safe;
        if (rel == LaneRel::kSame) {
          safe = !band_occupied(w, actor, path_, s_, v_, d_left, 12.0, (s_clear - s_) + 10.0, nullptr, true);
        } else {
          safe = !band_occupied(w, actor, path_, s_, v_, d_left, 5.0, (s_clear - s_) + 10.0, nullptr, true) &&
                 oncoming_clear(w, d_left, (s_clear - s_) + 2.0 * me.extent.x() + 5.0);
        }
        if (room && safe) {
          prof_.add(s_, s_ + len, d_left);
          ot_phase_ = Phase::kOut;
          ot_kind_ = rel;
          ot_home_ = d_now;
          ot_clear_ = s_clear;
          ot_obstacles_ = ids;
        }
      }
    }
  } else if (ot_phase_ == Phase::kOut && s_ >= prof_.last_end()) {
    ot_phase_ = Phase::kPass;
  } else if (ot_phase_ == Phase::kPass) {
    if (s_ - me.extent.x() > ot_clear_) {
      const double len = change_length();
      if (!band_occupied(w, actor, path_, s_, v_, ot_home_, 8.0, 15.0)) {
        prof_.add(s_, s_ + len, ot_home_);
        ot_phase_ = Phase::kBack;
      }
    }
  } else if (ot_phase_ == Phase::kBack && s_ >= prof_.last_end()) {
    ot_phase_ = Phase::kNone;
    ot_kind_ = LaneRel::kNone;
  }
}

void ExpertDriver::label(const World& w, double a_cmd) {
  Activity act;
  const Lane& lane = path_.lane_ref(path_.lane_index_at(s_));
  const bool stopping = a_cmd < -0.3 || v_ < 2.5;
  if (cfg_.parking_exit && park_phase_ < 2) {
    act.maneuver = "parking_exit";
    const Actor& me = w.actor(actor);
    for (int i = 0; i < static_cast<int>(w.actors().size()); ++i)
      if (i != actor && is_obstacle(w.actor(i)) && (w.actor(i).pos - me.pos).norm() < 9.0) act.actors.push_back(i);
  } else if (ev_actor_ >= 0 && !ev_done_) {
    act.maneuver = ev_side_ > 0 ? "yield_emergency_from_back_left" : "yield_emergency_from_back_right";
    act.actors = {ev_actor_};
  } else if ((binding_.kind == HazardKind::kWalker && (a_cmd < -1.0 || v_ < 0.5)) ||
             ((binding_.kind == HazardKind::kVehicle || binding_.kind == HazardKind::kMerge) && a_cmd < -4.0)) {
    act.maneuver = "emergency_brake";
    act.actors = {binding_.actor};
  } else if (ot_phase_ == Phase::kOut) {
    act.maneuver = ot_kind_ == LaneRel::kOpposite ? "lane_change_left_opposite_direction"
                                                  : "lane_change_left_same_direction";
    act.actors = ot_obstacles_;
    act.opposite_lane = ot_kind_ == LaneRel::kOpposite;
  } else if (ot_phase_ == Phase::kPass) {
    act.maneuver = "pass_obstacle";
    act.actors = ot_obstacles_;
    act.opposite_lane = ot_kind_ == LaneRel::kOpposite;
  } else if (ot_phase_ == Phase::kBack) {
    act.maneuver = "return_right";
    act.actors = ot_obstacles_;
    act.opposite_lane = ot_kind_ == LaneRel::kOpposite;
  } else if (change_dir_ != 0 && s_ < change_end_) {
    act.maneuver = change_dir_ < 0 ? "lane_change_left_same_direction" : "lane_change_right_same_direction";
  } else if (binding_.kind == HazardKind::kRedLight && stopping) {
    act.maneuver = "stop_at_light";
    act.lights = {binding_.actor};
  } else if (binding_.kind == HazardKind::kStopSign && stopping) {
    act.maneuver = "stop_at_sign";
    act.signs = {binding_.actor};
  } else if (binding_.kind == HazardKind::kYield && stopping) {
    act.maneuver = "yield_to_traffic";
    act.actors = {binding_.actor};
  } else if (lane.in_junction && !(lane.role == ConnectorRole::kNormal &&
                                    (lane.junction_id == w.town().highway.merge_junction ||
                                     lane.junction_id == w.town().highway.exit_junction))) {
    // (Through lanes of the highway junctions count as lane following.)
    if (lane.role == ConnectorRole::kMerge)
      act.maneuver = "merge_into_highway";
    else if (lane.role == ConnectorRole::kExit)
      act.maneuver = "exit_highway";
    else if (lane.turn == Turn::kLeft)
      act.maneuver = "turn_left_in_junction";
    else if (lane.turn == Turn::kRight)
      act.maneuver = "turn_right_in_junction";
    else
      act.maneuver = "go_straight_in_junction";
  }
  if (binding_.kind == HazardKind::kMerge && act.maneuver == "merge_into_highway") act.actors = {binding_.actor};
  activity_ = std::move(act);
}

void ExpertDriver::plan(const World& w, double dt) {
  const Actor& me = w.actor(actor);
  time_ += dt;
  s_ = path_.project(me.pos, s_, 6.0).s;
  v_ = me.speed;
  {
    DriveContext c{w, actor, path_, prof_, s_, v_, params_};
    const std::vector<Hazard> hz = find_hazards(c, mem_, dt);
    decide(w, hz, dt);
  }
  DriveContext c{w, actor, path_, prof_, s_, v_, params_};
  const std::vector<Hazard> hz = find_hazards(c, mem_, 0.0);
  const Lane& lane = path_.lane_ref(path_.lane_index_at(s_));
  const double v0 = std::min({cfg_.cruise, lane.speed_limit, curvature_speed(path_, s_, cfg_.cruise), speed_cap_});
  double a = idm_accel(c, std::max(v0, 0.0), hz, &binding_);
  if (speed_cap_ <= 0.0) {
    a = v_ > 0 ? -std::min(4.0, v_ / dt) : 0.0;
    binding_ = Hazard{};
  }
  // Comfort: throttle builds up at most 4 m/s^3; braking is immediate.
  if (a > a_cmd_) a = std::min(a, a_cmd_ + 4.0 * dt);
  a_cmd_ = a;

  // Pure pursuit on the driven line.
  const double ld = std::clamp(3.0 + 0.45 * v_, 4.0, 12.0);
  const Vec2 target = offset_pose(path_, prof_, s_ + ld).p;
  const Vec2 rel = target - me.pos;
  const double dx = rel.dot(heading_vec(me.yaw)), dy = rel.dot(right_vec(me.yaw));
  const double dist = std::max(std::hypot(dx, dy), 1.0);
  const double alpha = std::atan2(dy, dx);
  delta_cmd_ = std::clamp(std::atan(2.0 * kWheelbase * std::sin(alpha) / dist), -kMaxWheelAngle, kMaxWheelAngle);
  label(w, a_cmd_);
}

void ExpertDriver::apply(World& w, double dt) {
  Actor& me = w.actor(actor);
  delta_ += std::clamp(delta_cmd_ - delta_, -kSteerRate * dt, kSteerRate * dt);
  const double v0 = me.speed;
  const double v1 = std::max(0.0, v0 + a_cmd_ * dt);
  const double vm = 0.5 * (v0 + v1);
  const double omega = vm * std::tan(delta_) / kWheelbase;
  const double yaw_mid = me.yaw + 0.5 * omega * dt;
  me.pos += vm * dt * heading_vec(yaw_mid);
  me.yaw += omega * dt;
  me.speed = v1;
  me.accel = (v1 - v0) / dt;
  me.yaw_rate = omega;
  me.steer = std::clamp(delta_ / kMaxSteerAngle, -1.0, 1.0);
  if (a_cmd_ >= 0.0 && v1 > 0.0) {
    me.throttle = std::clamp(0.35 + a_cmd_ / 3.0, 0.0, 1.0);
    me.brake = 0.0;
  } else if (v1 <= 0.0 && a_cmd_ <= 0.0) {
    me.throttle = 0.0;
    me.brake = 1.0;
  } else {
    me.throttle = a_cmd_ > -0.4 ? 0.2 : 0.0;
    me.brake = a_cmd_ > -0.4 ? 0.0 : std::clamp(-a_cmd_ / 8.0, 0.0, 1.0);
  }
  std::uint32_t lights = me.lights & ~(dataset::light_bits::kBrake | dataset::light_bits::kLeftBlinker |
                                       dataset::light_bits::kRightBlinker);
  if (me.brake > 0.0) lights |= dataset::light_bits::kBrake;
  const int dir = prof_.direction_at(s_ + 3.0);
  if (dir < 0) lights |= dataset::light_bits::kLeftBlinker;
  if (dir > 0) lights |= dataset::light_bits::kRightBlinker;
  me.lights = lights;
}

}  // namespace dmoe::synth
