// Separating-axis overlap and the per-step collision of a trajectory with boxes.npy rows.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "dmoe/eval_model/collision.h"

namespace dmoe::eval_model {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Collision, AxisAlignedBoxesOverlapOnlyWhenTheyShareArea) {
  const OrientedBox a{0, 0, 2, 1, 0};
  EXPECT_TRUE(boxes_overlap(a, a));
  EXPECT_TRUE(boxes_overlap(a, {3.9, 0, 2, 1, 0}));
  EXPECT_FALSE(boxes_overlap(a, {4.0, 0, 2, 1, 0}));  // touching edges do not count
  EXPECT_FALSE(boxes_overlap(a, {5, 0, 2, 1, 0}));
  EXPECT_FALSE(boxes_overlap(a, {0, 2.5, 2, 1, 0}));
}

TEST(Collision, RotatedBoxesUseTheirOwnAxes) {
  // two thin parallel diagonal boxes 1.41 m apart across their width: bounding boxes overlap, SAT separates
  EXPECT_FALSE(boxes_overlap({0, 0, 3, 0.2, kPi / 4}, {1, -1, 3, 0.2, kPi / 4}));
  EXPECT_TRUE(boxes_overlap({0, 0, 3, 0.2, kPi / 4}, {0.1, -0.1, 3, 0.2, kPi / 4}));
  // a cross
  EXPECT_TRUE(boxes_overlap({0, 0, 2, 0.5, 0}, {0, 0, 2, 0.5, kPi / 2}));
  // a diamond's corner at x = c - sqrt(2) against a unit square's edge at x = 1
  EXPECT_TRUE(boxes_overlap({0, 0, 1, 1, 0}, {2.3, 0, 1, 1, kPi / 4}));
  EXPECT_FALSE(boxes_overlap({0, 0, 1, 1, 0}, {2.5, 0, 1, 1, kPi / 4}));
}

TEST(Collision, HeadingsFollowConsecutivePoints) {
  const std::vector<double> y = trajectory_headings(std::vector<float>{0, 0, 1, 0, 1, 1});
  ASSERT_EQ(y.size(), 3u);
  EXPECT_DOUBLE_EQ(y[0], 0);  // the first step from the next point
  EXPECT_DOUBLE_EQ(y[1], 0);
  EXPECT_DOUBLE_EQ(y[2], kPi / 2);
  // standing still keeps the last heading (0 at the start)
  const std::vector<double> s = trajectory_headings(std::vector<float>{0, 0, 0, 1, 0, 1});
  EXPECT_DOUBLE_EQ(s[0], kPi / 2);
  EXPECT_DOUBLE_EQ(s[2], kPi / 2);
  for (double v : trajectory_headings(std::vector<float>(6, 0.0f))) EXPECT_EQ(v, 0);
}

TEST(Collision, PerStepAgainstValidBoxesOnly) {
  // H = 2: the ego (half 2 x 1) at (0,0) then (5,0)
  const std::vector<float> traj = {0, 0, 5, 0};
  // actor 0: (10,0) at step 0, (8,0) at step 1 (overlaps the ego at 5: 7 > 6)
  // actor 1: on the ego at step 0 but invalid there, far at step 1
  const std::vector<float> boxes = {10, 0, 2, 1, 0, 1, 8,  0, 2, 1, 0, 1,  //
                                    0,  0, 2, 1, 0, 0, 50, 0, 2, 1, 0, 1};
  const std::vector<bool> hit = collisions_along(traj, 2, 1, boxes, 2);
  ASSERT_EQ(hit.size(), 2u);
  EXPECT_FALSE(hit[0]);
  EXPECT_TRUE(hit[1]);
  // only the first actor considered: the same; no actors: nothing
  EXPECT_EQ(collisions_along(traj, 2, 1, boxes, 1), hit);
  EXPECT_EQ(collisions_along(traj, 2, 1, {}, 0), (std::vector<bool>{false, false}));
  // a turned ego misses: heading pi/2 at step 1 makes it 2 wide along x (5 +- 1 < 6)
  const std::vector<float> turn = {5, -3, 5, 0};
  EXPECT_FALSE(collisions_along(turn, 2, 1, boxes, 1)[1]);
  EXPECT_THROW(collisions_along(traj, 2, 1, boxes, 3), std::exception);  // fewer values than 3 boxes
}

}  // namespace
}  // namespace dmoe::eval_model
