// The simulated world: a town, its traffic-light controllers, and the actors
// (ego first) with the agents that move them. Stepping is two-phase (every
// agent plans from the same snapshot, then all apply), at a fixed internal
// step (0.05 s; frames are written every 0.1 s = 10 Hz, bench2drive-format.md §1.3).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/core/random.h"
#include "dmoe/dataset/anno_frame.h"
#include "dmoe/synth/route_path.h"
#include "dmoe/synth/town.h"

namespace dmoe::synth {

enum class ActorClass : std::uint8_t { kVehicle, kStaticVehicle, kWalker, kProp };

struct Actor {
  int id = 0;  // actor id (written as a string)
  ActorClass cls = ActorClass::kVehicle;
  ActorKind kind = ActorKind::kCar;
  std::string type_id, base_type, color;
  unsigned char rgb[3] = {128, 128, 128};
  Vec3 extent = Vec3::Zero();   // half sizes
  Vec3 bbx_loc = Vec3::Zero();  // box centre in the actor frame
  int semantic_tag = 14;
  std::string gender, age;  // walkers

  Vec2 pos = Vec2::Zero();  // actor origin, world
  double z = 0.0;
  double yaw = 0.0;  // rad
  double speed = 0.0;     // forward speed m/s
  double accel = 0.0;     // longitudinal m/s^2
  double yaw_rate = 0.0;  // rad/s, > 0 turning right
  double throttle = 0.0, steer = 0.0, brake = 0.0;
  std::uint32_t lights = 0;  // VehicleLightState bits
  bool emergency = false;    // special_type == 'emergency'
  bool siren = false;
  bool parked = false;       // a stopped "dynamic" obstacle (accident car, parked obstacle)
  bool alive = true;
  int agent = -1;  // index into World agents, -1 if none
};

class World;

// Moves one actor.
class Agent {
 public:
  virtual ~Agent() = default;
  virtual void plan(const World& w, double dt) = 0;  // decide from the snapshot (no writes to other actors)
  virtual void apply(World& w, double dt) = 0;       // integrate own actor
  // Route-following agents expose their path and progress (others: nullptr).
  virtual const RoutePath* path() const { return nullptr; }
  virtual double progress() const { return 0.0; }
  // Never yields at merges (scripted cut-ins).
  virtual bool merges_aggressively() const { return false; }
  int actor = -1;
};

// A signalised junction's fixed-time controller: groups take turns
// green -> yellow -> all-red.
struct LightController {
  int junction_id = -1;
  int groups = 2;
  double green = 10.0, yellow = 2.0, all_red = 1.0;
  double offset = 0.0;  // seconds added to the world time
  dataset::TrafficLightState state(int group, double t) const;
  double cycle() const { return groups * (green + yellow + all_red); }
};

class World {
 public:
  World(const Town& town, std::uint64_t seed);

  const Town& town() const { return *town_; }
  double time() const { return time_; }
  Xoshiro256ss& rng() { return rng_; }

  int add_actor(Actor a);  // returns its index; actors[0] must be the ego
  int add_agent(std::unique_ptr<Agent> agent, int actor_index);
  // Puts `agent` in the place of the agent moving `actor_index` (same slot in
  // the step order) and returns the one it replaces (nullptr when none: then
  // the new one is added). The closed-loop harness drives the ego this way.
  std::unique_ptr<Agent> replace_agent(int actor_index, std::unique_ptr<Agent> agent);
  Actor& actor(int i) { return actors_[static_cast<std::size_t>(i)]; }
  const Actor& actor(int i) const { return actors_[static_cast<std::size_t>(i)]; }
  const std::vector<Actor>& actors() const { return actors_; }
  std::vector<Actor>& actors() { return actors_; }
  const Agent* agent_of(int actor_index) const;
  Agent* agent_of(int actor_index);
  const Actor& ego() const { return actors_.front(); }
  Actor& ego() { return actors_.front(); }
  int next_actor_id() { return next_id_++; }
  void set_next_actor_id(int id) { next_id_ = id; }

  std::vector<LightController>& controllers() { return controllers_; }
  dataset::TrafficLightState light_state(int light_index) const;
  // Time (s) until the light next turns green (0 if green now).
  double time_to_green(int light_index) const;

  // Who goes first where two lanes merge. The pair's record is updated by
  // `rule(current leader id or -1)` at every query; the rule is a symmetric,
  // idempotent function of the snapshot, so both vehicles agree within a step.
  int merge_leader(int id_a, int id_b, const std::function<int(int)>& rule) const;
  // The recorded leader of a pair, or -1 when none was decided yet.
  int merge_leader_known(int id_a, int id_b) const;

  // Hooks run at the start of every step (scenario triggers).
  void on_step(std::function<void(World&)> hook) { hooks_.push_back(std::move(hook)); }
  void step(double dt);
  // Lets every agent plan once without moving (so the state at t = 0 has decisions).
  void prime(double dt);

 private:
  const Town* town_;
  Xoshiro256ss rng_;
  double time_ = 0.0;
  int next_id_ = 100;
  std::vector<Actor> actors_;
  std::vector<std::unique_ptr<Agent>> agents_;
  std::vector<LightController> controllers_;
  std::vector<std::function<void(World&)>> hooks_;
  mutable std::map<std::pair<int, int>, int> merge_order_;
};

// ---- shared driving logic (NPC vehicles and the expert ego) ----

enum class HazardKind : std::uint8_t {
  kNone, kVehicle, kWalker, kStatic, kRedLight, kStopSign, kYield, kMerge, kPathEnd
};
const char* hazard_name(HazardKind k);

struct Hazard {
  HazardKind kind = HazardKind::kNone;
  double gap = 1e9;      // free distance from the front bumper, m
  double speed = 0.0;    // leader speed along the path
  int actor = -1;        // actor index (or light / sign index for kRedLight / kStopSign)
  double s = 0.0;        // path s of the obstacle / stop point
};

struct DriveParams {
  double cruise = 10.0;      // desired speed
  double a_max = 2.0;        // IDM acceleration
  double b_comf = 3.0;       // IDM comfortable deceleration
  double headway = 1.2;      // s
  double min_gap = 2.5;      // m, to moving vehicles
  double static_gap = 7.0;   // m, to stationary obstacles (room to steer around)
  double stop_gap = 0.8;     // m, to stop lines
  bool obey_lights = true;
  bool obey_signs = true;
  bool yield_rules = true;
  bool see_ego = true;
  bool aggressive_merge = false;  // ignores other vehicles at merges
  double horizon = 60.0;
};

// Memory for stop signs (per agent).
struct DriveMemory {
  int sign_lane_index = -1;  // path lane index whose stop sign was satisfied
  double stopped_time = 0.0;
};

struct DriveContext {
  const World& world;
  int self = 0;
  const RoutePath& path;
  const LateralProfile& prof;
  double s = 0.0;
  double v = 0.0;
  const DriveParams& params;
};

// Every hazard ahead on the driven line (the nearest of each kind).
std::vector<Hazard> find_hazards(const DriveContext& c, DriveMemory& mem, double dt);
// IDM acceleration toward `v0` given hazards; `binding` receives the hazard
// that limits it (kind kNone when free driving).
double idm_accel(const DriveContext& c, double v0, const std::vector<Hazard>& hazards, Hazard* binding);
// Speed allowed by the path curvature ahead (lateral acceleration limit).
double curvature_speed(const RoutePath& path, double s, double v_cap, double a_lat = 2.0, double b = 2.0);
// True when a vehicle occupies the band around lateral offset `d` of `path`
// from `behind` m behind to `ahead` m ahead of s (used for lane-change gaps).
// Vehicles approaching from behind count over `behind + 3 * closing speed`.
bool band_occupied(const World& w, int self, const RoutePath& path, double s, double v, double d, double behind,
                   double ahead, int* who = nullptr, bool moving_only = false);
// Half extent of an actor's box across a direction of heading `yaw` (for corridor tests).
double half_width_across(const Actor& a, double yaw);
double half_length_along(const Actor& a, double yaw);

}  // namespace dmoe::synth
