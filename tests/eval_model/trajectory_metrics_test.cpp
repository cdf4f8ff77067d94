// The open-loop trajectory metrics (train/model trajectory_metrics.h) on hand-computed cases.
#include <gtest/gtest.h>

#include <vector>

#include "dmoe/model/trajectory_metrics.h"

namespace dmoe::model {
namespace {

// truth (0,0) (1,0) (2,0); pred (0,0) (1,1) (5,4): distances 0, 1, 5.
const std::vector<float> kTruth = {0, 0, 1, 0, 2, 0};
const std::vector<float> kPred = {0, 0, 1, 1, 5, 4};

TEST(TrajectoryMetrics, DistancesAdeFdeAndBothL2Definitions) {
  const std::vector<double> d = step_distances(kPred, kTruth);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_DOUBLE_EQ(d[0], 0);
  EXPECT_DOUBLE_EQ(d[1], 1);
  EXPECT_DOUBLE_EQ(d[2], 5);
  EXPECT_DOUBLE_EQ(average_displacement(d), 2);
  EXPECT_DOUBLE_EQ(final_displacement(d), 5);
  EXPECT_DOUBLE_EQ(l2_at(d, 1), 1);           // UniAD: at the step
  EXPECT_DOUBLE_EQ(l2_prefix_mean(d, 2), 3);  // VAD: (1 + 5) / 2, index 0 left out
  EXPECT_DOUBLE_EQ(l2_prefix_mean(d, 1), 1);
}

TEST(TrajectoryMetrics, UpstreamL1MseAndThresholdAccuracy) {
  // |errors| 0 0 0 1 3 4: l1 = 8 / 6, mse = 26 / 6
  EXPECT_DOUBLE_EQ(mean_abs_error(kPred, kTruth), 8.0 / 6.0);
  EXPECT_DOUBLE_EQ(mean_squared_error(kPred, kTruth), 26.0 / 6.0);
  // a point counts when both |dx| and |dy| are below tau: only the first at 0.5; two at 1.5
  EXPECT_DOUBLE_EQ(threshold_accuracy(kPred, kTruth, 0.5), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(threshold_accuracy(kPred, kTruth, 1.5), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(threshold_accuracy(kPred, kTruth, 0.0), 0.0);  // strict
}

TEST(TrajectoryMetrics, HorizonIndexNeedsTheHorizonToReach) {
  EXPECT_EQ(horizon_index(1, 21), 10);
  EXPECT_EQ(horizon_index(2, 21), 20);
  EXPECT_EQ(horizon_index(1, 10), -1);  // H = 10 ends at 0.9 s
  EXPECT_EQ(horizon_index(3, 21), -1);
}

TEST(TrajectoryMetrics, SumsAverageOverSamplesPerHorizon) {
  // H = 21, distance i at step i (pred x = i, truth 0) and a second sample with 0 error
  std::vector<float> truth(42, 0.0f), pred(42, 0.0f);
  for (int i = 0; i < 21; ++i) pred[static_cast<std::size_t>(2 * i)] = static_cast<float>(i);
  TrajectoryMetrics m(21);
  m.add(pred, truth, pred, truth);
  m.add(truth, truth);
  EXPECT_EQ(m.samples(), 2);
  EXPECT_DOUBLE_EQ(m.ade(), 10.0 / 2);
  EXPECT_DOUBLE_EQ(m.fde(), 20.0 / 2);
  EXPECT_DOUBLE_EQ(*m.l2_at_seconds(1), 10.0 / 2);
  EXPECT_DOUBLE_EQ(*m.l2_avg_seconds(1), 5.5 / 2);  // mean of 1..10
  EXPECT_DOUBLE_EQ(*m.l2_at_seconds(2), 20.0 / 2);
  EXPECT_DOUBLE_EQ(*m.l2_avg_seconds(2), 10.5 / 2);
  EXPECT_FALSE(m.l2_at_seconds(3).has_value());
  // accuracies only over the samples that had normalized pairs (the first): x errors 0..20
  EXPECT_DOUBLE_EQ(*m.accuracy(4), 1.0 / 21);  // tau 0.5: only step 0
  ASSERT_EQ(m.per_step().size(), 21u);
  EXPECT_DOUBLE_EQ(m.per_step()[4], 2.0);
  TrajectoryMetrics other(21);
  other.add(pred, truth);
  m.merge(other);
  EXPECT_EQ(m.samples(), 3);
  EXPECT_DOUBLE_EQ(m.ade(), 20.0 / 3);
}

TEST(TrajectoryMetrics, MismatchedTrajectoriesAreBadData) {
  EXPECT_THROW(step_distances(kPred, std::vector<float>{0, 0}), std::exception);
  TrajectoryMetrics m(4);
  EXPECT_THROW(m.add(kPred, kTruth), std::exception);  // 3 points for a horizon of 4
}

}  // namespace
}  // namespace dmoe::model
