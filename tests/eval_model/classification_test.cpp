// The routers' classification report against a hand-computed sklearn report.
#include <gtest/gtest.h>

#include <vector>

#include "dmoe/eval_model/classification.h"

namespace dmoe::eval_model {
namespace {

TEST(Classification, ReportMatchesTheHandComputedOne) {
  // truth 0 0 1 1 2 (and one unlabelled row), predicted 0 1 1 1 0; class d never occurs
  const std::vector<int> truth = {0, 0, 1, 1, 2, -1}, pred = {0, 1, 1, 1, 0, 2};
  const ClassificationReport r = classification_report(truth, pred, {"a", "b", "c", "d"});
  EXPECT_EQ(r.samples, 5);
  EXPECT_DOUBLE_EQ(r.accuracy, 0.6);
  const std::vector<std::vector<std::int64_t>> cm = {{1, 1, 0, 0}, {0, 2, 0, 0}, {1, 0, 0, 0}, {0, 0, 0, 0}};
  EXPECT_EQ(r.confusion, cm);
  EXPECT_DOUBLE_EQ(r.per_class[0].precision, 0.5);
  EXPECT_DOUBLE_EQ(r.per_class[0].recall, 0.5);
  EXPECT_DOUBLE_EQ(r.per_class[0].f1, 0.5);
  EXPECT_DOUBLE_EQ(r.per_class[1].precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.per_class[1].recall, 1.0);
  EXPECT_NEAR(r.per_class[1].f1, 0.8, 1e-12);
  EXPECT_EQ(r.per_class[2].predicted, 0);
  EXPECT_DOUBLE_EQ(r.per_class[2].precision, 0.0);  // zero_division = 0
  EXPECT_EQ(r.per_class[1].support, 2);
  // macro over the classes present in truth or predictions (a, b, c), as sklearn
  EXPECT_NEAR(r.macro_f1, (0.5 + 0.8 + 0.0) / 3, 1e-12);
  EXPECT_NEAR(r.macro_precision, (0.5 + 2.0 / 3.0) / 3, 1e-12);
  EXPECT_NEAR(r.macro_recall, 0.5, 1e-12);
  EXPECT_NEAR(r.weighted_f1, (2 * 0.5 + 2 * 0.8) / 5, 1e-12);
  const Json j = to_json(r);
  EXPECT_EQ(j["per_class"]["b"]["support"], 2);
  EXPECT_EQ(j["confusion"][2][0], 1);
}

TEST(Classification, EmptyAndBadInput) {
  const ClassificationReport r = classification_report(std::vector<int>{-1}, std::vector<int>{0}, {"a"});
  EXPECT_EQ(r.samples, 0);
  EXPECT_TRUE(to_json(r)["accuracy"].is_null());
  EXPECT_THROW(classification_report(std::vector<int>{3}, std::vector<int>{0}, {"a"}), std::exception);
  EXPECT_THROW(classification_report(std::vector<int>{0, 0}, std::vector<int>{0}, {"a"}), std::exception);
}

}  // namespace
}  // namespace dmoe::eval_model
