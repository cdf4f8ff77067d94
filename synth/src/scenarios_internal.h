// Factories and shared helpers of the scenario families (one .cpp per family).
#pragma once

#include <memory>
#include <set>

#include "dmoe/synth/scenario.h"

namespace dmoe::synth::scenarios {

std::unique_ptr<Scenario> accident(bool two_ways);
std::unique_ptr<Scenario> parked_obstacle(bool two_ways);
std::unique_ptr<Scenario> construction_obstacle();
std::unique_ptr<Scenario> signalized_left_turn();
std::unique_ptr<Scenario> signalized_right_turn();
std::unique_ptr<Scenario> non_signalized_left_turn();
std::unique_ptr<Scenario> red_light_turn();
std::unique_ptr<Scenario> stop_sign_turn();
std::unique_ptr<Scenario> highway_cut_in();
std::unique_ptr<Scenario> merger_into_slow_traffic();
std::unique_ptr<Scenario> highway_exit();
std::unique_ptr<Scenario> lane_change();
std::unique_ptr<Scenario> yield_to_emergency_vehicle();
std::unique_ptr<Scenario> pedestrian_crossing();
std::unique_ptr<Scenario> dynamic_object_crossing();
std::unique_ptr<Scenario> parking_exit();
std::unique_ptr<Scenario> no_scenario();

// Lane keys of the urban site.
inline LaneKey inbound(const UrbanSite& u, int arm, int k) { return {u.arm_road[((arm % 4) + 4) % 4], k}; }
inline LaneKey outbound(const UrbanSite& u, int arm, int k) { return {u.arm_road[((arm % 4) + 4) % 4], -k}; }

// Background life of each site. `quiet` lanes get no spawned traffic.
void urban_background(ScenarioBuilder& b, const std::set<LaneKey>& quiet, double density = 1.0);
void tjunction_background(ScenarioBuilder& b, const std::set<LaneKey>& quiet, double density = 1.0);
void highway_background(ScenarioBuilder& b, const std::set<LaneKey>& quiet, double density = 1.0);

}  // namespace dmoe::synth::scenarios
