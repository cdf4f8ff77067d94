// Scenario name -> skill under the named schemes (Action-router labels); the
// schemes' names and class tables: dmoe/labels/skill_classes.h.
//
//   b2d5        Bench2Drive's five abilities, multi-label (bench2drive-format.md §5.2,
//               the Ability dict; 14 types carry two abilities).
//   drivemoe6   "5 skills + ParkingExit" (drivemoe-implementation.md §3.2, the DM-old
//               6-expert map): every Merging/EmergencyBrake x TrafficSign conflict goes to
//               the non-TrafficSign ability, ParkingExit gets its own class. Route level.
//   drivemoe7   the released 7 per-frame classes (§3.1): the drivemoe6 class except
//               HighwayCutIn and InterurbanAdvancedActorFlow -> GIVEWAY (§3.1 grouping),
//               on the frames of the scenario's active part; NORMAL elsewhere
//               (the per-frame part lives in the annotator, see camera_rules.h).
//   scenario13  the DM-old 13-expert map (§3.2): drivemoe6 ids 0-5 plus 6..12 for
//               seven named scenarios (NonSignalizedJunctionLeft/RightTurn share 11).
//   scenario44  one class per Bench2Drive type (id = position in the sorted §5.2 list;
//               DM-old's own numbering is not in the references).
//
// Names go through dmoe::dataset::canonical_scenario_type (XML types, clip names
// TJunction/LaneChange, pre-c644989 typos). An unknown name gives nullopt; the
// caller errors (--strict) or uses the config's fallback.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/dataset/scenario_types.h"
#include "dmoe/labels/skill_classes.h"
#include "dmoe/rules/rule_types.h"
#include "dmoe/rules/rules_config.h"

namespace dmoe::rules {

// The schemes and their class tables are dmoe_labels' (dmoe/labels/skill_classes.h).
using labels::scheme_class_id;
using labels::SkillScheme;

// Everything a scenario maps to. Only for known names.
struct ScenarioSkills {
  std::string_view canonical;        // XML type, e.g. "T_Junction"
  dataset::AbilityMask abilities{};  // b2d5
  Skill drivemoe6 = Skill::kTrafficSign;
  Skill drivemoe7 = Skill::kTrafficSign;  // the class of the active frames
  int scenario13 = 0;
  int scenario44 = 0;
};
// nullopt for an unknown name and for NoScenario (which has no skill).
std::optional<ScenarioSkills> scenario_skills(std::string_view scenario_name);

// The route-level label(s) of a known scenario under a scheme (b2d5: one per
// ability, in ability order; drivemoe7: its active-part class).
std::vector<std::string> scheme_labels(SkillScheme s, const ScenarioSkills& k);

// --- drivemoe7 per frame ---
// The active part of a clip: the span from the first to the last frame whose
// triggers include one of the class's triggers (skills.active_part.triggers),
// widened by pre_frames / post_frames and clipped to the clip. A clip where no
// trigger fires gets the whole clip (no_trigger: whole_clip) or nothing (none).
struct ActivePart {
  bool any = false;       // some frame is active
  std::size_t first = 0;  // positions in the clip's frame list, inclusive
  std::size_t last = 0;
  const char* how = "";            // "triggers" | "whole_clip" | "none"
  std::size_t trigger_frames = 0;  // frames on which a trigger fired
};
ActivePart find_active_part(Skill cls, const std::vector<TriggerSet>& triggers,
                            const ActivePartOptions& options);
// `cls` on the active part, NORMAL elsewhere (one entry per frame).
std::vector<Skill> drivemoe7_frames(Skill cls, const ActivePart& part, std::size_t frames);

}  // namespace dmoe::rules
