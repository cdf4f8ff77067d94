// Walkers crossing (PedestrianCrossing: a group crossing mid-block in view;
// DynamicObjectCrossing: a walker darting out between parked cars), leaving a
// parking spot (ParkingExit), and plain lane following (NoScenario).
#include <cmath>

#include "scenarios_internal.h"
#include "synth_math.h"

namespace dmoe::synth::scenarios {
namespace {

DriveParams cruise(double v) {
  DriveParams p;
  p.cruise = v;
  return p;
}

// Starts when the ego comes within `dist` (2D) of `p`.
std::function<bool(const World&)> ego_within(Vec2 p, double dist) {
  return [p, dist](const World& w) { return (w.ego().pos - p).norm() < dist; };
}

class Crossing : public Scenario {
 public:
  explicit Crossing(bool dynamic) : dynamic_(dynamic) {}
  std::vector<std::string> intended() const override { return {"emergency_brake"}; }

  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const UrbanSite& u = b.town.urban;
    const double w = u.lane_width;
    ExpertConfig cfg;
    cfg.cruise = r.uniform(8.5, 9.5);
    cfg.lane_width = w;
    const int arm = dynamic_ ? u.parking_arm : r.range_modulo(1, 3);
    const LaneKey lane = outbound(u, arm, 2);
    const double s0 = r.uniform(6.0, 12.0);
    b.spawn_ego({lane}, s0, r.uniform(7.5, 8.5), cfg);
    std::vector<int> walkers;
    const double left_edge = -(0.5 * w + 3.0 * w + 1.8);
    if (!dynamic_) {
      const double sx = s0 + r.uniform(48.0, 58.0);
      const int n = r.range_modulo(1, 3);
      for (int i = 0; i < n; ++i) {
        const double ds = r.uniform(-1.2, 1.2);
        const Vec2 a = b.lane_pose(lane, sx + ds, 0.5 * w + 1.8 + 0.6 * i).p;
        const Vec2 c = b.lane_pose(lane, sx + ds, left_edge).p;
        walkers.push_back(b.spawn_walker({a, c}, r.uniform(1.3, 1.7), ego_within(a, r.uniform(24.0, 28.0))));
      }
      urban_background(b, {lane, outbound(u, arm, 1), inbound(u, arm, 1), inbound(u, arm, 2)}, 0.8);
    } else {
      const double sx = s0 + r.uniform(42.0, 52.0);
      const double park = 0.5 * (w + 2.6);
      // Occluding parked cars on both sides of the gap the walker comes out of.
      b.spawn_static_vehicle(b.lane_pose(lane, sx - 4.2, park));
      b.spawn_static_vehicle(b.lane_pose(lane, sx + 4.2, park));
      b.parked_row(lane, park, 12.0, b.town.lane(lane).length() - 10.0, sx - 8.0, sx + 8.0, 0.7);
      const Vec2 a = b.lane_pose(lane, sx, park + 0.3).p;
      const Vec2 c = b.lane_pose(lane, sx, left_edge).p;
      walkers.push_back(b.spawn_walker({a, c}, r.uniform(2.2, 2.8), ego_within(a, r.uniform(17.0, 19.0))));
      urban_background(b, {lane, outbound(u, arm, 1), {u.arm_road[arm], -3}}, 0.8);
    }
    roles.push_back({"walker", walkers});
    b.clear_box(b.lane_pose(lane, s0), 10.0, 80.0, 1.5 * w);
  }

 private:
  bool dynamic_;
};

class ParkingExit : public Scenario {
 public:
  std::vector<std::string> intended() const override { return {"parking_exit"}; }
  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    const UrbanSite& u = b.town.urban;
    const double w = u.lane_width;
    const int arm = u.parking_arm;
    const LaneKey lane = outbound(u, arm, 2);
    const double park = 0.5 * (w + 2.6);
    ExpertConfig cfg;
    cfg.cruise = r.uniform(8.0, 9.0);
    cfg.lane_width = w;
    cfg.parking_exit = true;
    const double s0 = r.uniform(50.0, 80.0);
    b.spawn_ego({lane}, s0, 0.0, cfg, LateralProfile(park));
    std::vector<int> parked;
    parked.push_back(b.spawn_static_vehicle(b.lane_pose(lane, s0 - 7.6, park)));
    parked.push_back(b.spawn_static_vehicle(b.lane_pose(lane, s0 + 12.0, park)));
    b.parked_row(lane, park, 12.0, b.town.lane(lane).length() - 10.0, s0 - 10.0, s0 + 10.0, 0.7);
    roles.push_back({"parked", parked});
    urban_background(b, {lane, {u.arm_road[arm], -3}}, 0.8);
    // Traffic in the lane the ego joins, approaching from behind.
    std::vector<int> traffic;
    traffic.push_back(b.spawn_vehicle(b.random_vehicle(false), {lane}, std::max(1.0, s0 - r.uniform(22.0, 35.0)), 8.0,
                                      cruise(8.5)));
    roles.push_back({"lane_traffic", traffic});
  }
};

class NoScenario : public Scenario {
 public:
  std::vector<std::string> intended() const override { return {"lane_follow"}; }
  void setup(ScenarioBuilder& b) override {
    Xoshiro256ss& r = b.rng;
    ExpertConfig cfg;
    cfg.cruise = r.uniform(8.0, 10.0);
    const int where = r.range_modulo(0, 2);
    if (where == 0) {
      // The T site's long east arm with its curve.
      const TSite& t = b.town.tjunction;
      cfg.lane_width = t.lane_width;
      const LaneKey lane{t.east_road, -1};
      const double s0 = r.uniform(15.0, 60.0);
      b.spawn_ego({lane}, s0, cfg.cruise, cfg);
      tjunction_background(b, {lane});
      b.spawn_vehicle(b.random_vehicle(), {lane}, s0 + r.uniform(30.0, 45.0), cfg.cruise, cruise(cfg.cruise));
    } else if (where == 1) {
      const HighwaySite& h = b.town.highway;
      cfg.lane_width = h.lane_width;
      cfg.cruise = r.uniform(13.0, 16.0);
      const int k = r.range_modulo(1, 3);
      const double s0 = r.uniform(50.0, 200.0);
      b.spawn_ego(main_route(h, k), s0, cfg.cruise, cfg);
      highway_background(b, {}, 0.8);
      b.clear_box(b.lane_pose({h.h1, -k}, s0), 20.0, 30.0, 0.5 * h.lane_width + 0.5);
    } else {
      // Straight through the urban junction on a green light.
      const UrbanSite& u = b.town.urban;
      cfg.lane_width = u.lane_width;
      const int a = r.range_modulo(0, 3);
      const int k = r.range_modulo(1, 2);
      const LaneKey in = inbound(u, a, k);
      const double len = b.town.lane(in).length();
      const double s0 = len - r.uniform(60.0, 80.0);
      b.spawn_ego({in, u.conn[a][k - 1], outbound(u, a + 2, k)}, s0, cfg.cruise, cfg);
      b.green_from(u.light[a], -2.0, 16.0);
      urban_background(b, {in}, 0.8);
    }
  }

 private:
  static std::vector<LaneKey> main_route(const HighwaySite& h, int k) {
    return {{h.h1, -k}, h.merge_conn[k - 1], {h.h2, -k}, h.exit_through[k - 1], {h.h3, -k}};
  }
};

}  // namespace

std::unique_ptr<Scenario> pedestrian_crossing() { return std::make_unique<Crossing>(false); }
std::unique_ptr<Scenario> dynamic_object_crossing() { return std::make_unique<Crossing>(true); }
std::unique_ptr<Scenario> parking_exit() { return std::make_unique<ParkingExit>(); }
std::unique_ptr<Scenario> no_scenario() { return std::make_unique<NoScenario>(); }

}  // namespace dmoe::synth::scenarios
