#include "dmoe/synth/world.h"

#include <algorithm>
#include <cmath>

#include "dmoe/core/error.h"
#include "synth_math.h"

namespace dmoe::synth {

using dataset::TrafficLightState;

TrafficLightState LightController::state(int group, double t) const {
  const double p = green + yellow + all_red;
  double tau = std::fmod(t + offset, cycle());
  if (tau < 0) tau += cycle();
  const int g = static_cast<int>(std::floor(tau / p));
  if (g != group) return TrafficLightState::kRed;
  const double within = tau - g * p;
  if (within < green) return TrafficLightState::kGreen;
  if (within < green + yellow) return TrafficLightState::kYellow;
  return TrafficLightState::kRed;
}

World::World(const Town& town, std::uint64_t seed) : town_(&town), rng_(seed) {}

int World::add_actor(Actor a) {
  actors_.push_back(std::move(a));
  return static_cast<int>(actors_.size()) - 1;
}

int World::add_agent(std::unique_ptr<Agent> agent, int actor_index) {
  agent->actor = actor_index;
  agents_.push_back(std::move(agent));
  actor(actor_index).agent = static_cast<int>(agents_.size()) - 1;
  return actor(actor_index).agent;
}

std::unique_ptr<Agent> World::replace_agent(int actor_index, std::unique_ptr<Agent> agent) {
  const int a = actor(actor_index).agent;
  if (a < 0) {
    add_agent(std::move(agent), actor_index);
    return nullptr;
  }
  agent->actor = actor_index;
  std::swap(agents_[static_cast<std::size_t>(a)], agent);
  return agent;
}

const Agent* World::agent_of(int actor_index) const {
  const int a = actor(actor_index).agent;
  return a < 0 ? nullptr : agents_[static_cast<std::size_t>(a)].get();
}

Agent* World::agent_of(int actor_index) {
  const int a = actor(actor_index).agent;
  return a < 0 ? nullptr : agents_[static_cast<std::size_t>(a)].get();
}

TrafficLightState World::light_state(int light_index) const {
  const TrafficLightSpec& l = town_->lights[static_cast<std::size_t>(light_index)];
  for (const auto& c : controllers_)
    if (c.junction_id == l.junction_id) return c.state(l.group, time_);
  return TrafficLightState::kGreen;
}

double World::time_to_green(int light_index) const {
  const TrafficLightSpec& l = town_->lights[static_cast<std::size_t>(light_index)];
  for (const auto& c : controllers_) {
    if (c.junction_id != l.junction_id) continue;
    if (c.state(l.group, time_) == TrafficLightState::kGreen) return 0.0;
    const double p = c.green + c.yellow + c.all_red;
    double tau = std::fmod(time_ + c.offset, c.cycle());
    if (tau < 0) tau += c.cycle();
    return std::fmod(l.group * p - tau + 2.0 * c.cycle(), c.cycle());
  }
  return 0.0;
}

int World::merge_leader(int id_a, int id_b, const std::function<int(int)>& rule) const {
  const auto key = std::minmax(id_a, id_b);
  auto it = merge_order_.find(key);
  const int leader = rule(it == merge_order_.end() ? -1 : it->second);
  merge_order_[key] = leader;
  return leader;
}

int World::merge_leader_known(int id_a, int id_b) const {
  auto it = merge_order_.find(std::minmax(id_a, id_b));
  return it == merge_order_.end() ? -1 : it->second;
}

void World::prime(double dt) {
  for (auto& a : agents_)
    if (actor(a->actor).alive) a->plan(*this, dt);
}

void World::step(double dt) {
  for (auto& h : hooks_) h(*this);
  for (auto& a : agents_)
    if (actor(a->actor).alive) a->plan(*this, dt);
  for (auto& a : agents_)
    if (actor(a->actor).alive) a->apply(*this, dt);
  time_ += dt;
}

// ---------------------------------------------------------------------------

const char* hazard_name(HazardKind k) {
  switch (k) {
    case HazardKind::kNone: return "none";
    case HazardKind::kVehicle: return "vehicle";
    case HazardKind::kWalker: return "walker";
    case HazardKind::kStatic: return "static";
    case HazardKind::kRedLight: return "red_light";
    case HazardKind::kStopSign: return "stop_sign";
    case HazardKind::kYield: return "yield";
    case HazardKind::kMerge: return "merge";
    case HazardKind::kPathEnd: return "path_end";
  }
  return "?";
}

double half_width_across(const Actor& a, double yaw) {
  const double d = a.yaw - yaw;
  return std::abs(a.extent.x() * std::sin(d)) + std::abs(a.extent.y() * std::cos(d));
}

double half_length_along(const Actor& a, double yaw) {
  const double d = a.yaw - yaw;
  return std::abs(a.extent.x() * std::cos(d)) + std::abs(a.extent.y() * std::sin(d));
}

namespace {

bool is_obstacle_class(const Actor& a) {
  return a.cls == ActorClass::kProp || a.cls == ActorClass::kStaticVehicle || a.parked;
}

void keep_nearest(std::vector<Hazard>& out, const Hazard& h) {
  for (auto& o : out) {
    if (o.kind == h.kind) {
      if (h.gap < o.gap) o = h;
      return;
    }
  }
  out.push_back(h);
}

// Index of `key` in a path's lanes starting at `from`, or -1.
int lane_index(const RoutePath& p, LaneKey key, int from = 0) {
  const auto& ls = p.lanes();
  for (int i = std::max(0, from); i < static_cast<int>(ls.size()); ++i)
    if (ls[static_cast<std::size_t>(i)] == key) return i;
  return -1;
}

}  // namespace

std::vector<Hazard> find_hazards(const DriveContext& c, DriveMemory& mem, double dt) {
  std::vector<Hazard> out;
  const World& w = c.world;
  const Actor& self = w.actor(c.self);
  const double front = self.extent.x() + self.bbx_loc.x();
  const DriveParams& P = c.params;

  // 1. Actors inside the corridor of the driven line.
  const auto& actors = w.actors();
  const Vec2 fwd = heading_vec(self.yaw);
  const double reach2 = (P.horizon + 15.0) * (P.horizon + 15.0);
  for (int i = 0; i < static_cast<int>(actors.size()); ++i) {
    if (i == c.self) continue;
    const Actor& a = actors[static_cast<std::size_t>(i)];
    if (!a.alive) continue;
    if (!P.see_ego && i == 0) continue;
    const Vec2 rel = a.pos - self.pos;
    if (rel.squaredNorm() > reach2) continue;
    if (rel.dot(fwd) < -6.0) continue;
    const double dist = rel.norm();
    RoutePath::Projection pr = c.path.project(a.pos, c.s + dist, 0.5 * dist + 8.0);
    if (pr.s <= c.s) continue;
    double path_yaw = c.path.yaw_at(pr.s);
    const double thr = self.extent.y() + half_width_across(a, path_yaw) + 0.35;
    bool inside = std::abs(pr.d - c.prof.at(pr.s)) < thr;
    if (!inside && a.cls == ActorClass::kWalker && a.speed > 0.2) {
      // Anticipate a walker stepping into the corridor within a second.
      for (double tp : {0.5, 1.0}) {
        const Vec2 q = a.pos + tp * a.speed * heading_vec(a.yaw);
        RoutePath::Projection p2 = c.path.project(q, c.s + dist, 0.5 * dist + 8.0);
        if (p2.s > c.s && std::abs(p2.d - c.prof.at(p2.s)) < self.extent.y() + a.extent.y() + 0.5) {
          inside = true;
          pr = p2;
          path_yaw = c.path.yaw_at(pr.s);
          break;
        }
      }
    }
    if (!inside) continue;
    // A vehicle that yields to us at a merge is not an obstacle while it is not ahead of us.
    if (a.cls == ActorClass::kVehicle && w.merge_leader_known(self.id, a.id) == self.id &&
        pr.s - c.s < front + a.extent.x() + 1.0)
      continue;
    Hazard h;
    h.actor = i;
    h.s = pr.s;
    h.gap = pr.s - c.s - front - half_length_along(a, path_yaw);
    h.speed = std::max(0.0, a.speed * std::cos(a.yaw - path_yaw));
    if (a.speed * std::cos(a.yaw - path_yaw) < -0.5) h.speed = a.speed * std::cos(a.yaw - path_yaw);  // oncoming
    h.kind = a.cls == ActorClass::kWalker ? HazardKind::kWalker
             : is_obstacle_class(a)       ? HazardKind::kStatic
                                          : HazardKind::kVehicle;
    if (h.kind == HazardKind::kWalker) h.speed = 0.0;
    keep_nearest(out, h);
  }

  // 2. Lights, stop signs, yield rules and merges along the next lanes.
  const int i0 = c.path.lane_index_at(c.s);
  const int nl = static_cast<int>(c.path.lanes().size());
  const Town& town = w.town();
  for (int i = i0; i < nl; ++i) {
    const double lane_end = c.path.lane_end(i);
    const double to_end = lane_end - c.s - front;  // front bumper to the end of lane i
    if (c.path.lane_begin(i) - c.s > std::max(P.horizon, 90.0)) break;
    const Lane& lane = c.path.lane_ref(i);
    const bool last = i + 1 >= nl;
    if (!last && to_end > -0.3) {
      if (lane.light_id >= 0 && P.obey_lights) {
        const auto st = w.light_state(lane.light_id);
        const bool must_stop =
            st == dataset::TrafficLightState::kRed ||
            (st == dataset::TrafficLightState::kYellow && to_end > c.v * c.v / (2.0 * 3.5) + 1.0);
        if (must_stop && to_end > -0.3) {
          Hazard h;
          h.kind = HazardKind::kRedLight;
          h.gap = to_end - P.stop_gap;
          h.actor = lane.light_id;
          h.s = lane_end;
          keep_nearest(out, h);
        }
      }
      if (lane.stop_sign_id >= 0 && P.obey_signs && mem.sign_lane_index != i) {
        const double gap = to_end - P.stop_gap;
        if (gap < -1.0) {
          mem.sign_lane_index = i;  // passed it
        } else {
          if (c.v < 0.25 && gap < 3.0) mem.stopped_time += dt;
          if (mem.stopped_time >= 1.0) {
            mem.sign_lane_index = i;
            mem.stopped_time = 0.0;
          } else {
            Hazard h;
            h.kind = HazardKind::kStopSign;
            h.gap = gap;
            h.actor = lane.stop_sign_id;
            h.s = lane_end;
            keep_nearest(out, h);
          }
        }
      }
    }
    // Yield at the approach to a connector with lower priority.
    if (lane.in_junction && lane.priority > 0 && P.yield_rules && i > 0) {
      const double s_stop = c.path.lane_begin(i);
      const double to_stop = s_stop - c.s - front;
      auto it = town.conflicts.find(lane.key);
      if (to_stop > -0.5 && it != town.conflicts.end()) {
        for (const ConflictSpec& cf : it->second) {
          const Lane& other = town.lane(cf.other);
          if (other.priority >= lane.priority) continue;
          for (int j = 0; j < static_cast<int>(actors.size()); ++j) {
            if (j == c.self) continue;
            const Actor& a = actors[static_cast<std::size_t>(j)];
            if (!a.alive || a.cls != ActorClass::kVehicle || a.parked) continue;
            const Agent* ag = w.agent_of(j);
            if (!ag || !ag->path()) continue;
            const RoutePath& op = *ag->path();
            const int k = lane_index(op, cf.other, op.lane_index_at(ag->progress()));
            if (k < 0) continue;
            const double dist = op.lane_begin(k) + cf.s_other - ag->progress();
            if (dist < -2.0 - a.extent.x()) continue;  // already past the conflict point
            // A vehicle that must stop at its red light is not a conflict.
            if (k > 0) {
              const Lane& appr = op.lane_ref(k - 1);
              const double to_line = op.lane_end(k - 1) - ag->progress() - a.extent.x();
              if (appr.light_id >= 0 && to_line > 1.0 &&
                  w.light_state(appr.light_id) != dataset::TrafficLightState::kGreen)
                continue;
            }
            if (dist < 10.0 + std::max(a.speed, 0.0) * 4.5) {
              Hazard h;
              h.kind = HazardKind::kYield;
              h.gap = to_stop - P.stop_gap;
              h.actor = j;
              h.s = s_stop;
              keep_nearest(out, h);
              break;
            }
          }
        }
      }
    }
    // Merge: who goes first is decided once per pair, by the distance to the
    // merge point, the vehicle coming from the ramp counting 8 m farther (it yields
    // when level); a scripted aggressive merger always goes first.
    if (i > i0 && lane.predecessors.size() >= 2 && c.path.lane_begin(i) - c.s < 90.0) {
      bool has_merge_pred = false;
      for (const LaneKey& pk : lane.predecessors)
        if (town.lane(pk).role == ConnectorRole::kMerge) has_merge_pred = true;
      if (has_merge_pred) {
        const LaneKey my_pred = c.path.lanes()[static_cast<std::size_t>(i - 1)];
        const bool self_ramp = town.lane(my_pred).role == ConnectorRole::kMerge;
        const double d_self = c.path.lane_begin(i) - c.s;
        for (int j = 0; j < static_cast<int>(actors.size()); ++j) {
          if (j == c.self) continue;
          const Actor& a = actors[static_cast<std::size_t>(j)];
          if (!a.alive || a.cls != ActorClass::kVehicle) continue;
          const Agent* ag = w.agent_of(j);
          if (!ag || !ag->path()) continue;
          const RoutePath& op = *ag->path();
          const int k = lane_index(op, lane.key, 1);
          if (k < 1 || op.lanes()[static_cast<std::size_t>(k - 1)] == my_pred) continue;
          const double d_other = op.lane_begin(k) - ag->progress();
          if (d_other < -40.0) continue;
          if (d_other > d_self + 80.0 && w.merge_leader_known(self.id, a.id) < 0) continue;
          const bool other_ramp = op.lane_ref(k - 1).role == ConnectorRole::kMerge;
          const bool other_aggr = ag->merges_aggressively();
          const int leader = w.merge_leader(self.id, a.id, [&](int current) {
            if (P.aggressive_merge && !other_aggr) return self.id;
            if (other_aggr && !P.aggressive_merge) return a.id;
            // The nearer to the merge point leads, the ramp vehicle counting 4 m farther;
            // a decision flips (3 m hysteresis) only while both are more than 40 m away.
            const double es = d_self + (self_ramp ? 4.0 : 0.0), eo = d_other + (other_ramp ? 4.0 : 0.0);
            const int nearer = (es < eo || (es == eo && self.id < a.id)) ? self.id : a.id;
            if (current < 0) return nearer;
            if (d_self < 40.0 || d_other < 40.0) return current;
            const double e_cur = current == self.id ? es : eo, e_oth = current == self.id ? eo : es;
            return e_cur > e_oth + 3.0 ? (current == self.id ? a.id : self.id) : current;
          });
          if (leader == self.id || P.aggressive_merge) continue;
          Hazard h;
          h.kind = HazardKind::kMerge;
          // The virtual gap, relaxed far from the merge point so the follower slows early and smoothly.
          h.gap = d_self - d_other - front - a.extent.x() - 0.5 + 0.4 * std::max(0.0, d_self - 15.0);
          h.speed = a.speed;
          h.actor = j;
          h.s = c.path.lane_begin(i);
          keep_nearest(out, h);
        }
      }
    }
  }
  if (c.path.length() - c.s < P.horizon) {
    Hazard h;
    h.kind = HazardKind::kPathEnd;
    h.gap = c.path.length() - c.s - front - 1.0;
    h.s = c.path.length();
    keep_nearest(out, h);
  }
  return out;
}

double idm_accel(const DriveContext& c, double v0, const std::vector<Hazard>& hazards, Hazard* binding) {
  const DriveParams& P = c.params;
  const double v = std::max(0.0, c.v);
  v0 = std::max(v0, 0.1);
  // Above the desired speed (a lower limit ahead, a speed cap) slow down comfortably.
  const double free = std::max(P.a_max * (1.0 - std::pow(v / v0, 4.0)), -2.0);
  double a = free;
  Hazard bind;
  for (const Hazard& h : hazards) {
    double gap0 = P.min_gap;
    if (h.kind == HazardKind::kStatic || h.kind == HazardKind::kWalker) gap0 = P.static_gap;
    if (h.kind == HazardKind::kRedLight || h.kind == HazardKind::kStopSign || h.kind == HazardKind::kYield ||
        h.kind == HazardKind::kPathEnd)
      gap0 = 0.3;
    const double s_star = gap0 + std::max(0.0, v * P.headway + v * (v - h.speed) / (2.0 * std::sqrt(P.a_max * P.b_comf)));
    const double gap = std::max(h.gap, 0.05);
    const double ah = P.a_max * (1.0 - std::pow(v / v0, 4.0) - (s_star / gap) * (s_star / gap));
    if (ah < a) {
      a = ah;
      bind = h;
    }
  }
  if (binding) *binding = bind;
  return std::clamp(a, -8.0, P.a_max);
}

double curvature_speed(const RoutePath& path, double s, double v_cap, double a_lat, double b) {
  double v = v_cap;
  for (double ds = 0.0; ds <= 50.0; ds += 2.0) {
    const double k = std::abs(path.curvature_at(s + ds));
    if (k < 1e-4) continue;
    const double vc = std::sqrt(a_lat / k);
    v = std::min(v, std::sqrt(vc * vc + 2.0 * b * ds));
  }
  return v;
}

bool band_occupied(const World& w, int self, const RoutePath& path, double s, double v, double d, double behind,
                   double ahead, int* who, bool moving_only) {
  const Actor& me = w.actor(self);
  const auto& actors = w.actors();
  const Vec2 fwd = heading_vec(me.yaw);
  const double reach = behind + ahead + 80.0;
  for (int i = 0; i < static_cast<int>(actors.size()); ++i) {
    if (i == self) continue;
    const Actor& a = actors[static_cast<std::size_t>(i)];
    if (!a.alive || a.cls == ActorClass::kWalker) continue;
    if (moving_only && (a.cls != ActorClass::kVehicle || a.parked)) continue;
    const Vec2 rel = a.pos - me.pos;
    if (rel.squaredNorm() > reach * reach) continue;
    const double dist = rel.norm();
    const double along = rel.dot(fwd);
    const RoutePath::Projection pr = path.project(a.pos, s + along, 0.5 * dist + 10.0);
    const double yaw = path.yaw_at(pr.s);
    if (std::abs(pr.d - d) > half_width_across(a, yaw) + me.extent.y() + 0.3) continue;
    const double closing = std::max(0.0, a.speed * std::cos(a.yaw - yaw) - v);
    const double ds = pr.s - s;
    const double len = half_length_along(a, yaw) + me.extent.x();
    if (ds > -(behind + 3.0 * closing) - len && ds < ahead + len) {
      if (who) *who = i;
      return true;
    }
  }
  return false;
}

}  // namespace dmoe::synth
