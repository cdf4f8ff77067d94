#include "dmoe/closed_loop/infractions.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dmoe/core/py_json.h"
#include "footprint.h"

namespace dmoe::closed_loop {
namespace {

using eval::Infraction;
using synth::Actor;
using synth::ActorClass;

std::size_t slot(Infraction i) { return static_cast<std::size_t>(i); }

std::string py_number(double v) {
  std::string s;
  append_py_float(s, v);
  return s;
}

}  // namespace

double round6(double x) { return std::round(x * 1e6) / 1e6; }

std::string location_text(const synth::Vec2& p, double z) {
  return fmt::format("(x={:.3f}, y={:.3f}, z={:.3f})", p.x(), p.y(), z);
}

std::array<std::vector<std::string>, eval::kInfractionCount> RouteOutcome::lists() const {
  std::array<std::vector<std::string>, eval::kInfractionCount> out;
  for (const InfractionEvent& e : events) out[slot(e.kind)].push_back(e.message);
  return out;
}

InfractionMonitor::InfractionMonitor(const synth::World& w, RouteGeometry route, const CriteriaConfig& c,
                                     double timeout_scale, const synth::AnnoBuilder& ids)
    : route_(std::move(route)), c_(c), scale_(timeout_scale), ids_(ids) {
  s_hint_ = s_max_ = route_.s_start;
  last_pos_ = w.ego().pos;
}

void InfractionMonitor::add(Infraction k, int tick, std::string msg) {
  events_.push_back({k, tick, std::move(msg)});
}

void InfractionMonitor::finish(const std::string& status, int tick, double t) {
  if (done_) return;
  done_ = true;
  status_ = status;
  ticks_ = tick;
  time_ = t;
}

void InfractionMonitor::check_collisions(const synth::World& w, int tick, double t) {
  const Actor& ego = w.ego();
  const Footprint fe = footprint_of(ego);
  for (std::size_t i = 1; i < w.actors().size(); ++i) {
    const Actor& a = w.actors()[i];
    if (!a.alive) continue;
    if ((a.pos - ego.pos).squaredNorm() > 400.0) continue;
    if (!footprints_overlap(fe, footprint_of(a))) continue;
    auto it = last_collision_.find(a.id);
    const bool repeat = it != last_collision_.end() && t - it->second < c_.collision_repeat_s;
    last_collision_[a.id] = t;
    if (repeat) continue;
    const Infraction kind = a.cls == ActorClass::kWalker    ? Infraction::kCollisionsPedestrian
                            : a.cls == ActorClass::kVehicle ? Infraction::kCollisionsVehicle
                                                            : Infraction::kCollisionsLayout;
    add(kind, tick,
        fmt::format("Agent collided against object with type={} and id={} at {}", a.type_id, a.id,
                    location_text(ego.pos, ego.z)));
  }
}

void InfractionMonitor::check_lanes(const synth::World& w, int tick, double step_distance) {
  const Actor& ego = w.ego();
  const synth::Town& town = w.town();
  const auto hit = town.nearest_lane(ego.pos, 10.0);
  const synth::Lane* lane = hit ? &town.lane(hit->key) : nullptr;
  const bool inside = lane && hit->distance <= 0.5 * lane->width + c_.lane_margin;
  bool wrong_way = false;
  if (inside && !lane->in_junction) {
    const double route_yaw = route_.path.yaw_at(s_hint_);
    wrong_way = std::cos(lane->pose_at(hit->s).yaw - route_yaw) < -0.5;
  }
  if (!inside || wrong_way) outside_ += step_distance;

  // Red lights and stop signs: leaving an approach lane into its junction.
  if (inside && (!on_lane_ || !(hit->key == lane_))) {
    if (on_lane_ && lane->in_junction) {
      const synth::Lane& from = town.lane(lane_);
      const bool successor =
          std::find(from.successors.begin(), from.successors.end(), hit->key) != from.successors.end();
      if (successor && from.light_id >= 0 && w.light_state(from.light_id) == dataset::TrafficLightState::kRed)
        add(Infraction::kRedLight, tick,
            fmt::format("Agent ran a red light {} at {}", ids_.light_id(from.light_id),
                        location_text(ego.pos, ego.z)));
      if (successor && from.stop_sign_id >= 0 && min_speed_near_stop_ >= c_.stop_speed)
        add(Infraction::kStopInfraction, tick,
            fmt::format("Agent ran a stop with id={} at {}", ids_.sign_id(from.stop_sign_id),
                        location_text(ego.pos, ego.z)));
    }
    on_lane_ = true;
    lane_ = hit->key;
    min_speed_near_stop_ = 1e9;
  }
  if (inside && on_lane_ && hit->key == lane_ && lane->stop_sign_id >= 0 &&
      lane->length() - hit->s <= c_.stop_zone)
    min_speed_near_stop_ = std::min(min_speed_near_stop_, ego.speed);
}

void InfractionMonitor::check_min_speed(const synth::World& w, int tick, bool final) {
  const Actor& ego = w.ego();
  if (!final) {
    ego_speed_sum_ += ego.speed;
    ++ego_samples_;
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 1; i < w.actors().size(); ++i) {
      const Actor& a = w.actors()[i];
      if (!a.alive || a.cls != ActorClass::kVehicle || a.parked) continue;
      if ((a.pos - ego.pos).norm() > c_.traffic_radius) continue;
      sum += a.speed;
      ++n;
    }
    if (n > 0) {
      traffic_speed_sum_ += sum / n;
      ++traffic_samples_;
    }
  }
  auto emit = [&] {
    std::string pct = "100";  // the int 100 without background vehicles
    if (traffic_samples_ > 0 && ego_samples_ > 0) {
      const double traffic = traffic_speed_sum_ / traffic_samples_;
      if (traffic > 1e-6)
        pct = py_number(std::round(100.0 * (ego_speed_sum_ / ego_samples_) / traffic * 100.0) / 100.0);
    }
    last_min_speed_ = "Average speed is " + pct + "% of the surrounding traffic's one";
    add(Infraction::kMinSpeedInfractions, tick, last_min_speed_);
    ego_speed_sum_ = traffic_speed_sum_ = 0.0;
    ego_samples_ = traffic_samples_ = 0;
  };
  const int n = c_.min_speed_checkpoints;
  while (next_checkpoint_ <= n && progress() >= route_.length() * next_checkpoint_ / n - 1e-9) {
    emit();
    ++next_checkpoint_;
  }
  if (final && progress() > 0.95 * route_.length()) {
    if (ego_samples_ > 0)
      emit();
    else if (!last_min_speed_.empty())
      add(Infraction::kMinSpeedInfractions, tick,
          last_min_speed_);  // duplicates of the last value occur (§6.1)
  }
}

void InfractionMonitor::update(const synth::World& w, int tick, double t) {
  if (done_) return;
  const Actor& ego = w.ego();
  const double step = (ego.pos - last_pos_).norm();
  last_pos_ = ego.pos;
  driven_ += step;

  // Route progress.
  auto pr = route_.path.project(ego.pos, s_hint_, 25.0);
  if (pr.dist > c_.offroad_max) pr = route_.path.project_global(ego.pos);
  s_hint_ = pr.s;
  if (pr.dist <= c_.completion_distance && pr.s > s_max_) s_max_ = std::min(pr.s, route_.s_end);

  check_collisions(w, tick, t);
  check_lanes(w, tick, step);
  check_min_speed(w, tick, false);

  const double dt = t - time_;
  blocked_for_ = ego.speed < c_.blocked_speed ? blocked_for_ + dt : 0.0;
  const synth::Vec2 end = route_.path.pose_at(route_.s_end).p;
  const double timeout = std::max(c_.min_timeout, route_.length() / c_.timeout_speed) * scale_;

  if (progress() > c_.completion_ratio * route_.length() &&
      (ego.pos - end).norm() <= c_.completion_distance) {
    s_max_ = route_.s_end;
    completed_ = true;
    check_min_speed(w, tick, true);
    finish("Completed", tick, t);
  } else if (pr.dist > c_.offroad_max) {
    add(Infraction::kRouteDev, tick, "Agent deviated from the route at " + location_text(ego.pos, ego.z));
    check_min_speed(w, tick, true);
    finish("Failed - Agent deviated from the route", tick, t);
  } else if (blocked_for_ >= c_.blocked_time * scale_) {
    add(Infraction::kVehicleBlocked, tick, "Agent got blocked at " + location_text(ego.pos, ego.z));
    check_min_speed(w, tick, true);
    finish("Failed - Agent got blocked", tick, t);
  } else if (t >= timeout) {
    add(Infraction::kRouteTimeout, tick, "Route timeout.");
    check_min_speed(w, tick, true);
    finish("Failed - Agent timed out", tick, t);
  } else if (tick >= static_cast<int>(std::ceil(c_.max_ticks * scale_))) {
    check_min_speed(w, tick, true);
    finish("Failed - TickRuntime", tick, t);
  }
  ticks_ = tick;
  time_ = t;
}

RouteOutcome InfractionMonitor::outcome() const {
  RouteOutcome o;
  o.events = events_;
  o.completed = completed_;
  o.route_length = route_.length();
  o.duration_game = time_;
  o.driven = driven_;
  o.outside_lanes = outside_;
  o.ticks = ticks_;
  double penalty = 1.0;
  for (const InfractionEvent& e : events_) {
    switch (e.kind) {
      case Infraction::kCollisionsPedestrian:
        penalty *= c_.penalty_pedestrian;
        break;
      case Infraction::kCollisionsVehicle:
        penalty *= c_.penalty_vehicle;
        break;
      case Infraction::kCollisionsLayout:
        penalty *= c_.penalty_layout;
        break;
      case Infraction::kRedLight:
        penalty *= c_.penalty_red_light;
        break;
      case Infraction::kStopInfraction:
        penalty *= c_.penalty_stop;
        break;
      default:
        break;
    }
  }
  if (outside_ > 0.0 && driven_ > 0.0) {
    const double pct = std::min(100.0, 100.0 * outside_ / driven_);
    penalty *= 1.0 - pct / 100.0;
    o.events.push_back(
        {Infraction::kOutsideRouteLanes, ticks_,
         fmt::format("Agent went outside its route lanes for about {:.1f} meters ({:.1f}% of the "
                     "completed route)",
                     outside_, pct)});
  }
  const double route_pct = completed_ ? 100.0 : 100.0 * std::clamp(progress() / route_.length(), 0.0, 1.0);
  o.score_route = round6(route_pct);
  o.score_penalty = round6(penalty);
  o.score_composed = round6(std::max(route_pct * penalty, 0.0));
  if (!done_)
    o.status = "Started";
  else if (completed_)
    o.status = o.events.size() == 0 ? "Perfect" : "Completed";
  else
    o.status = status_;
  return o;
}

}  // namespace dmoe::closed_loop
