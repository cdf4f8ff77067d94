#include <algorithm>

#include "dmoe/core/error.h"
#include "scenarios_internal.h"

namespace dmoe::synth {

const std::vector<ScenarioInfo>& scenario_catalog() {
  // Towns of each type's Bench2Drive routes (bench2drive-format.md §5.2).
  static const std::vector<ScenarioInfo> kAll = {
      {"Accident", {"Town12", "Town13", "Town10HD", "Town03"}},
      {"ParkedObstacle", {"Town12", "Town06", "Town05", "Town15"}},
      {"ConstructionObstacle", {"Town12", "Town06", "Town04"}},
      {"AccidentTwoWays", {"Town12", "Town13", "Town15", "Town05"}},
      {"ParkedObstacleTwoWays", {"Town12", "Town13", "Town11", "Town03"}},
      {"SignalizedJunctionLeftTurn", {"Town12"}},
      {"SignalizedJunctionRightTurn", {"Town12", "Town05", "Town15"}},
      {"NonSignalizedJunctionLeftTurn", {"Town12", "Town03"}},
      {"HighwayCutIn", {"Town12", "Town13"}},
      {"MergerIntoSlowTraffic", {"Town12", "Town13"}},
      {"HighwayExit", {"Town12", "Town13"}},
      {"LaneChange", {"Town12"}},
      {"YieldToEmergencyVehicle", {"Town13", "Town03"}},
      {"PedestrianCrossing", {"Town12", "Town07", "Town03", "Town04", "Town11"}},
      {"DynamicObjectCrossing", {"Town12", "Town01", "Town02", "Town11", "Town15"}},
      {"ParkingExit", {"Town12", "Town13", "Town03"}},
      {"VanillaSignalizedTurnEncounterRedLight", {"Town12", "Town13"}},
      {"VanillaNonSignalizedTurnEncounterStopsign", {"Town12", "Town13"}},
      {"NoScenario", {"Town12", "Town13", "Town01", "Town02", "Town04", "Town05", "Town06", "Town07", "Town10HD"}},
  };
  return kAll;
}

bool is_known_scenario(const std::string& name) {
  const auto& c = scenario_catalog();
  return std::any_of(c.begin(), c.end(), [&](const ScenarioInfo& i) { return i.name == name; });
}

std::unique_ptr<Scenario> make_scenario(const std::string& name) {
  using namespace scenarios;
  if (name == "Accident") return accident(false);
  if (name == "AccidentTwoWays") return accident(true);
  if (name == "ParkedObstacle") return parked_obstacle(false);
  if (name == "ParkedObstacleTwoWays") return parked_obstacle(true);
  if (name == "ConstructionObstacle") return construction_obstacle();
  if (name == "SignalizedJunctionLeftTurn") return signalized_left_turn();
  if (name == "SignalizedJunctionRightTurn") return signalized_right_turn();
  if (name == "NonSignalizedJunctionLeftTurn") return non_signalized_left_turn();
  if (name == "VanillaSignalizedTurnEncounterRedLight") return red_light_turn();
  if (name == "VanillaNonSignalizedTurnEncounterStopsign") return stop_sign_turn();
  if (name == "HighwayCutIn") return highway_cut_in();
  if (name == "MergerIntoSlowTraffic") return merger_into_slow_traffic();
  if (name == "HighwayExit") return highway_exit();
  if (name == "LaneChange") return lane_change();
  if (name == "YieldToEmergencyVehicle") return yield_to_emergency_vehicle();
  if (name == "PedestrianCrossing") return pedestrian_crossing();
  if (name == "DynamicObjectCrossing") return dynamic_object_crossing();
  if (name == "ParkingExit") return parking_exit();
  if (name == "NoScenario") return no_scenario();
  throw Error(ExitCode::kUsage, "", "scenarios", "unknown scenario '" + name + "'");
}

namespace scenarios {

void urban_background(ScenarioBuilder& b, const std::set<LaneKey>& quiet, double density) {
  const UrbanSite& u = b.town.urban;
  b.signal(u.junction_id);
  const double gap_lo = 28.0 / density, gap_hi = 55.0 / density;
  for (int a = 0; a < 4; ++a) {
    for (int k = 1; k <= 2; ++k) {
      const LaneKey in = inbound(u, a, k), out = outbound(u, a, k);
      const double len = b.town.lane(in).length();
      if (!quiet.count(in)) b.traffic(b.random_route(in, 300.0), 15.0, len - 20.0, gap_lo, gap_hi, 9.0);
      if (!quiet.count(out)) b.traffic({out}, 25.0, len - 20.0, gap_lo * 1.3, gap_hi * 1.3, 9.0);
    }
  }
  const int pa = u.parking_arm;
  const LaneKey ref = outbound(u, pa, 2);
  if (!quiet.count({u.arm_road[pa], -3}))
    b.parked_row(ref, 0.5 * (u.lane_width + 2.6), 12.0, b.town.lane(ref).length() - 10.0, 1.0, 0.0, 0.55);
  for (int a = 0; a < 4; ++a)
    if (b.rng.chance(0.6)) b.sidewalk_walkers(outbound(u, a, 2), 1);
}

void tjunction_background(ScenarioBuilder& b, const std::set<LaneKey>& quiet, double density) {
  const TSite& t = b.town.tjunction;
  const double gap_lo = 35.0 / density, gap_hi = 70.0 / density;
  for (int road : {t.east_road, t.west_road, t.stem_road}) {
    const LaneKey in{road, 1}, out{road, -1};
    const double len = b.town.lane(in).length();
    if (!quiet.count(in)) b.traffic(b.random_route(in, 300.0, true), 20.0, len - 25.0, gap_lo, gap_hi, 9.0);
    if (!quiet.count(out)) b.traffic({out}, 30.0, len - 20.0, gap_lo, gap_hi, 9.0);
    if (b.rng.chance(0.5)) b.sidewalk_walkers(out, 1);
  }
}

void highway_background(ScenarioBuilder& b, const std::set<LaneKey>& quiet, double density) {
  const HighwaySite& h = b.town.highway;
  const double gap_lo = 45.0 / density, gap_hi = 90.0 / density;
  for (int k = 1; k <= 3; ++k) {
    const LaneKey l1{h.h1, -k};
    if (!quiet.count(l1)) {
      const std::vector<LaneKey> route = {l1, h.merge_conn[k - 1], {h.h2, -k}, h.exit_through[k - 1], {h.h3, -k}};
      b.traffic(route, 10.0, 560.0, gap_lo, gap_hi, 13.0 + 2.0 * (3 - k));
    }
  }
}

}  // namespace scenarios
}  // namespace dmoe::synth
