// Scenarios named as in Bench2Drive (bench2drive-format.md §5.2) plus
// NoScenario (plain lane following, a Full-set name). Each one places the ego,
// its route and the actors on one of the town's sites, configures signals,
// and declares the maneuvers its truth sidecar must show.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dmoe/synth/agents.h"
#include "dmoe/synth/catalog.h"
#include "dmoe/synth/expert_driver.h"
#include "dmoe/synth/world.h"

namespace dmoe::synth {

struct ScenarioInfo {
  std::string name;
  std::vector<std::string> towns;  // towns of its Bench2Drive routes (§5.2), preferred when available
};
// Every scenario type this world can generate, in a fixed order.
const std::vector<ScenarioInfo>& scenario_catalog();
bool is_known_scenario(const std::string& name);

// Places actors in a World.
class ScenarioBuilder {
 public:
  ScenarioBuilder(World& w, Xoshiro256ss& rng, bool night, bool fog);

  World& world;
  Xoshiro256ss& rng;
  const Town& town;
  bool night, fog;

  ExpertDriver& spawn_ego(std::vector<LaneKey> route, double s0, double v0, ExpertConfig cfg,
                          LateralProfile prof = LateralProfile(), DriveParams params = DriveParams());
  ExpertDriver& ego_driver() { return *ego_; }
  // A background vehicle on a route, returns its actor index.
  int spawn_vehicle(const Blueprint& bp, std::vector<LaneKey> route, double s0, double v0, DriveParams p,
                    LateralProfile prof = LateralProfile());
  VehicleAgent& vehicle(int actor_index);
  // A stopped "dynamic" vehicle (accident car, parked obstacle): no agent moves it.
  int spawn_parked(const Blueprint& bp, const Pose2& pose, std::uint32_t lights, bool siren = false);
  int spawn_static_vehicle(const Pose2& pose);  // a parked mesh (state "static")
  int spawn_prop(std::string_view type_id, const Pose2& pose);
  int spawn_walker(std::vector<Vec2> waypoints, double speed, std::function<bool(const World&)> start,
                   bool despawn = false);

  const Blueprint& random_vehicle(bool two_wheelers = true, bool trucks = true);
  std::vector<LaneKey> random_route(LaneKey start, double min_length, bool allow_left = false);
  // Vehicles along `route` between path s0 and s1 at random gaps, none in [skip_lo, skip_hi].
  std::vector<int> traffic(const std::vector<LaneKey>& route, double s0, double s1, double gap_lo, double gap_hi,
                           double v, double skip_lo = 1.0, double skip_hi = 0.0);
  void sidewalk_walkers(LaneKey outer_lane, int count);
  // Parked cars (static meshes) every ~6.8 m at `lateral` from the lane `ref` centre, s in [s0, s1).
  void parked_row(LaneKey ref, double lateral, double s0, double s1, double skip_lo, double skip_hi, double occupancy);
  Pose2 lane_pose(LaneKey k, double s, double lateral = 0.0) const;
  // Removes background vehicles (never the ego) for which pred holds.
  void remove_vehicles(const std::function<bool(const Actor&)>& pred);
  // Removes background vehicles within `ahead` m in front of / `behind` m behind p along heading yaw,
  // and within `lateral` m sideways.
  void clear_box(const Pose2& p, double behind, double ahead, double lateral);
  // Removes background vehicles whose route uses `lane` (the ego is never removed).
  void remove_vehicles_through(LaneKey lane);

  LightController& signal(int junction_id);
  // The light's group turns green at t_green and stays green for at least `duration` s.
  void green_from(int light_index, double t_green, double duration = 10.0);

 private:
  Actor base_vehicle(const Blueprint& bp);
  ExpertDriver* ego_ = nullptr;
};

class Scenario {
 public:
  virtual ~Scenario() = default;
  virtual void setup(ScenarioBuilder& b) = 0;
  // Maneuvers that must appear in the truth sidecar (at least one frame each).
  virtual std::vector<std::string> intended() const = 0;
  // A scenario-level maneuver that overrides the ego's own (e.g. a cut-in).
  virtual std::optional<Activity> override_label(const World&, const ExpertDriver&) const { return std::nullopt; }
  // Named actors for the truth header.
  std::vector<std::pair<std::string, std::vector<int>>> roles;
};

// Throws Error(kUsage) for an unknown name.
std::unique_ptr<Scenario> make_scenario(const std::string& name);

}  // namespace dmoe::synth
