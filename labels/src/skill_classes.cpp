#include "dmoe/labels/skill_classes.h"

#include <vector>

#include "dmoe/dataset/scenario_types.h"

namespace dmoe::labels {
namespace {

// drivemoe-implementation.md §3.2, 13-expert variant: the classes after the six skills.
constexpr std::array<std::string_view, 7> kScenario13Own = {
    "SIGNALIZED_JUNCTION_LEFT_TURN",     "SIGNALIZED_JUNCTION_RIGHT_TURN",   "VEHICLE_TURNING_ROUTE",
    "VEHICLE_TURNING_ROUTE_PEDESTRIAN",  "OPPOSITE_VEHICLE_TAKING_PRIORITY", "NON_SIGNALIZED_JUNCTION_TURN",
    "OPPOSITE_VEHICLE_RUNNING_RED_LIGHT"};

struct Tables {
  std::array<std::vector<SchemeClass>, kAllSchemes.size()> classes;
};

Tables build_tables() {
  Tables t;
  auto& b2d5 = t.classes[static_cast<std::size_t>(SkillScheme::kB2d5)];
  for (dataset::Ability a : dataset::kAllAbilities)
    b2d5.push_back({static_cast<int>(b2d5.size()), dataset::ability_name(a)});
  for (SkillScheme s : {SkillScheme::kDriveMoE6, SkillScheme::kDriveMoE7, SkillScheme::kScenario13}) {
    auto& v = t.classes[static_cast<std::size_t>(s)];
    for (Skill k : kAllSkills)
      if (k != Skill::kNormal || s == SkillScheme::kDriveMoE7)
        v.push_back({static_cast<int>(k), skill_name(k)});
  }
  auto& s13 = t.classes[static_cast<std::size_t>(SkillScheme::kScenario13)];
  for (std::string_view n : kScenario13Own) s13.push_back({static_cast<int>(s13.size()), n});
  auto& s44 = t.classes[static_cast<std::size_t>(SkillScheme::kScenario44)];
  for (const dataset::ScenarioType& st : dataset::scenario_types())
    s44.push_back({static_cast<int>(s44.size()), st.name});
  return t;
}

const Tables& tables() {
  static const Tables t = build_tables();
  return t;
}

}  // namespace

const char* skill_name(Skill s) {
  switch (s) {
    case Skill::kMerging:
      return "MERGING";
    case Skill::kParkingExit:
      return "PARKING_EXIT";
    case Skill::kOvertaking:
      return "OVERTAKING";
    case Skill::kEmergencyBrake:
      return "EMERGENCY_BRAKE";
    case Skill::kGiveway:
      return "GIVEWAY";
    case Skill::kTrafficSign:
      return "TRAFFIC_SIGN";
    case Skill::kNormal:
      return "NORMAL";
  }
  return "NORMAL";
}

std::optional<Skill> skill_from_label(std::string_view s) {
  for (Skill k : kAllSkills)
    if (s == skill_name(k)) return k;
  for (const SkillAlias& a : kDriveMoE7Aliases)
    if (s == a.label) return a.skill;
  return std::nullopt;
}

const char* scheme_name(SkillScheme s) {
  switch (s) {
    case SkillScheme::kB2d5:
      return "b2d5";
    case SkillScheme::kDriveMoE6:
      return "drivemoe6";
    case SkillScheme::kDriveMoE7:
      return "drivemoe7";
    case SkillScheme::kScenario13:
      return "scenario13";
    case SkillScheme::kScenario44:
      return "scenario44";
  }
  return "?";
}

std::optional<SkillScheme> scheme_from_name(std::string_view s) {
  for (SkillScheme k : kAllSchemes)
    if (s == scheme_name(k)) return k;
  return std::nullopt;
}

bool scheme_multi_label(SkillScheme s) { return s == SkillScheme::kB2d5; }
bool scheme_per_frame(SkillScheme s) { return s == SkillScheme::kDriveMoE7; }

std::span<const SchemeClass> scheme_classes(SkillScheme s) {
  return tables().classes[static_cast<std::size_t>(s)];
}

std::optional<int> scheme_class_id(SkillScheme s, std::string_view label) {
  for (const SchemeClass& c : scheme_classes(s))
    if (c.name == label) return c.id;
  return std::nullopt;
}

}  // namespace dmoe::labels
