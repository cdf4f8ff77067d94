// The 44 Bench2Drive scenario types (XML `type` names of bench2drive220.xml),
// their ability membership, and canonicalization of clip-folder scenario names,
// aliases and historic typos to the XML type.
// Source: ../shared/reference/bench2drive-format.md §5.2 (Ability dict of
// tools/ability_benchmark.py, 0.0.3/0.0.4) and §1.2 (clip naming).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace dmoe::dataset {

// The five abilities of the multi-ability metric (§5.2, §6.3).
enum class Ability : std::uint8_t {
  kOvertaking = 0,
  kMerging = 1,
  kEmergencyBrake = 2,
  kGiveWay = 3,
  kTrafficSigns = 4,
};
inline constexpr std::array<Ability, 5> kAllAbilities = {Ability::kOvertaking, Ability::kMerging,
                                                         Ability::kEmergencyBrake, Ability::kGiveWay,
                                                         Ability::kTrafficSigns};

// The names as spelled by the official Python: "Overtaking", "Merging",
// "Emergency_Brake", "Give_Way", "Traffic_Signs".
const char* ability_name(Ability a);
std::optional<Ability> ability_from_name(std::string_view name);

// A set of abilities as a bit mask (bit i = Ability i).
using AbilityMask = std::uint8_t;
constexpr AbilityMask ability_bit(Ability a) {
  return static_cast<AbilityMask>(1u << static_cast<unsigned>(a));
}

struct ScenarioType {
  std::string_view name;       // XML type, e.g. "T_Junction"
  std::string_view clip_name;  // as in clip folder names, e.g. "TJunction" (== name for most)
  AbilityMask abilities = 0;   // 0 only for NoScenario

  bool has(Ability a) const { return (abilities & ability_bit(a)) != 0; }
  std::vector<Ability> ability_list() const;  // in kAllAbilities order
};

// The 44 benchmark types, sorted by XML name (the order of §5.2).
inline constexpr std::size_t kScenarioTypeCount = 44;
std::span<const ScenarioType> scenario_types();

// The clip-only pseudo type of Full-set clips without a scenario (§1.2); no ability.
inline constexpr std::string_view kNoScenario = "NoScenario";
const ScenarioType& no_scenario_type();

// Canonical XML type for an XML type name, a clip scenario name (TJunction,
// LaneChange), or a pre-c644989 typo (VehicleOpenDoorTwoWays, MergeIntoSlowTraffic,
// ParkingCrossingPedestrain, VanillaNonSignalizedTurnEncouterStopsign; B2D issue
// #112). "NoScenario" maps to itself. Case-sensitive. Unknown -> nullopt.
std::optional<std::string_view> canonical_scenario_type(std::string_view name);

// The type record for any name canonical_scenario_type() accepts; nullopt otherwise.
std::optional<ScenarioType> find_scenario_type(std::string_view name);

// Abilities of a (canonicalizable) name; nullopt when unknown.
std::optional<AbilityMask> scenario_abilities(std::string_view name);

}  // namespace dmoe::dataset
