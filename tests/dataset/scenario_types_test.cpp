// Scenario type table vs bench2drive-format.md §5.2 and bench2drive220.xml.
#include "dmoe/dataset/scenario_types.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "dmoe/dataset/route_file.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(' ');
  const auto e = s.find_last_not_of(' ');
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep)) out.push_back(part);
  return out;
}

struct RefRow {
  std::string type;
  std::set<std::string> abilities;
  std::vector<std::pair<std::string, std::string>> routes;  // id, "T12"
};

// The §5.2 table, read from the reference itself.
std::vector<RefRow> reference_table() {
  std::ifstream in(test::shared_dir() / "reference" / "bench2drive-format.md");
  EXPECT_TRUE(in.good());
  std::vector<RefRow> rows;
  std::string line;
  bool in_section = false;
  while (std::getline(in, line)) {
    if (line.rfind("### 5.2", 0) == 0)
      in_section = true;
    else if (line.rfind("### ", 0) == 0 || line.rfind("Ability sizes", 0) == 0)
      in_section = false;
    if (!in_section || line.rfind("| ", 0) != 0) continue;
    const auto cells = split(line, '|');  // "", type, abilities, routes
    if (cells.size() < 4) continue;
    const std::string type = trim(cells[1]);
    if (type == "type (XML)" || type.rfind("---", 0) == 0) continue;
    RefRow r;
    r.type = type;
    for (const auto& a : split(cells[2], ',')) r.abilities.insert(trim(a));
    for (const auto& tok : split(trim(cells[3]), ' ')) {
      const auto paren = tok.find('(');
      r.routes.emplace_back(tok.substr(0, paren), tok.substr(paren + 1, tok.size() - paren - 2));
    }
    rows.push_back(r);
  }
  return rows;
}

std::string short_town(const std::string& town) {  // "Town03" -> "T03", "Town10HD" -> "T10HD"
  return "T" + town.substr(4);
}

TEST(ScenarioTypes, TableMatchesReferenceExactly) {
  const auto ref = reference_table();
  ASSERT_EQ(ref.size(), 44u);
  const auto types = scenario_types();
  ASSERT_EQ(types.size(), kScenarioTypeCount);
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_EQ(types[i].name, ref[i].type);
    std::set<std::string> got;
    for (Ability a : types[i].ability_list()) got.insert(ability_name(a));
    EXPECT_EQ(got, ref[i].abilities) << ref[i].type;
    EXPECT_NE(types[i].abilities, 0) << "every type is in at least one ability";
  }
}

TEST(ScenarioTypes, RoutesOfTheReferenceTableAreInBench2Drive220) {
  const RouteFile rf = RouteFile::load(
      test::fixture("bench2drive/Thinklab-SJTU_Bench2Drive/leaderboard/data/bench2drive220.xml"));
  std::size_t n = 0;
  for (const RefRow& row : reference_table()) {
    ASSERT_EQ(row.routes.size(), 5u) << row.type;
    for (const auto& [id, town] : row.routes) {
      const Route* r = rf.find(id);
      ASSERT_NE(r, nullptr) << id;
      EXPECT_EQ(rf.scenario_type(id).value_or(""), row.type) << id;
      EXPECT_EQ(short_town(r->town), town) << id;
      ++n;
    }
  }
  EXPECT_EQ(n, 220u);
}

TEST(ScenarioTypes, AbilitySizesOverThe220Routes) {
  const RouteFile rf = RouteFile::load(
      test::fixture("bench2drive/Thinklab-SJTU_Bench2Drive/leaderboard/data/bench2drive220.xml"));
  std::map<std::string, int> routes, types;
  int in_two = 0;
  for (const Route& r : rf.routes()) {
    const auto mask = scenario_abilities(r.scenarios.at(0).type);
    ASSERT_TRUE(mask.has_value()) << r.scenarios[0].type;
    for (Ability a : kAllAbilities)
      if (*mask & ability_bit(a)) ++routes[ability_name(a)];
  }
  for (const ScenarioType& t : scenario_types()) {
    for (Ability a : t.ability_list()) ++types[ability_name(a)];
    in_two += t.ability_list().size() == 2 ? 1 : 0;
  }
  EXPECT_EQ(routes, (std::map<std::string, int>{{"Overtaking", 45},
                                                {"Merging", 80},
                                                {"Emergency_Brake", 60},
                                                {"Give_Way", 10},
                                                {"Traffic_Signs", 95}}));
  EXPECT_EQ(types, (std::map<std::string, int>{{"Overtaking", 9},
                                               {"Merging", 16},
                                               {"Emergency_Brake", 12},
                                               {"Give_Way", 2},
                                               {"Traffic_Signs", 19}}));
  EXPECT_EQ(in_two, 14);
}

TEST(ScenarioTypes, CanonicalizesClipNamesAliasesAndOldTypos) {
  const std::map<std::string, std::string> cases = {
      {"TJunction", "T_Junction"},
      {"T_Junction", "T_Junction"},
      {"LaneChange", "SequentialLaneChange"},
      {"SequentialLaneChange", "SequentialLaneChange"},
      {"VehicleOpenDoorTwoWays", "VehicleOpensDoorTwoWays"},
      {"MergeIntoSlowTraffic", "MergerIntoSlowTraffic"},
      {"ParkingCrossingPedestrain", "ParkingCrossingPedestrian"},
      {"VanillaNonSignalizedTurnEncouterStopsign", "VanillaNonSignalizedTurnEncounterStopsign"},
      {"Accident", "Accident"},
      {"NoScenario", "NoScenario"},
  };
  for (const auto& [in, want] : cases) {
    const auto got = canonical_scenario_type(in);
    ASSERT_TRUE(got.has_value()) << in;
    EXPECT_EQ(*got, want) << in;
  }
  EXPECT_EQ(find_scenario_type("TJunction")->clip_name, "TJunction");
  EXPECT_EQ(find_scenario_type("SequentialLaneChange")->clip_name, "LaneChange");
  EXPECT_EQ(find_scenario_type("MergeIntoSlowTraffic")->abilities, ability_bit(Ability::kMerging));
  EXPECT_EQ(find_scenario_type("ParkingCrossingPedestrain")->abilities,
            ability_bit(Ability::kEmergencyBrake));
}

TEST(ScenarioTypes, UnknownNamesAreNullopt) {
  for (const char* bad :
       {"", "accident", "Accident_1", "Junction", "NoScenarios", "T-Junction", "TJunction "}) {
    EXPECT_FALSE(canonical_scenario_type(bad).has_value()) << bad;
    EXPECT_FALSE(find_scenario_type(bad).has_value()) << bad;
    EXPECT_FALSE(scenario_abilities(bad).has_value()) << bad;
  }
}

TEST(ScenarioTypes, NoScenarioHasNoAbility) {
  EXPECT_EQ(no_scenario_type().name, "NoScenario");
  EXPECT_EQ(no_scenario_type().abilities, 0);
  EXPECT_EQ(scenario_abilities("NoScenario"), AbilityMask{0});
  EXPECT_TRUE(find_scenario_type("NoScenario")->ability_list().empty());
}

TEST(ScenarioTypes, AbilityNamesRoundTrip) {
  const std::vector<std::string> want = {"Overtaking", "Merging", "Emergency_Brake", "Give_Way",
                                         "Traffic_Signs"};
  for (std::size_t i = 0; i < kAllAbilities.size(); ++i) {
    EXPECT_EQ(ability_name(kAllAbilities[i]), want[i]);
    EXPECT_EQ(ability_from_name(want[i]), kAllAbilities[i]);
  }
  EXPECT_FALSE(ability_from_name("EmergencyBrake").has_value());
}

TEST(ScenarioTypes, TableIsSortedAndUnique) {
  const auto types = scenario_types();
  for (std::size_t i = 1; i < types.size(); ++i) EXPECT_LT(types[i - 1].name, types[i].name);
}

}  // namespace
}  // namespace dmoe::dataset
