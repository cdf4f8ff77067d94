#include <algorithm>
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/synth/scenario.h"
#include "synth_math.h"

namespace dmoe::synth {

namespace lb = dataset::light_bits;

ScenarioBuilder::ScenarioBuilder(World& w, Xoshiro256ss& r, bool night_, bool fog_)
    : world(w), rng(r), town(w.town()), night(night_), fog(fog_) {}

Actor ScenarioBuilder::base_vehicle(const Blueprint& bp) {
  Actor a;
  a.id = world.next_actor_id();
  a.cls = ActorClass::kVehicle;
  a.kind = bp.kind;
  a.type_id = std::string(bp.type_id);
  a.base_type = std::string(bp.base_type);
  a.extent = Vec3(bp.ex, bp.ey, bp.ez);
  a.bbx_loc = Vec3(0.0, 0.0, bp.bbx_z);
  a.semantic_tag = bp.semantic_tag;
  a.color = random_color(rng, a.rgb);
  a.emergency = bp.kind == ActorKind::kAmbulance || bp.kind == ActorKind::kPolice || bp.kind == ActorKind::kFiretruck;
  if (night) a.lights |= lb::kPosition | lb::kLowBeam;
  if (fog) a.lights |= lb::kFog;
  return a;
}

ExpertDriver& ScenarioBuilder::spawn_ego(std::vector<LaneKey> route, double s0, double v0, ExpertConfig cfg,
                                         LateralProfile prof, DriveParams params) {
  if (!world.actors().empty()) throw Error(ExitCode::kSoftware, "", "ego", "the ego must be the first actor");
  Actor a = base_vehicle(ego_blueprint());
  a.color = "0,0,0";
  a.rgb[0] = a.rgb[1] = a.rgb[2] = 0;
  RoutePath path(town, std::move(route));
  const Pose2 q = offset_pose(path, prof, s0);
  a.pos = q.p;
  a.yaw = q.yaw;
  a.speed = v0;
  const int idx = world.add_actor(a);
  auto drv = std::make_unique<ExpertDriver>(std::move(path), std::move(prof), s0, std::move(cfg), params);
  ego_ = drv.get();
  world.add_agent(std::move(drv), idx);
  return *ego_;
}

int ScenarioBuilder::spawn_vehicle(const Blueprint& bp, std::vector<LaneKey> route, double s0, double v0, DriveParams p,
                                   LateralProfile prof) {
  Actor a = base_vehicle(bp);
  RoutePath path(town, std::move(route));
  const Pose2 q = offset_pose(path, prof, s0);
  a.pos = q.p;
  a.yaw = q.yaw;
  a.speed = v0;
  if (a.emergency) {
    a.siren = true;
    a.lights |= lb::kPosition | lb::kLowBeam | lb::kSpecial1 | lb::kSpecial2;
  }
  const int idx = world.add_actor(a);
  world.add_agent(std::make_unique<VehicleAgent>(std::move(path), s0, v0, p, std::move(prof)), idx);
  return idx;
}

VehicleAgent& ScenarioBuilder::vehicle(int actor_index) {
  auto* ag = dynamic_cast<VehicleAgent*>(world.agent_of(actor_index));
  if (!ag) throw Error(ExitCode::kSoftware, "", "actor", "not a vehicle agent");
  return *ag;
}

int ScenarioBuilder::spawn_parked(const Blueprint& bp, const Pose2& pose, std::uint32_t lights, bool siren) {
  Actor a = base_vehicle(bp);
  a.pos = pose.p;
  a.yaw = pose.yaw;
  a.parked = true;
  a.brake = 1.0;
  a.lights = lights;
  a.siren = siren;
  return world.add_actor(a);
}

int ScenarioBuilder::spawn_static_vehicle(const Pose2& pose) {
  const ParkedMesh& m = rng.pick_modulo(parked_meshes());
  Actor a;
  a.id = world.next_actor_id();
  a.cls = ActorClass::kStaticVehicle;
  a.kind = ActorKind::kParkedCar;
  a.type_id = std::string(m.mesh_path);
  a.extent = Vec3(m.ex, m.ey, m.ez);
  a.bbx_loc = Vec3(0.0, 0.0, m.bbx_z);
  a.semantic_tag = 14;
  random_color(rng, a.rgb);
  a.pos = pose.p;
  a.yaw = pose.yaw;
  a.brake = 1.0;
  return world.add_actor(a);
}

int ScenarioBuilder::spawn_prop(std::string_view type_id, const Pose2& pose) {
  const PropBlueprint& p = prop(type_id);
  Actor a;
  a.id = world.next_actor_id();
  a.cls = ActorClass::kProp;
  a.kind = p.kind;
  a.type_id = std::string(p.type_id);
  a.extent = Vec3(p.ex, p.ey, p.ez);
  a.bbx_loc = Vec3(0.0, 0.0, p.bbx_z);
  a.semantic_tag = 0;
  a.rgb[0] = 230;
  a.rgb[1] = 110;
  a.rgb[2] = 20;
  a.pos = pose.p;
  a.yaw = pose.yaw;
  return world.add_actor(a);
}

int ScenarioBuilder::spawn_walker(std::vector<Vec2> waypoints, double speed, std::function<bool(const World&)> start,
                                  bool despawn) {
  const WalkerBlueprint wb = random_walker(rng);
  Actor a;
  a.id = world.next_actor_id();
  a.cls = ActorClass::kWalker;
  a.kind = ActorKind::kWalker;
  a.type_id = wb.type_id;
  a.gender = wb.gender;
  a.age = wb.age;
  a.extent = Vec3(wb.ex, wb.ey, wb.ez);
  a.bbx_loc = Vec3::Zero();
  a.z = wb.ez;  // walker origin at the box centre
  a.semantic_tag = 12;
  random_color(rng, a.rgb);
  a.pos = waypoints.front();
  if (waypoints.size() > 1) {
    const Vec2 d = waypoints[1] - waypoints[0];
    a.yaw = std::atan2(d.y(), d.x());
  }
  const int idx = world.add_actor(a);
  world.add_agent(std::make_unique<WalkerAgent>(std::move(waypoints), speed, std::move(start), despawn), idx);
  return idx;
}

const Blueprint& ScenarioBuilder::random_vehicle(bool two_wheelers, bool trucks) {
  const auto& all = background_vehicles();
  for (int tries = 0; tries < 50; ++tries) {
    const Blueprint& b = rng.pick_modulo(all);
    if (!two_wheelers && (b.kind == ActorKind::kMotorcycle || b.kind == ActorKind::kBicycle)) continue;
    if (!trucks && b.kind == ActorKind::kTruck) continue;
    return b;
  }
  return all.front();
}

std::vector<LaneKey> ScenarioBuilder::random_route(LaneKey start, double min_length, bool allow_left) {
  std::vector<LaneKey> r = {start};
  double len = town.lane(start).length();
  while (len < min_length) {
    const Lane& l = town.lane(r.back());
    std::vector<LaneKey> options;
    for (const LaneKey& k : l.successors) {
      const Lane& n = town.lane(k);
      if (n.role == ConnectorRole::kMerge) continue;
      if (!allow_left && n.turn == Turn::kLeft) continue;
      options.push_back(k);
    }
    if (options.empty()) break;
    r.push_back(rng.pick_modulo(options));
    len += town.lane(r.back()).length();
  }
  return r;
}

std::vector<int> ScenarioBuilder::traffic(const std::vector<LaneKey>& route, double s0, double s1, double gap_lo,
                                          double gap_hi, double v, double skip_lo, double skip_hi) {
  std::vector<int> out;
  RoutePath path(town, route);
  s1 = std::min(s1, path.length() - 5.0);
  double s = s0 + rng.uniform(0.0, gap_lo);
  DriveParams p;
  while (s < s1) {
    if (!(s >= skip_lo && s <= skip_hi)) {
      p.cruise = v * rng.uniform(0.85, 1.1);
      out.push_back(spawn_vehicle(random_vehicle(), route, s, p.cruise, p));
    }
    s += rng.uniform(gap_lo, gap_hi);
  }
  return out;
}

void ScenarioBuilder::sidewalk_walkers(LaneKey outer_lane, int count) {
  const Lane& l = town.lane(outer_lane);
  for (int i = 0; i < count; ++i) {
    const double s0 = rng.uniform(10.0, std::max(20.0, l.length() - 40.0));
    const double len = rng.uniform(15.0, 35.0);
    const bool forward = rng.chance(0.5);
    const double lat = l.width / 2.0 + 1.5 + (l.type == LaneType::kParking ? 0.3 : 0.0);
    std::vector<Vec2> wp;
    for (double s = 0; s <= len; s += 5.0) {
      const double at = forward ? s0 + s : s0 + len - s;
      wp.push_back(lane_pose(outer_lane, at, lat).p);
    }
    spawn_walker(std::move(wp), rng.uniform(1.0, 1.5), nullptr);
  }
}

void ScenarioBuilder::parked_row(LaneKey ref, double lateral, double s0, double s1, double skip_lo, double skip_hi,
                                 double occupancy) {
  for (double s = s0; s < s1; s += 6.8) {
    if (s > skip_lo - 6.0 && s < skip_hi + 6.0) continue;
    if (!rng.chance(occupancy)) continue;
    spawn_static_vehicle(lane_pose(ref, s, lateral + rng.uniform(-0.12, 0.12)));
  }
}

Pose2 ScenarioBuilder::lane_pose(LaneKey k, double s, double lateral) const {
  const Pose2 q = town.lane(k).pose_at(s);
  return {q.p + lateral * right_vec(q.yaw), q.yaw};
}

void ScenarioBuilder::remove_vehicles(const std::function<bool(const Actor&)>& pred) {
  for (std::size_t i = 1; i < world.actors().size(); ++i) {
    Actor& a = world.actors()[i];
    if (a.cls == ActorClass::kVehicle && !a.parked && a.alive && pred(a)) a.alive = false;
  }
}

void ScenarioBuilder::clear_box(const Pose2& p, double behind, double ahead, double lateral) {
  remove_vehicles([&](const Actor& a) {
    const Vec2 d = a.pos - p.p;
    const double along = d.dot(heading_vec(p.yaw)), side = d.dot(right_vec(p.yaw));
    return along > -behind && along < ahead && std::abs(side) < lateral;
  });
}

void ScenarioBuilder::remove_vehicles_through(LaneKey lane) {
  for (std::size_t i = 1; i < world.actors().size(); ++i) {
    Actor& a = world.actors()[i];
    if (a.cls != ActorClass::kVehicle || a.parked || !a.alive) continue;
    const Agent* ag = world.agent_of(static_cast<int>(i));
    if (!ag || !ag->path()) continue;
    const auto& ls = ag->path()->lanes();
    if (std::find(ls.begin(), ls.end(), lane) != ls.end()) a.alive = false;
  }
}

LightController& ScenarioBuilder::signal(int junction_id) {
  for (auto& c : world.controllers())
    if (c.junction_id == junction_id) return c;
  LightController c;
  c.junction_id = junction_id;
  c.offset = rng.uniform(0.0, c.cycle());
  world.controllers().push_back(c);
  return world.controllers().back();
}

void ScenarioBuilder::green_from(int light_index, double t_green, double duration) {
  const TrafficLightSpec& l = town.lights[static_cast<std::size_t>(light_index)];
  LightController& c = signal(l.junction_id);
  c.green = std::max(c.green, duration);
  const double p = c.green + c.yellow + c.all_red;
  double off = std::fmod(l.group * p - t_green, c.cycle());
  if (off < 0) off += c.cycle();
  c.offset = off;
}

}  // namespace dmoe::synth
