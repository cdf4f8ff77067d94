// Multi-ability (ability_benchmark.py 0.0.3 / 0.0.4, bench2drive-format.md §6.3, §5.2).
#include "dmoe/eval/ability.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/eval/report.h"
#include "eval_fixtures.h"

namespace dmoe::eval {
namespace {

using dataset::Ability;
using testing::RecordSpec;

const dataset::RouteFile& b2d220() {
  static const dataset::RouteFile f = dataset::RouteFile::load(testing::b2d220_xml());
  return f;
}

std::string pct2(const AbilityCount& c) { return c.rate ? fmt::format("{:.2f}", 100 * *c.rate) : c.reason; }

TEST(Ability, UniadBaseNonTrafficSignsAsPublished) {
  // §6.6: Merging 14.10, Overtaking 17.78, EB 21.67, GW 10.00; routes 3800 and 23670 missing.
  const ResultSet set = load_results(testing::uniad_base());
  const AbilityResult a = compute_abilities(set.records, b2d220(), AbilityVersion::kV003, nullptr);
  EXPECT_EQ(pct2(a[Ability::kMerging]), "14.10");
  EXPECT_EQ(a[Ability::kMerging].success, 11);
  EXPECT_EQ(a[Ability::kMerging].total, 78);
  EXPECT_EQ(pct2(a[Ability::kOvertaking]), "17.78");
  EXPECT_EQ(pct2(a[Ability::kEmergencyBrake]), "21.67");
  EXPECT_EQ(pct2(a[Ability::kGiveWay]), "10.00");
  EXPECT_FALSE(a[Ability::kTrafficSigns].rate);
  EXPECT_EQ(a[Ability::kTrafficSigns].reason, kNeedsJunctionTable);
  EXPECT_FALSE(a.mean);
  EXPECT_EQ(a.mean_reason, kNeedsJunctionTable);
  ASSERT_EQ(a.crashed.size(), 2u);
  EXPECT_EQ(a.crashed[0], (std::pair<std::string, std::string>{"MergerIntoSlowTraffic", "3800"}));
  EXPECT_EQ(a.crashed[1], (std::pair<std::string, std::string>{"HighwayExit", "23670"}));
  EXPECT_EQ(a.traffic_signs.present, 95);
  EXPECT_EQ(a.traffic_signs.junction_checks, 95);  // v0.0.3 checks every present TS route
  EXPECT_EQ(a.routes_present, 218);
}

TEST(Ability, PdmLiteMatchesMergedAbilityJsonExceptTrafficSigns) {
  EvalOptions o;
  o.input = testing::pdm_dir();
  o.routes = testing::b2d220_xml();
  const EvalReport r = evaluate(o);
  ASSERT_TRUE(r.abilities);
  const auto ref = nlohmann::json::parse(read_file(testing::pdm_dir() / "merged_ability.json"));
  const AbilityResult& a = *r.abilities;
  for (Ability ab : {Ability::kOvertaking, Ability::kMerging, Ability::kEmergencyBrake, Ability::kGiveWay}) {
    ASSERT_TRUE(a[ab].rate) << dataset::ability_name(ab);
    EXPECT_EQ(*a[ab].rate, ref[dataset::ability_name(ab)].get<double>()) << dataset::ability_name(ab);
  }
  EXPECT_EQ(a[Ability::kOvertaking].success, 42);
  EXPECT_EQ(a[Ability::kMerging].success, 71);
  EXPECT_EQ(a[Ability::kEmergencyBrake].success, 59);
  EXPECT_EQ(a[Ability::kGiveWay].success, 9);
  EXPECT_EQ(a[Ability::kTrafficSigns].reason, kNeedsJunctionTable);
  EXPECT_EQ(a.traffic_signs.full_success, 87);  // §6.6: 87 full successes (+ 91 junction passes, needs CARLA)
  EXPECT_TRUE(a.crashed.empty());
  ASSERT_TRUE(r.efficiency.value);
  EXPECT_EQ(*r.efficiency.value, ref["Driving Efficiency"].get<double>());

  // The official-shape file: same keys in the same order as the published one
  // (no smoothness without metric_info), Traffic_Signs as a string, never a number.
  const auto mine = nlohmann::ordered_json::parse(ability_json(r));
  std::vector<std::string> keys;
  for (const auto& [k, v] : mine.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"Overtaking", "Merging", "Emergency_Brake", "Give_Way",
                                            "Traffic_Signs", "mean", "Driving Efficiency", "crashed"}));
  EXPECT_EQ(mine["Traffic_Signs"], "needs junction table");
  EXPECT_EQ(mine["mean"], "needs junction table");
  const std::string text = ability_json(r);
  EXPECT_NE(text.find("    \"Overtaking\": 0.9333333333333333,\n"), std::string::npos);  // Python's text
  EXPECT_NE(text.find("    \"crashed\": []\n}"), std::string::npos);
}

// A hand-made set: 5 Traffic_Signs routes, 1 Overtaking, 1 Emergency_Brake, 1 Give_Way.
//   26458 T_Junction (TS)               Completed, success           jc 0.18 -> pass
//   28035 T_Junction (TS)               blocked at 50 %              jc 0.30 -> pass (0.5 > 0.3)
//   28048 T_Junction (TS)               TickRuntime at 20 %          jc 0.20 -> fail (strict >)
//    2373 VanillaSignalizedTurnEncounterRedLight (TS)  Completed, red light  jc 0.10 -> fail (red light)
//    2050 SignalizedJunctionRightTurn (Merging, TS)    Completed, success    jc 0.50 -> pass
//    2534 Accident (Overtaking)        failed;  1711 ParkingCutIn (EB) success;  2790 InvadingTurn (GW)
//    success
std::string hand_made_results() {
  std::vector<RecordSpec> s(8);
  s[0].route = "26458";
  s[1] = {
      "28035", "Failed - Agent got blocked", 50, 1.0, {{"vehicle_blocked", {"Agent got blocked at (x=1)"}}},
      ""};
  s[2] = {"28048", "Failed - TickRuntime", 20, 1.0, {}, ""};
  s[3] = {"2373", "Completed", 100, 0.7, {{"red_light", {"Agent ran a red light 847 at (x=1)"}}}, ""};
  s[4].route = "2050";
  s[5] = {"2534", "Failed - Agent deviated from the route", 30, 1.0, {{"route_dev", {"Agent deviated"}}}, ""};
  s[6].route = "1711";
  s[7].route = "2790";
  return testing::merged_json_text(s);
}

const char* kHandTable =
    "# hand-made junction table (not CARLA values)\n"
    "route_id,first_junction_index,dense_route_length\n"
    "26458,10,100\n"
    "28035, 22 ,100\n"
    "28048,12,100\n"
    "\n"
    "2373,2,100\n"
    "2050,42,100\n";

TEST(Ability, HandMadeJunctionTableV003DoubleCount) {
  const ResultFile f = ResultFile::parse(hand_made_results(), "hand.json");
  std::vector<const RouteRecord*> recs;
  for (const auto& r : f.records()) recs.push_back(&r);
  const JunctionTable t = JunctionTable::parse(kHandTable, "junctions.csv");
  EXPECT_DOUBLE_EQ(t.find("28048")->junction_completion, 0.2);
  const AbilityResult a = compute_abilities(recs, b2d220(), AbilityVersion::kV003, &t);
  // v0.0.3: (N_success + N_pass) / (2 N_present) = (2 + 3) / (2*5)
  const AbilityCount& ts = a[Ability::kTrafficSigns];
  ASSERT_TRUE(ts.rate) << ts.reason;
  EXPECT_EQ(ts.success, 5);
  EXPECT_EQ(ts.total, 10);
  EXPECT_DOUBLE_EQ(*ts.rate, 0.5);
  EXPECT_EQ(a.traffic_signs.junction_checks, 5);
  EXPECT_EQ(a.traffic_signs.junction_pass, 3);
  EXPECT_EQ(*a[Ability::kMerging].rate, 1.0);  // 2050 only
  EXPECT_EQ(*a[Ability::kOvertaking].rate, 0.0);
  EXPECT_EQ(*a[Ability::kEmergencyBrake].rate, 1.0);
  EXPECT_EQ(*a[Ability::kGiveWay].rate, 1.0);
  ASSERT_TRUE(a.mean);
  EXPECT_DOUBLE_EQ(*a.mean, (0.0 + 1 + 1 + 1 + 0.5) / 5);
  EXPECT_EQ(a.crashed.size(), 212u);  // the other routes: out of every denominator
  EXPECT_EQ(a.routes_present, 8);
}

TEST(Ability, HandMadeJunctionTableV004ChecksOnlyFailedRoutes) {
  const ResultFile f = ResultFile::parse(hand_made_results(), "hand.json");
  std::vector<const RouteRecord*> recs;
  for (const auto& r : f.records()) recs.push_back(&r);
  const JunctionTable t = JunctionTable::parse(kHandTable, "junctions.csv");
  const AbilityResult a = compute_abilities(recs, b2d220(), AbilityVersion::kV004, &t);
  // v0.0.4: (N_success + N_pass among failed) / N_present = (2 + 1) / 5
  const AbilityCount& ts = a[Ability::kTrafficSigns];
  ASSERT_TRUE(ts.rate) << ts.reason;
  EXPECT_EQ(ts.success, 3);
  EXPECT_EQ(ts.total, 5);
  EXPECT_DOUBLE_EQ(*ts.rate, 0.6);
  EXPECT_EQ(a.traffic_signs.junction_checks, 3);
  EXPECT_DOUBLE_EQ(*a.mean, (0.0 + 1 + 1 + 1 + 0.6) / 5);

  // v0.0.4 never looks up successful routes: a table without them still works,
  // while v0.0.3 then needs the missing rows.
  const JunctionTable partial =
      JunctionTable::parse("route_id,junction_completion\n28035,0.3\n28048,0.2\n2373,0.1\n", "partial.csv");
  const AbilityResult a4 = compute_abilities(recs, b2d220(), AbilityVersion::kV004, &partial);
  ASSERT_TRUE(a4[Ability::kTrafficSigns].rate);
  EXPECT_DOUBLE_EQ(*a4[Ability::kTrafficSigns].rate, 0.6);
  const AbilityResult a3 = compute_abilities(recs, b2d220(), AbilityVersion::kV003, &partial);
  EXPECT_FALSE(a3[Ability::kTrafficSigns].rate);
  EXPECT_EQ(a3[Ability::kTrafficSigns].reason, kNeedsJunctionTable);
  // In the official iteration order: routes sorted by town (Town07 before Town12).
  EXPECT_EQ(a3.traffic_signs.missing_junction_routes, (std::vector<std::string>{"26458", "2050"}));
  EXPECT_FALSE(a3.mean);

  // Without a table: v0.0.4 needs the 3 failed TS routes.
  const AbilityResult none = compute_abilities(recs, b2d220(), AbilityVersion::kV004, nullptr);
  EXPECT_EQ(none[Ability::kTrafficSigns].reason, kNeedsJunctionTable);
  EXPECT_EQ(none.traffic_signs.missing_junction_routes.size(), 3u);
}

TEST(Ability, JunctionTableErrorsNameTheLine) {
  auto expect_bad = [](const std::string& text, const std::string& field) {
    try {
      JunctionTable::parse(text, "t.csv");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr);
      EXPECT_EQ(e.file(), "t.csv");
      EXPECT_NE(e.field().find(field), std::string::npos) << e.what();
    }
  };
  expect_bad("route,idx\n1,2\n", "line 1");                                            // unknown columns
  expect_bad("route_id,first_junction_index\n1,2\n", "line 1");                        // needs its length
  expect_bad("route_id,first_junction_index,dense_route_length\n1,0,10\n", "line 2");  // 1-based
  expect_bad("route_id,first_junction_index,dense_route_length\n1,11,10\n", "line 2");
  expect_bad("route_id,first_junction_index,dense_route_length\n1,x,10\n", "line 2");
  expect_bad("route_id,junction_completion\n1,0.5\n1,0.6\n", "line 3");  // duplicated route
  expect_bad("route_id,junction_completion\n1,nan\n", "line 2");
  expect_bad("route_id,first_junction_index,dense_route_length,junction_completion\n1,2,100,0.5\n", "line 2");
  expect_bad("# only a comment\n", "");
  // Consistent three-column rows are fine.
  const JunctionTable ok = JunctionTable::parse(
      "route_id,first_junction_index,dense_route_length,junction_completion\n1,2,100,0.1\n", "t");
  EXPECT_DOUBLE_EQ(ok.find("1")->junction_completion, 0.1);
}

TEST(Ability, UnknownRouteIdIsAWarningAndStaysOutOfAbilities) {
  std::vector<RecordSpec> s(2);
  s[0].route = "1711";
  s[1].route = "99999";
  const ResultFile f = ResultFile::parse(testing::merged_json_text(s), "m.json");
  std::vector<const RouteRecord*> recs;
  for (const auto& r : f.records()) recs.push_back(&r);
  const AbilityResult a = compute_abilities(recs, b2d220(), AbilityVersion::kV003, nullptr);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("99999"), std::string::npos);
  EXPECT_NE(a.warnings[0].find("not in"), std::string::npos);
  EXPECT_EQ(a[Ability::kEmergencyBrake].total, 1);
  EXPECT_EQ(a.routes_present, 1);
}

}  // namespace
}  // namespace dmoe::eval
