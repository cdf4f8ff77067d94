#include "dmoe/rules/skill_schemes.h"

#include <algorithm>
#include <array>
#include <mutex>

#include "dmoe/core/error.h"

namespace dmoe::rules {
namespace {

using dataset::Ability;

// drivemoe-implementation.md §3.2, 6-expert table, names exactly as written
// there (clip names LaneChange / TJunction included; canonicalized below).
struct Row {
  Skill skill;
  std::array<std::string_view, 15> names;
};
constexpr std::array<Row, 6> kDriveMoE6 = {{
    {Skill::kMerging,
     {"CrossingBicycleFlow", "EnterActorFlow", "HighwayExit", "InterurbanActorFlow", "HighwayCutIn",
      "InterurbanAdvancedActorFlow", "MergerIntoSlowTraffic", "MergerIntoSlowTrafficV2",
      "NonSignalizedJunctionLeftTurn", "NonSignalizedJunctionRightTurn",
      "NonSignalizedJunctionLeftTurnEnterFlow", "LaneChange", "SignalizedJunctionLeftTurn",
      "SignalizedJunctionRightTurn", "SignalizedJunctionLeftTurnEnterFlow"}},
    {Skill::kParkingExit, {"ParkingExit"}},
    {Skill::kOvertaking,
     {"Accident", "AccidentTwoWays", "ConstructionObstacle", "ConstructionObstacleTwoWays",
      "HazardAtSideLane", "HazardAtSideLaneTwoWays", "ParkedObstacle", "ParkedObstacleTwoWays",
      "VehicleOpensDoorTwoWays"}},
    {Skill::kEmergencyBrake,
     {"BlockedIntersection", "DynamicObjectCrossing", "HardBreakRoute", "OppositeVehicleTakingPriority",
      "OppositeVehicleRunningRedLight", "ParkingCutIn", "PedestrianCrossing", "ParkingCrossingPedestrian",
      "StaticCutIn", "VehicleTurningRoute", "VehicleTurningRoutePedestrian", "ControlLoss"}},
    {Skill::kGiveway, {"InvadingTurn", "YieldToEmergencyVehicle"}},
    {Skill::kTrafficSign,
     {"TJunction", "VanillaSignalizedTurnEncounterGreenLight", "VanillaSignalizedTurnEncounterRedLight",
      "VanillaNonSignalizedTurn", "VanillaNonSignalizedTurnEncounterStopsign"}},
}};

// §3.1 grouping: the released classes move these two to GIVEWAY.
constexpr std::array<std::string_view, 2> kGivewayIn7 = {"HighwayCutIn", "InterurbanAdvancedActorFlow"};

// §3.2 13-expert variant: own ids on top of the six.
struct Own {
  std::string_view name;
  int id;
};
constexpr std::array<Own, 8> kScenario13Own = {{
    {"SignalizedJunctionLeftTurn", 6},
    {"SignalizedJunctionRightTurn", 7},
    {"VehicleTurningRoute", 8},
    {"VehicleTurningRoutePedestrian", 9},
    {"OppositeVehicleTakingPriority", 10},
    {"NonSignalizedJunctionLeftTurn", 11},
    {"NonSignalizedJunctionRightTurn", 11},
    {"OppositeVehicleRunningRedLight", 12},
}};

struct Tables {
  std::array<ScenarioSkills, dataset::kScenarioTypeCount> rows{};
};

std::size_t type_index(std::string_view canonical) {
  const auto types = dataset::scenario_types();
  for (std::size_t i = 0; i < types.size(); ++i)
    if (types[i].name == canonical) return i;
  throw Error(ExitCode::kSoftware, "", "skill tables", "not a scenario type: " + std::string(canonical));
}

Tables build_tables() {
  Tables t;
  const auto types = dataset::scenario_types();
  std::array<bool, dataset::kScenarioTypeCount> seen{};
  for (std::size_t i = 0; i < types.size(); ++i) {
    t.rows[i].canonical = types[i].name;
    t.rows[i].abilities = types[i].abilities;
    t.rows[i].scenario44 = static_cast<int>(i);
  }
  for (const Row& r : kDriveMoE6)
    for (std::string_view n : r.names) {
      if (n.empty()) continue;
      const auto c = dataset::canonical_scenario_type(n);
      if (!c)
        throw Error(ExitCode::kSoftware, "", "skill tables",
                    "unknown name in the 6-expert table: " + std::string(n));
      const std::size_t i = type_index(*c);
      if (seen[i]) throw Error(ExitCode::kSoftware, "", "skill tables", "listed twice: " + std::string(n));
      seen[i] = true;
      t.rows[i].drivemoe6 = r.skill;
      t.rows[i].drivemoe7 = r.skill;
      t.rows[i].scenario13 = static_cast<int>(r.skill);
    }
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (!seen[i])
      throw Error(ExitCode::kSoftware, "", "skill tables",
                  "not in the 6-expert table: " + std::string(types[i].name));
  for (std::string_view n : kGivewayIn7)
    t.rows[type_index(*dataset::canonical_scenario_type(n))].drivemoe7 = Skill::kGiveway;
  for (const Own& o : kScenario13Own)
    t.rows[type_index(*dataset::canonical_scenario_type(o.name))].scenario13 = o.id;
  return t;
}

const Tables& tables() {
  static const Tables t = build_tables();
  return t;
}

}  // namespace

std::optional<ScenarioSkills> scenario_skills(std::string_view scenario_name) {
  const auto c = dataset::canonical_scenario_type(scenario_name);
  if (!c || *c == dataset::kNoScenario) return std::nullopt;
  return tables().rows[type_index(*c)];
}

std::vector<std::string> scheme_labels(SkillScheme s, const ScenarioSkills& k) {
  switch (s) {
    case SkillScheme::kB2d5: {
      std::vector<std::string> out;
      for (Ability a : dataset::kAllAbilities)
        if (k.abilities & dataset::ability_bit(a)) out.emplace_back(dataset::ability_name(a));
      return out;
    }
    case SkillScheme::kDriveMoE6:
      return {skill_name(k.drivemoe6)};
    case SkillScheme::kDriveMoE7:
      return {skill_name(k.drivemoe7)};
    case SkillScheme::kScenario13:
      return {std::string(labels::scheme_classes(s)[static_cast<std::size_t>(k.scenario13)].name)};
    case SkillScheme::kScenario44:
      return {std::string(k.canonical)};
  }
  return {};
}

ActivePart find_active_part(Skill cls, const std::vector<TriggerSet>& triggers, const ActivePartOptions& o) {
  ActivePart p;
  const std::size_t n = triggers.size();
  if (n == 0) {
    p.how = "none";
    return p;
  }
  TriggerSet want;
  for (Trigger t : o.triggers[static_cast<std::size_t>(cls)]) want.set(static_cast<std::size_t>(t));
  bool found = false;
  for (std::size_t i = 0; i < n; ++i) {
    if ((triggers[i] & want).none()) continue;
    ++p.trigger_frames;
    if (!found) p.first = i;
    p.last = i;
    found = true;
  }
  if (found) {
    p.any = true;
    p.how = "triggers";
    p.first = p.first > static_cast<std::size_t>(o.pre_frames)
                  ? p.first - static_cast<std::size_t>(o.pre_frames)
                  : 0;
    p.last = std::min(n - 1, p.last + static_cast<std::size_t>(o.post_frames));
  } else if (o.no_trigger_whole_clip && cls != Skill::kNormal) {
    p.any = true;
    p.how = "whole_clip";
    p.first = 0;
    p.last = n - 1;
  } else {
    p.how = "none";
  }
  return p;
}

std::vector<Skill> drivemoe7_frames(Skill cls, const ActivePart& part, std::size_t frames) {
  std::vector<Skill> out(frames, Skill::kNormal);
  if (part.any)
    for (std::size_t i = part.first; i <= part.last && i < frames; ++i) out[i] = cls;
  return out;
}

}  // namespace dmoe::rules
