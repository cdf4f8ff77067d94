#include "dmoe/dataset/scenario_types.h"

#include <algorithm>

namespace dmoe::dataset {
namespace {

constexpr AbilityMask O = ability_bit(Ability::kOvertaking);
constexpr AbilityMask M = ability_bit(Ability::kMerging);
constexpr AbilityMask E = ability_bit(Ability::kEmergencyBrake);
constexpr AbilityMask G = ability_bit(Ability::kGiveWay);
constexpr AbilityMask T = ability_bit(Ability::kTrafficSigns);

// bench2drive-format.md §5.2, row by row (sorted by XML type name).
// Clip names differ for two types (§1.2): TJunction, LaneChange.
constexpr std::array<ScenarioType, kScenarioTypeCount> kTypes = {{
    {"Accident", "Accident", O},
    {"AccidentTwoWays", "AccidentTwoWays", O},
    {"BlockedIntersection", "BlockedIntersection", E | T},
    {"ConstructionObstacle", "ConstructionObstacle", O},
    {"ConstructionObstacleTwoWays", "ConstructionObstacleTwoWays", O},
    {"ControlLoss", "ControlLoss", E},
    {"CrossingBicycleFlow", "CrossingBicycleFlow", M | T},
    {"DynamicObjectCrossing", "DynamicObjectCrossing", E},
    {"EnterActorFlow", "EnterActorFlow", M | T},
    {"HardBreakRoute", "HardBreakRoute", E},
    {"HazardAtSideLane", "HazardAtSideLane", O},
    {"HazardAtSideLaneTwoWays", "HazardAtSideLaneTwoWays", O},
    {"HighwayCutIn", "HighwayCutIn", M},
    {"HighwayExit", "HighwayExit", M},
    {"InterurbanActorFlow", "InterurbanActorFlow", M},
    {"InterurbanAdvancedActorFlow", "InterurbanAdvancedActorFlow", M},
    {"InvadingTurn", "InvadingTurn", G},
    {"MergerIntoSlowTraffic", "MergerIntoSlowTraffic", M},
    {"MergerIntoSlowTrafficV2", "MergerIntoSlowTrafficV2", M},
    {"NonSignalizedJunctionLeftTurn", "NonSignalizedJunctionLeftTurn", M | T},
    {"NonSignalizedJunctionLeftTurnEnterFlow", "NonSignalizedJunctionLeftTurnEnterFlow", M | T},
    {"NonSignalizedJunctionRightTurn", "NonSignalizedJunctionRightTurn", M | T},
    {"OppositeVehicleRunningRedLight", "OppositeVehicleRunningRedLight", E | T},
    {"OppositeVehicleTakingPriority", "OppositeVehicleTakingPriority", E | T},
    {"ParkedObstacle", "ParkedObstacle", O},
    {"ParkedObstacleTwoWays", "ParkedObstacleTwoWays", O},
    {"ParkingCrossingPedestrian", "ParkingCrossingPedestrian", E},
    {"ParkingCutIn", "ParkingCutIn", E},
    {"ParkingExit", "ParkingExit", M},
    {"PedestrianCrossing", "PedestrianCrossing", E | T},
    {"SequentialLaneChange", "LaneChange", M},
    {"SignalizedJunctionLeftTurn", "SignalizedJunctionLeftTurn", M | T},
    {"SignalizedJunctionLeftTurnEnterFlow", "SignalizedJunctionLeftTurnEnterFlow", M | T},
    {"SignalizedJunctionRightTurn", "SignalizedJunctionRightTurn", M | T},
    {"StaticCutIn", "StaticCutIn", E},
    {"T_Junction", "TJunction", T},
    {"VanillaNonSignalizedTurn", "VanillaNonSignalizedTurn", T},
    {"VanillaNonSignalizedTurnEncounterStopsign", "VanillaNonSignalizedTurnEncounterStopsign", T},
    {"VanillaSignalizedTurnEncounterGreenLight", "VanillaSignalizedTurnEncounterGreenLight", T},
    {"VanillaSignalizedTurnEncounterRedLight", "VanillaSignalizedTurnEncounterRedLight", T},
    {"VehicleOpensDoorTwoWays", "VehicleOpensDoorTwoWays", O},
    {"VehicleTurningRoute", "VehicleTurningRoute", E | T},
    {"VehicleTurningRoutePedestrian", "VehicleTurningRoutePedestrian", E | T},
    {"YieldToEmergencyVehicle", "YieldToEmergencyVehicle", G},
}};

constexpr ScenarioType kNoScenarioType{kNoScenario, kNoScenario, 0};

struct Alias {
  std::string_view from, to;
};
// Names accepted besides the XML types: the two clip names (§1.2) and the
// ability-dict typos before B2D commit c644989 (§5.2, B2D issue #112).
constexpr std::array<Alias, 6> kAliases = {{
    {"TJunction", "T_Junction"},
    {"LaneChange", "SequentialLaneChange"},
    {"VehicleOpenDoorTwoWays", "VehicleOpensDoorTwoWays"},
    {"MergeIntoSlowTraffic", "MergerIntoSlowTraffic"},
    {"ParkingCrossingPedestrain", "ParkingCrossingPedestrian"},
    {"VanillaNonSignalizedTurnEncouterStopsign", "VanillaNonSignalizedTurnEncounterStopsign"},
}};

const ScenarioType* lookup_exact(std::string_view name) {
  auto it = std::lower_bound(kTypes.begin(), kTypes.end(), name,
                             [](const ScenarioType& t, std::string_view n) { return t.name < n; });
  if (it != kTypes.end() && it->name == name) return &*it;
  if (name == kNoScenario) return &kNoScenarioType;
  return nullptr;
}

const ScenarioType* lookup(std::string_view name) {
  if (const ScenarioType* t = lookup_exact(name)) return t;
  for (const Alias& a : kAliases)
    if (a.from == name) return lookup_exact(a.to);
  return nullptr;
}

}  // namespace

const char* ability_name(Ability a) {
  switch (a) {
    case Ability::kOvertaking:
      return "Overtaking";
    case Ability::kMerging:
      return "Merging";
    case Ability::kEmergencyBrake:
      return "Emergency_Brake";
    case Ability::kGiveWay:
      return "Give_Way";
    case Ability::kTrafficSigns:
      return "Traffic_Signs";
  }
  return "?";
}

std::optional<Ability> ability_from_name(std::string_view name) {
  for (Ability a : kAllAbilities)
    if (name == ability_name(a)) return a;
  return std::nullopt;
}

std::vector<Ability> ScenarioType::ability_list() const {
  std::vector<Ability> out;
  for (Ability a : kAllAbilities)
    if (has(a)) out.push_back(a);
  return out;
}

std::span<const ScenarioType> scenario_types() { return kTypes; }
const ScenarioType& no_scenario_type() { return kNoScenarioType; }

std::optional<std::string_view> canonical_scenario_type(std::string_view name) {
  if (const ScenarioType* t = lookup(name)) return t->name;
  return std::nullopt;
}

std::optional<ScenarioType> find_scenario_type(std::string_view name) {
  if (const ScenarioType* t = lookup(name)) return *t;
  return std::nullopt;
}

std::optional<AbilityMask> scenario_abilities(std::string_view name) {
  if (const ScenarioType* t = lookup(name)) return t->abilities;
  return std::nullopt;
}

}  // namespace dmoe::dataset
