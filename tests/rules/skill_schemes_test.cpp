// The skill tables for all 44 Bench2Drive types under every scheme, restated
// here from the references: abilities bench2drive-format.md §5.2, the 6- and
// 13-expert maps drivemoe-implementation.md §3.2, the 7-class grouping §3.1.
#include "dmoe/rules/skill_schemes.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

using dmoe::rules::SkillScheme;

struct Expect {
  const char* type;  // XML type
  const char* b2d5;  // abilities, '|'-joined in ability order
  const char* dm6;   // drivemoe6 class
  const char* dm7;   // drivemoe7 class of the active part
  int s13;           // scenario13 id
};

// O = Overtaking, M = Merging, E = Emergency_Brake, G = Give_Way, T = Traffic_Signs.
const std::vector<Expect> kTable = {
    {"Accident", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"AccidentTwoWays", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"BlockedIntersection", "Emergency_Brake|Traffic_Signs", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 3},
    {"ConstructionObstacle", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"ConstructionObstacleTwoWays", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"ControlLoss", "Emergency_Brake", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 3},
    {"CrossingBicycleFlow", "Merging|Traffic_Signs", "MERGING", "MERGING", 0},
    {"DynamicObjectCrossing", "Emergency_Brake", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 3},
    {"EnterActorFlow", "Merging|Traffic_Signs", "MERGING", "MERGING", 0},
    {"HardBreakRoute", "Emergency_Brake", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 3},
    {"HazardAtSideLane", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"HazardAtSideLaneTwoWays", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"HighwayCutIn", "Merging", "MERGING", "GIVEWAY", 0},
    {"HighwayExit", "Merging", "MERGING", "MERGING", 0},
    {"InterurbanActorFlow", "Merging", "MERGING", "MERGING", 0},
    {"InterurbanAdvancedActorFlow", "Merging", "MERGING", "GIVEWAY", 0},
    {"InvadingTurn", "Give_Way", "GIVEWAY", "GIVEWAY", 4},
    {"MergerIntoSlowTraffic", "Merging", "MERGING", "MERGING", 0},
    {"MergerIntoSlowTrafficV2", "Merging", "MERGING", "MERGING", 0},
    {"NonSignalizedJunctionLeftTurn", "Merging|Traffic_Signs", "MERGING", "MERGING", 11},
    {"NonSignalizedJunctionLeftTurnEnterFlow", "Merging|Traffic_Signs", "MERGING", "MERGING", 0},
    {"NonSignalizedJunctionRightTurn", "Merging|Traffic_Signs", "MERGING", "MERGING", 11},
    {"OppositeVehicleRunningRedLight", "Emergency_Brake|Traffic_Signs", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE",
     12},
    {"OppositeVehicleTakingPriority", "Emergency_Brake|Traffic_Signs", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE",
     10},
    {"ParkedObstacle", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"ParkedObstacleTwoWays", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"ParkingCrossingPedestrian", "Emergency_Brake", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 3},
    {"ParkingCutIn", "Emergency_Brake", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 3},
    {"ParkingExit", "Merging", "PARKING_EXIT", "PARKING_EXIT", 1},
    {"PedestrianCrossing", "Emergency_Brake|Traffic_Signs", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 3},
    {"SequentialLaneChange", "Merging", "MERGING", "MERGING", 0},
    {"SignalizedJunctionLeftTurn", "Merging|Traffic_Signs", "MERGING", "MERGING", 6},
    {"SignalizedJunctionLeftTurnEnterFlow", "Merging|Traffic_Signs", "MERGING", "MERGING", 0},
    {"SignalizedJunctionRightTurn", "Merging|Traffic_Signs", "MERGING", "MERGING", 7},
    {"StaticCutIn", "Emergency_Brake", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 3},
    {"T_Junction", "Traffic_Signs", "TRAFFIC_SIGN", "TRAFFIC_SIGN", 5},
    {"VanillaNonSignalizedTurn", "Traffic_Signs", "TRAFFIC_SIGN", "TRAFFIC_SIGN", 5},
    {"VanillaNonSignalizedTurnEncounterStopsign", "Traffic_Signs", "TRAFFIC_SIGN", "TRAFFIC_SIGN", 5},
    {"VanillaSignalizedTurnEncounterGreenLight", "Traffic_Signs", "TRAFFIC_SIGN", "TRAFFIC_SIGN", 5},
    {"VanillaSignalizedTurnEncounterRedLight", "Traffic_Signs", "TRAFFIC_SIGN", "TRAFFIC_SIGN", 5},
    {"VehicleOpensDoorTwoWays", "Overtaking", "OVERTAKING", "OVERTAKING", 2},
    {"VehicleTurningRoute", "Emergency_Brake|Traffic_Signs", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE", 8},
    {"VehicleTurningRoutePedestrian", "Emergency_Brake|Traffic_Signs", "EMERGENCY_BRAKE", "EMERGENCY_BRAKE",
     9},
    {"YieldToEmergencyVehicle", "Give_Way", "GIVEWAY", "GIVEWAY", 4},
};

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : "|") + x;
  return s;
}

TEST(SkillSchemes, AllFortyFourTypesUnderEveryScheme) {
  ASSERT_EQ(kTable.size(), 44u);
  const auto classes13 = dmoe::labels::scheme_classes(SkillScheme::kScenario13);
  for (std::size_t i = 0; i < kTable.size(); ++i) {
    const Expect& e = kTable[i];
    SCOPED_TRACE(e.type);
    const auto k = dmoe::rules::scenario_skills(e.type);
    ASSERT_TRUE(k.has_value());
    EXPECT_EQ(k->canonical, e.type);
    EXPECT_EQ(joined(dmoe::rules::scheme_labels(SkillScheme::kB2d5, *k)), e.b2d5);
    EXPECT_EQ(dmoe::rules::scheme_labels(SkillScheme::kDriveMoE6, *k), std::vector<std::string>{e.dm6});
    EXPECT_EQ(dmoe::rules::scheme_labels(SkillScheme::kDriveMoE7, *k), std::vector<std::string>{e.dm7});
    EXPECT_EQ(k->scenario13, e.s13);
    EXPECT_EQ(dmoe::rules::scheme_labels(SkillScheme::kScenario13, *k),
              std::vector<std::string>{std::string(classes13[static_cast<std::size_t>(e.s13)].name)});
    // scenario44: one class per type, id = position in the sorted list.
    EXPECT_EQ(k->scenario44, static_cast<int>(i));
    EXPECT_EQ(dmoe::rules::scheme_labels(SkillScheme::kScenario44, *k), std::vector<std::string>{e.type});
    EXPECT_EQ(dmoe::rules::scheme_class_id(SkillScheme::kScenario44, e.type), static_cast<int>(i));
  }
}

TEST(SkillSchemes, ClassSizesMatchThePaperAndTheReleasedCode) {
  // 6-expert table: 15 / 1 / 9 / 12 / 2 / 5 types (§3.2).
  std::map<std::string, int> dm6;
  std::map<std::string, int> dm7;
  std::set<int> s13;
  for (const auto& e : kTable) ++dm6[e.dm6], ++dm7[e.dm7], s13.insert(e.s13);
  EXPECT_EQ(dm6["MERGING"], 15);
  EXPECT_EQ(dm6["PARKING_EXIT"], 1);
  EXPECT_EQ(dm6["OVERTAKING"], 9);
  EXPECT_EQ(dm6["EMERGENCY_BRAKE"], 12);
  EXPECT_EQ(dm6["GIVEWAY"], 2);
  EXPECT_EQ(dm6["TRAFFIC_SIGN"], 5);
  EXPECT_EQ(dm7["GIVEWAY"], 4);
  EXPECT_EQ(dm7["MERGING"], 13);
  EXPECT_EQ(s13.size(), 13u);
  EXPECT_EQ(dmoe::labels::scheme_classes(SkillScheme::kDriveMoE7).size(), 7u);
  EXPECT_EQ(dmoe::labels::scheme_classes(SkillScheme::kScenario44).size(), 44u);
}

TEST(SkillSchemes, AliasesAndOldTyposAreAccepted) {
  for (auto [alias, canon] : std::vector<std::pair<const char*, const char*>>{
           {"TJunction", "T_Junction"},
           {"LaneChange", "SequentialLaneChange"},
           {"VehicleOpenDoorTwoWays", "VehicleOpensDoorTwoWays"},
           {"MergeIntoSlowTraffic", "MergerIntoSlowTraffic"},
           {"ParkingCrossingPedestrain", "ParkingCrossingPedestrian"},
           {"VanillaNonSignalizedTurnEncouterStopsign", "VanillaNonSignalizedTurnEncounterStopsign"}}) {
    const auto k = dmoe::rules::scenario_skills(alias);
    ASSERT_TRUE(k.has_value()) << alias;
    EXPECT_EQ(k->canonical, canon);
  }
  EXPECT_FALSE(dmoe::rules::scenario_skills("NotAScenario").has_value());
  EXPECT_FALSE(dmoe::rules::scenario_skills("NoScenario").has_value());
  EXPECT_FALSE(dmoe::rules::scenario_skills("accident").has_value());  // case-sensitive
}

TEST(ActivePart, SpanOfTriggersWidenedAndClipped) {
  using dmoe::rules::Trigger;
  dmoe::rules::ActivePartOptions o;
  o.pre_frames = 2;
  o.post_frames = 3;
  std::vector<dmoe::rules::TriggerSet> t(20);
  t[5].set(static_cast<std::size_t>(Trigger::kLaneChange));
  t[9].set(static_cast<std::size_t>(Trigger::kLaneChange));
  t[12].set(static_cast<std::size_t>(Trigger::kHazardAhead));  // not an OVERTAKING trigger
  const auto p = dmoe::rules::find_active_part(dmoe::rules::Skill::kOvertaking, t, o);
  EXPECT_TRUE(p.any);
  EXPECT_STREQ(p.how, "triggers");
  EXPECT_EQ(p.first, 3u);
  EXPECT_EQ(p.last, 12u);
  EXPECT_EQ(p.trigger_frames, 2u);
  const auto v = dmoe::rules::drivemoe7_frames(dmoe::rules::Skill::kOvertaking, p, 20);
  EXPECT_EQ(v[2], dmoe::rules::Skill::kNormal);
  EXPECT_EQ(v[3], dmoe::rules::Skill::kOvertaking);
  EXPECT_EQ(v[12], dmoe::rules::Skill::kOvertaking);
  EXPECT_EQ(v[13], dmoe::rules::Skill::kNormal);

  t[0].set(static_cast<std::size_t>(Trigger::kLaneChange));
  t[19].set(static_cast<std::size_t>(Trigger::kLaneChange));
  const auto q = dmoe::rules::find_active_part(dmoe::rules::Skill::kOvertaking, t, o);
  EXPECT_EQ(q.first, 0u);
  EXPECT_EQ(q.last, 19u);

  std::vector<dmoe::rules::TriggerSet> none(7);
  const auto w = dmoe::rules::find_active_part(dmoe::rules::Skill::kOvertaking, none, o);
  EXPECT_STREQ(w.how, "whole_clip");
  EXPECT_EQ(w.last, 6u);
  o.no_trigger_whole_clip = false;
  const auto z = dmoe::rules::find_active_part(dmoe::rules::Skill::kOvertaking, none, o);
  EXPECT_FALSE(z.any);
  EXPECT_EQ(dmoe::rules::drivemoe7_frames(dmoe::rules::Skill::kOvertaking, z, 7),
            std::vector<dmoe::rules::Skill>(7, dmoe::rules::Skill::kNormal));
}

}  // namespace
