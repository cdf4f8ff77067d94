#include "dmoe/rules/map_context.h"

#include <gtest/gtest.h>

#include "rule_test_support.h"

namespace {

using namespace dmoe::rules::testing;

TEST(MapContext, LaneGraphFromTopology) {
  auto m = junction_map();
  const auto* road1 = m->map().find_lane(1, -1);
  ASSERT_NE(road1, nullptr);
  const auto* seg = &road1->segments.front();
  ASSERT_EQ(m->successors(seg).size(), 2u);
  const auto* straight = m->successors(seg).front();
  EXPECT_EQ(m->key_of(straight).road, 10);
  ASSERT_EQ(m->predecessors(straight).size(), 1u);
  EXPECT_EQ(m->predecessors(straight).front(), seg);
  EXPECT_TRUE(m->successors(&m->map().find_lane(1, 1)->segments.front()).empty());  // links to a missing road
}

TEST(MapContext, JunctionAheadAndBehind) {
  auto m = junction_map();
  const auto* seg = &m->map().find_lane(1, -1)->segments.front();
  // Point 180 of road 1 is x = 90: the junction starts at x = 100 (road 10).
  const auto j = m->find_junction(seg, 180, 0.0, 30.0, 30.0);
  EXPECT_FALSE(j.in_junction);
  ASSERT_TRUE(j.ahead.has_value());
  EXPECT_NEAR(*j.ahead, 10.0, 0.6);
  EXPECT_FALSE(j.behind.has_value());
  EXPECT_EQ(m->key_of(j.ahead_segment).road, 10);
  EXPECT_FALSE(m->find_junction(seg, 180, 0.0, 5.0, 5.0).ahead.has_value());  // beyond the limit
  // From the straight-on exit road, the junction is behind.
  const auto* out = &m->map().find_lane(12, -1)->segments.front();
  const auto b = m->find_junction(out, 10, 0.0, 30.0, 30.0);
  ASSERT_TRUE(b.behind.has_value());
  EXPECT_NEAR(*b.behind, 5.0, 0.6);
  const auto* in = &m->map().find_lane(10, -1)->segments.front();
  EXPECT_TRUE(m->find_junction(in, 5, 0.0, 10.0, 10.0).in_junction);
}

TEST(MapContext, ProjectAlongGivesTheLateralOffsetAcrossSegments) {
  auto m = junction_map();
  const auto* seg = &m->map().find_lane(1, -1)->segments.front();
  // +y is right of a lane heading +x (CARLA, left-handed).
  const auto r = m->project_along(seg, 180, 105.0, 1.2, 5.0, 30.0);  // on road 10, past the segment end
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->lateral, 1.2, 1e-6);
  EXPECT_NEAR(r->along, 15.0, 0.6);
  EXPECT_NEAR(r->overshoot, 0.0, 1e-9);
  EXPECT_NEAR(r->heading_deg, 0.0, 1e-6);
  const auto l = m->project_along(seg, 180, 80.0, -2.0, 20.0, 5.0);
  ASSERT_TRUE(l.has_value());
  EXPECT_NEAR(l->lateral, -2.0, 1e-6);
  EXPECT_NEAR(l->along, -10.0, 0.6);
  // Beyond the walked stretch: the projection is clamped and says by how much.
  const auto far = m->project_along(seg, 180, 60.0, 0.0, 10.0, 5.0);
  ASSERT_TRUE(far.has_value());
  EXPECT_NEAR(far->overshoot, 20.0, 0.6);
}

}  // namespace
