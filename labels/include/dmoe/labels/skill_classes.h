// The Action router's vocabulary: the skill schemes and their class tables
// (names and ids as written to label files), including the aliases of the
// released drivemoe7 table. Which scenario or frame gets which class is
// decided by the rules (dmoe/rules/skill_schemes.h); only the vocabulary lives here.
//
//   b2d5        Bench2Drive's five abilities (bench2drive-format.md §5.2), multi-label
//   drivemoe6   the first six drivemoe7 classes (drivemoe-implementation.md §3.2)
//   drivemoe7   the seven released per-frame classes (§3.1), aliases included
//   scenario13  drivemoe6 ids 0-5 plus seven scenario classes 6..12 (§3.2)
//   scenario44  one class per Bench2Drive scenario type, id = position in the sorted §5.2 list
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace dmoe::labels {

// The seven released per-frame skill classes with their upstream ids
// (get_scenario_id, drivemoe-implementation.md §3.1).
enum class Skill : std::uint8_t {
  kMerging = 0,
  kParkingExit = 1,
  kOvertaking = 2,
  kEmergencyBrake = 3,
  kGiveway = 4,
  kTrafficSign = 5,
  kNormal = 6,
};
inline constexpr std::array<Skill, 7> kAllSkills = {
    Skill::kMerging, Skill::kParkingExit, Skill::kOvertaking, Skill::kEmergencyBrake,
    Skill::kGiveway, Skill::kTrafficSign, Skill::kNormal};
const char* skill_name(Skill s);  // "MERGING", "PARKING_EXIT", ..., "NORMAL"

// Strings of the §3.1 table that are no class name but map to one, as
// get_scenario_id does (TRAFFIC_LIGHT -> TRAFFIC_SIGN: the code's mapping).
struct SkillAlias {
  std::string_view label;
  Skill skill;
};
inline constexpr std::array<SkillAlias, 4> kDriveMoE7Aliases = {{{"MERGING_HIGHWAY", Skill::kMerging},
                                                                 {"MERGING_JUNCTION", Skill::kMerging},
                                                                 {"GIVEWAY_HIGHWAY", Skill::kGiveway},
                                                                 {"TRAFFIC_LIGHT", Skill::kTrafficSign}}};
// A class name or an alias; nullopt otherwise (case-sensitive).
std::optional<Skill> skill_from_label(std::string_view s);

enum class SkillScheme : std::uint8_t { kB2d5, kDriveMoE6, kDriveMoE7, kScenario13, kScenario44 };
inline constexpr std::array<SkillScheme, 5> kAllSchemes = {SkillScheme::kB2d5, SkillScheme::kDriveMoE6,
                                                           SkillScheme::kDriveMoE7, SkillScheme::kScenario13,
                                                           SkillScheme::kScenario44};
const char* scheme_name(SkillScheme s);  // "b2d5", "drivemoe6", "drivemoe7", "scenario13", "scenario44"
std::optional<SkillScheme> scheme_from_name(std::string_view s);
bool scheme_multi_label(SkillScheme s);  // b2d5 only
bool scheme_per_frame(SkillScheme s);    // drivemoe7 only

struct SchemeClass {
  int id;
  std::string_view name;  // the label string written to files
};
// The classes of a scheme in id order: b2d5 the ability names (Overtaking,
// Merging, Emergency_Brake, Give_Way, Traffic_Signs), drivemoe6 the first six
// Skill names, drivemoe7 all seven, scenario13 thirteen, scenario44 the XML types.
std::span<const SchemeClass> scheme_classes(SkillScheme s);
// nullopt when `label` is not a class name of the scheme (aliases: skill_from_label).
std::optional<int> scheme_class_id(SkillScheme s, std::string_view label);

}  // namespace dmoe::labels
