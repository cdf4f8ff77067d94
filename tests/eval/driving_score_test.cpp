// DS, SR, success and penalties (bench2drive-format.md §6.1, §6.2, §6.6).
#include "dmoe/eval/driving_score.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "dmoe/eval/efficiency.h"
#include "dmoe/eval/merge.h"
#include "dmoe/eval/report.h"
#include "eval_fixtures.h"

namespace dmoe::eval {
namespace {

using testing::taxonomy;

std::string two_dp(double v) { return fmt::format("{:.2f}", v); }

TEST(DrivingScore, UniadBaseMatchesThePublishedRow) {
  // §6.6: UniAD-Base 45.81 / 16.36 / 129.21 (v0.0.3 table), 218 records.
  EvalOptions o;
  o.input = testing::uniad_base();
  const EvalReport r = evaluate(o);
  EXPECT_EQ(r.results.kind, InputKind::kMergedFile);
  EXPECT_EQ(r.driving.eval_num, 218u);
  EXPECT_EQ(two_dp(r.driving.driving_score), "45.81");
  EXPECT_EQ(two_dp(100 * r.driving.success_rate), "16.36");
  EXPECT_EQ(r.driving.success_count, 36u);
  ASSERT_TRUE(r.efficiency.value);
  EXPECT_EQ(two_dp(*r.efficiency.value), "129.21");
  // Recomputed DS agrees with what the file states (sums in its record order).
  EXPECT_NEAR(r.driving.driving_score, *r.results.files[0].stated_driving_score(), 1e-12);
  EXPECT_DOUBLE_EQ(r.driving.success_rate, *r.results.files[0].stated_success_rate());
  // 218 != 220 is recorded, never silent.
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.find("218 records, not 220") != std::string::npos;
  EXPECT_TRUE(warned);
  // Every record's penalty agrees with its infraction lists.
  for (const auto& ro : r.routes)
    EXPECT_TRUE(ro.penalty.penalty_ok && ro.penalty.composed_ok) << ro.record->route_id;
}

TEST(DrivingScore, SuccessIgnoresOnlyMinSpeed) {
  const ResultSet set = load_results(taxonomy("per_route/2283/checkpoint_endpoint.json"));
  ASSERT_EQ(set.records.size(), 1u);
  const RouteRecord& r = *set.records[0];
  EXPECT_EQ(r.status, "Completed");
  EXPECT_EQ(r.score_composed, 100.0);
  EXPECT_EQ(r.list(Infraction::kRouteDev).size(), 1u);
  EXPECT_FALSE(is_success(r));  // §6.2: DS 100 but route_dev -> not a success
}

struct SingleRoute {
  const char* path;
  const char* route_id;
  const char* status;
  bool success;
  double penalty;           // the recorded score_penalty
  double expected_penalty;  // from the infraction lists (§6.1 factors)
  double composed;
  const char* reason;  // failure_reason, nullptr for a non-failure
};

void PrintTo(const SingleRoute& p, std::ostream* os) { *os << p.route_id; }

class SingleRouteFixture : public ::testing::TestWithParam<SingleRoute> {};

TEST_P(SingleRouteFixture, StatusAndPenaltyAsTheOfficialCode) {
  const SingleRoute& p = GetParam();
  const ResultSet set = load_results(taxonomy(p.path));
  EXPECT_EQ(set.kind, InputKind::kCheckpointFile);
  ASSERT_EQ(set.records.size(), 1u);
  const RouteRecord& r = *set.records[0];
  EXPECT_EQ(r.route_id, p.route_id);
  EXPECT_EQ(r.status, p.status);
  EXPECT_EQ(is_success(r), p.success);
  EXPECT_DOUBLE_EQ(r.score_penalty, p.penalty);
  EXPECT_DOUBLE_EQ(r.score_composed, p.composed);
  const PenaltyCheck c = check_penalty(r);
  EXPECT_NEAR(c.expected, p.expected_penalty, 1e-12);
  EXPECT_TRUE(c.penalty_ok) << c.problem;
  EXPECT_TRUE(c.composed_ok) << c.problem;
  Warnings w;
  EXPECT_TRUE(check_record(r, w)) << (w.empty() ? "" : w.front());
  const auto reason = failure_reason(r.status);
  if (p.reason) {
    ASSERT_TRUE(reason);
    EXPECT_EQ(*reason, p.reason);
  } else {
    EXPECT_FALSE(reason);
  }
  const DrivingScore ds = compute_driving_score(set.records);
  EXPECT_DOUBLE_EQ(ds.driving_score, p.composed / 220);  // one route over 220
  EXPECT_DOUBLE_EQ(ds.success_rate, p.success ? 1.0 / 220 : 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Taxonomy, SingleRouteFixture,
    ::testing::Values(SingleRoute{"expert/per_route/1711/endpoint.json", "RouteScenario_1711_rep0",
                                  "Completed", true, 1.0, 1.0, 100.0, nullptr},
                      SingleRoute{"expert/per_route/3457/endpoint.json", "RouteScenario_3457_rep0",
                                  "Failed - TickRuntime", false, 1.0, 1.0, 36.39, "TickRuntime"},
                      // collisions_layout x0.65; vehicle_blocked ends the route without penalty
                      SingleRoute{"expert/per_route/23910/endpoint.json", "RouteScenario_23910_rep0",
                                  "Failed - Agent got blocked", false, 0.65, 0.65, 17.68,
                                  "Agent got blocked"},
                      // outside_route_lanes: x(1 - 4.1/100) from the rounded message; the leaderboard used
                      // the unrounded pct
                      SingleRoute{"expert/per_route/26394/endpoint.json", "RouteScenario_26394_rep0",
                                  "Completed", false, 0.958964, 0.959, 95.89636, nullptr},
                      SingleRoute{"per_route/2283/checkpoint_endpoint.json", "RouteScenario_2283_rep0",
                                  "Completed", false, 1.0, 1.0, 100.0, nullptr},
                      // collisions_vehicle x0.6; route_dev ends the route without penalty
                      SingleRoute{"per_route/11755/checkpoint_endpoint.json", "RouteScenario_11755_rep0",
                                  "Failed - Agent deviated from the route", false, 0.6, 0.6, 29.628,
                                  "Agent deviated from the route"},
                      SingleRoute{"per_route/24206/checkpoint_endpoint.json", "RouteScenario_24206_rep0",
                                  "Failed - Simulation crashed", false, 1.0, 1.0, 0.0, "Simulation crashed"}),
    [](const ::testing::TestParamInfo<SingleRoute>& param_info) {
      std::string id = param_info.param.route_id;  // RouteScenario_1711_rep0 -> Route1711
      return "Route" + id.substr(14, id.find('_', 14) - 14);
    });

TEST(DrivingScore, CrashedRunIsSkippedByEfficiency) {
  const ResultSet set = load_results(taxonomy("per_route/24206/checkpoint_endpoint.json"));
  ASSERT_TRUE(set.files[0].entry_status());
  EXPECT_EQ(*set.files[0].entry_status(), "Crashed");
  EXPECT_EQ(set.records[0]->infraction_total(), 0u);
  const EfficiencyResult e = compute_efficiency(set.records);
  EXPECT_EQ(e.skipped_routes, 1u);  // empty min-speed list: skipped, not zero (§6.4)
  EXPECT_FALSE(e.value);
  bool warned = false;
  for (const auto& w : set.warnings) warned |= w.find("Crashed") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(DrivingScore, UnfinishedCheckpointHasNoRecordAndIsReported) {
  EvalOptions o;
  o.input = taxonomy("per_route/24759/checkpoint_endpoint.json");
  const EvalReport r = evaluate(o);
  EXPECT_EQ(r.driving.eval_num, 0u);
  EXPECT_EQ(r.driving.driving_score, 0.0);
  bool progress = false, empty = false;
  for (const auto& w : r.warnings) {
    progress |= w.find("progress 0/1") != std::string::npos;
    empty |= w.find("records is empty") != std::string::npos;
  }
  EXPECT_TRUE(progress);
  EXPECT_TRUE(empty);
}

TEST(DrivingScore, EfficiencyParsesTheFirstPercentLikeTheRegex) {
  EXPECT_EQ(first_percent("Average speed is 346.09% of the surrounding traffic's one"), 346.09);
  EXPECT_EQ(first_percent("Average speed is 100% of the surrounding traffic's one"), 100.0);
  EXPECT_EQ(first_percent("12.% x"), 12.0);
  EXPECT_EQ(first_percent("a 1.5% and 7%"), 1.5);
  // Python: re.search(r'\b\d+\.?\d*%', 'x12.5%') finds '5%' (no boundary before '1' or '2').
  EXPECT_EQ(first_percent("x12.5%"), 5.0);
  EXPECT_EQ(first_percent("_7%"), std::nullopt);
  EXPECT_EQ(first_percent("\xc3\xa9"
                          "7%"),
            std::nullopt);  // 'é7%': a letter is a word character
  EXPECT_EQ(first_percent("v=3.25 at 40%"), 40.0);
  EXPECT_EQ(first_percent("no number here"), std::nullopt);
}

TEST(DrivingScore, EfficiencyDropsValuesOver1000) {
  // PDM-Lite: the published 250.03924965239113 (merged_ability.json "Driving Efficiency").
  const ResultSet set = load_results(testing::pdm_dir() / "merged.json");
  const EfficiencyResult e = compute_efficiency(set.records);
  ASSERT_TRUE(e.value);
  EXPECT_DOUBLE_EQ(*e.value, 250.03924965239113);
  EXPECT_GT(e.dropped_values, 0u);  // 1098.69 %, 1733.82 % in RouteScenario_4937
  EXPECT_EQ(e.routes, 220u);
}

}  // namespace
}  // namespace dmoe::eval
