// Overtaking scenarios: an obstacle blocks the ego's lane; the ego passes it
// through the same-direction lane (Accident, ParkedObstacle,
// ConstructionObstacle on the urban site's 2+2 arms) or through the opposing
// lane once oncoming traffic leaves a gap (the TwoWays versions on the T
// site's 1+1 east arm).
#include "scenarios_internal.h"
#include "synth_math.h"

namespace dmoe::synth::scenarios {
namespace {

namespace lb = dataset::light_bits;
constexpr std::uint32_t kHazardLights = lb::kPosition | lb::kLeftBlinker | lb::kRightBlinker;

enum class Obstacle { kAccident, kParked, kConstruction };

class ObstacleScenario : public Scenario {
 public:
  ObstacleScenario(Obstacle kind, bool two_ways) : kind_(kind), two_ways_(two_ways) {}

  std::vector<std::string> intended() const override {
    return {two_ways_ ? "lane_change_left_opposite_direction" : "lane_change_left_same_direction"};
  }

  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    ExpertConfig cfg;
    cfg.cruise = r.uniform(8.0, 9.5);
    LaneKey lane;
    std::vector<LaneKey> route;
    double s0;
    if (!two_ways_) {
      const UrbanSite& u = b.town.urban;
      cfg.lane_width = u.lane_width;
      cfg.overtake_same = true;
      const int arm = r.range_modulo(1, 3);
      lane = outbound(u, arm, 2);
      route = {lane};
      s0 = r.uniform(6.0, 14.0);
      b.spawn_ego(route, s0, r.uniform(6.0, 8.0), cfg);
      place_obstacle(b, lane, s0 + r.uniform(52.0, 62.0));
      // Oncoming traffic and the rest of the site; the ego's lane stays free.
      urban_background(b, {lane, outbound(u, arm, 1)});
      b.remove_vehicles_through(outbound(u, arm, 1));  // no steady flow into the passing lane
      // Sometimes a car in the left lane that the ego has to let pass first.
      if (r.chance(0.6)) {
        DriveParams p;
        p.cruise = r.uniform(10.5, 12.0);
        b.spawn_vehicle(b.random_vehicle(false), {outbound(u, arm, 1)}, s0 - r.uniform(8.0, 22.0), p.cruise, p);
      }
      b.traffic({outbound(u, arm, 1)}, s0 + 90.0, 220.0, 30.0, 50.0, 9.0);
    } else {
      const TSite& t = b.town.tjunction;
      cfg.lane_width = t.lane_width;
      cfg.overtake_opposite = true;
      lane = {t.east_road, 1};
      route = {lane, t.e_to_w, {t.west_road, -1}};
      const double len = b.town.lane(lane).length();
      s0 = r.uniform(90.0, 130.0);
      b.spawn_ego(route, s0, r.uniform(6.0, 8.0), cfg);
      const double s_obs = s0 + r.uniform(42.0, 52.0);
      place_obstacle(b, lane, s_obs);
      // Oncoming traffic on the opposing lane: one or two cars that pass the
      // obstacle around the time the ego reaches it, then a long gap.
      const LaneKey opp{t.east_road, -1};
      const double u_obs = len - s_obs;  // the obstacle's position along the opposing lane
      DriveParams p;
      p.cruise = r.uniform(8.0, 9.5);
      std::vector<int> oncoming;
      oncoming.push_back(b.spawn_vehicle(b.random_vehicle(), {opp}, std::max(5.0, u_obs - r.uniform(20.0, 35.0)),
                                         p.cruise, p));
      if (r.chance(0.5))
        oncoming.push_back(b.spawn_vehicle(b.random_vehicle(), {opp}, std::max(2.0, u_obs - r.uniform(45.0, 55.0)),
                                           p.cruise, p));
      roles.push_back({"oncoming", oncoming});
      // Following traffic behind the ego.
      p.cruise = cfg.cruise;
      b.spawn_vehicle(b.random_vehicle(), route, std::max(1.0, s0 - r.uniform(25.0, 40.0)), p.cruise, p);
      // Nothing else feeds the opposing lane (W->E, stem->E) so the gap stays open.
      tjunction_background(b, {lane, opp, {t.west_road, 1}, {t.stem_road, 1}}, 0.7);
      b.remove_vehicles_through(t.w_to_e);
      b.remove_vehicles_through(t.stem_to_e);
    }
  }

 private:
  void place_obstacle(ScenarioBuilder& b, LaneKey lane, double s) {
    Xoshiro256ss& r = b.rng;
    std::vector<int> ids;
    switch (kind_) {
      case Obstacle::kAccident: {
        // Warning triangle, a police car with its lights on, two crashed cars.
        ids.push_back(b.spawn_prop("static.prop.warningaccident", b.lane_pose(lane, s - 17.0, r.uniform(-0.3, 0.3))));
        Pose2 pol = b.lane_pose(lane, s - 9.0, 0.2);
        ids.push_back(b.spawn_parked(police_car(), pol,
                                     lb::kPosition | lb::kLowBeam | lb::kSpecial1 | lb::kSpecial2, true));
        Pose2 c1 = b.lane_pose(lane, s, 0.25);
        c1.yaw += r.uniform(0.2, 0.35);
        ids.push_back(b.spawn_parked(b.random_vehicle(false, false), c1, kHazardLights));
        Pose2 c2 = b.lane_pose(lane, s + 6.0, 0.15);
        c2.yaw -= r.uniform(0.2, 0.35);
        ids.push_back(b.spawn_parked(b.random_vehicle(false, false), c2, kHazardLights));
        break;
      }
      case Obstacle::kParked: {
        ids.push_back(b.spawn_parked(b.random_vehicle(false), b.lane_pose(lane, s, r.uniform(0.3, 0.6)), kHazardLights));
        if (r.chance(0.5)) ids.push_back(b.spawn_prop("static.prop.warningaccident", b.lane_pose(lane, s - 10.0, 0.0)));
        break;
      }
      case Obstacle::kConstruction: {
        const double w = b.town.lane(lane).width;
        ids.push_back(b.spawn_prop("static.prop.warningconstruction", b.lane_pose(lane, s - 16.0, 0.0)));
        for (double ds = -12.0; ds <= 12.0; ds += 4.0)
          ids.push_back(b.spawn_prop("static.prop.constructioncone",
                                     b.lane_pose(lane, s + ds, -0.5 * w + 0.45 + (ds < -6.0 ? (ds + 12.0) * 0.15 : 0.9))));
        Pose2 tw = b.lane_pose(lane, s + 2.0, 0.5);
        ids.push_back(b.spawn_prop("static.prop.trafficwarning", tw));
        break;
      }
    }
    roles.push_back({"obstacle", ids});
  }

  Obstacle kind_;
  bool two_ways_;
};

}  // namespace

std::unique_ptr<Scenario> accident(bool two_ways) {
  return std::make_unique<ObstacleScenario>(Obstacle::kAccident, two_ways);
}
std::unique_ptr<Scenario> parked_obstacle(bool two_ways) {
  return std::make_unique<ObstacleScenario>(Obstacle::kParked, two_ways);
}
std::unique_ptr<Scenario> construction_obstacle() {
  return std::make_unique<ObstacleScenario>(Obstacle::kConstruction, false);
}

}  // namespace dmoe::synth::scenarios
