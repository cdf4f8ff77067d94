#include "dmoe/train/metrics.h"

#include <gtest/gtest.h>

#include <fstream>

#include "test_support.h"

namespace {

TEST(Metrics, AppendsRecordsAndAResumeDropsTheKilledRunsTail) {
  dmoe::test::TempDir dir;
  const auto p = dir / "metrics.jsonl";
  {
    dmoe::train::MetricsLog log(p);
    for (int s = 1; s <= 5; ++s)
      log.write({{"kind", "train"}, {"stage", "stage1"}, {"step", s}, {"loss", 1.0 / s}});
  }
  { std::ofstream(p, std::ios::app) << "{\"kind\": \"train\", \"st"; }  // torn by a kill
  EXPECT_EQ(dmoe::train::read_metrics(p).size(), 5u);
  {
    dmoe::train::MetricsLog log(p, 3);
    log.write({{"kind", "train"}, {"stage", "stage1"}, {"step", 4}, {"loss", 0.2}});
  }
  const auto recs = dmoe::train::read_metrics(p);
  ASSERT_EQ(recs.size(), 4u);
  EXPECT_EQ(recs.back()["step"], 4);
  EXPECT_DOUBLE_EQ(recs.back()["loss"].get<double>(), 0.2);
}

TEST(Metrics, CurvesPageDrawsEveryStageAndTheUsageMap) {
  std::vector<dmoe::Json> recs;
  for (int s = 1; s <= 4; ++s)
    recs.push_back({{"kind", "train"}, {"stage", "stage1"}, {"step", s}, {"loss", 2.0 / s}});
  for (int s = 5; s <= 8; ++s)
    recs.push_back({{"kind", "train"}, {"stage", "stage2"}, {"step", s}, {"loss", 1.0 / s}});
  recs.push_back({{"kind", "val"}, {"stage", "stage2"}, {"step", 8}, {"ade", 0.5}});
  recs.push_back(
      {{"kind", "usage"}, {"stage", "stage2"}, {"classes", {"A<", "B"}}, {"counts", {{3, 1}, {0, 4}}}});
  const std::string html = dmoe::train::curves_html(recs, "run <x>", {{"name", "r"}});
  EXPECT_NE(html.find("run &lt;x&gt;"), std::string::npos);
  EXPECT_NE(html.find(">stage1<"), std::string::npos);
  EXPECT_NE(html.find(">stage2<"), std::string::npos);
  EXPECT_NE(html.find("A&lt; → expert 0: 3"), std::string::npos);
  EXPECT_EQ(html.find("No Action MoE"), std::string::npos);
  // two loss polylines (one per stage) with 4 points each
  const auto first = html.find("<polyline");
  ASSERT_NE(first, std::string::npos);
  EXPECT_NE(html.find("<polyline", first + 1), std::string::npos);
}

}  // namespace
