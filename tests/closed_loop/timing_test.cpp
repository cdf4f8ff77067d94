// The DriveMoE agent's clock (drivemoe-implementation.md §6.2 "Timing").
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dmoe/closed_loop/agent.h"
#include "dmoe/closed_loop/agent_timing.h"

namespace dmoe::closed_loop {
namespace {

TEST(AgentTiming, Schedule) {
  AgentTiming t{TimingConfig{}};
  for (int k = 0; k <= 10; ++k) {
    EXPECT_TRUE(t.in_warmup(k)) << k;
    EXPECT_FALSE(t.is_inference_tick(k)) << k;
  }
  EXPECT_FALSE(t.in_warmup(11));
  EXPECT_TRUE(t.is_inference_tick(11));
  EXPECT_FALSE(t.is_inference_tick(12));
  EXPECT_TRUE(t.is_inference_tick(13));
  // Cameras: inference ticks and the history image's ticks (t - 2): every odd tick from 9.
  EXPECT_FALSE(t.needs_cameras(7));
  EXPECT_FALSE(t.needs_cameras(8));
  EXPECT_TRUE(t.needs_cameras(9));
  EXPECT_FALSE(t.needs_cameras(10));
  EXPECT_TRUE(t.needs_cameras(11));
  EXPECT_FALSE(t.needs_cameras(12));
  EXPECT_EQ(t.history_tick(11), 9);
  EXPECT_EQ(t.proprio_ticks(11), (std::vector<int>{2, 4, 6, 8, 10}));
  EXPECT_EQ(t.proprio_ticks(21), (std::vector<int>{12, 14, 16, 18, 20}));
  EXPECT_TRUE(t.proprio_ticks(12).empty());
}

TEST(AgentTiming, QueueFeedsProprioInTheCurrentEgoFrame) {
  AgentTiming t{TimingConfig{}};
  // Along +x at 1 m per tick facing +x (compass pi/2, yaw 0); the last tick faces +y.
  for (int k = 0; k <= 11; ++k) {
    TickRecord r;
    r.tick = k;
    r.position = Vec2(k, 0.0);
    r.compass = std::numbers::pi / 2;  // yaw 0: facing +x
    r.speed = k;
    if (k == 11) r.compass = std::numbers::pi;  // yaw pi/2: facing +y (right turn in CARLA)
    if (k == 9) r.front = cv::Mat(2, 2, CV_8UC3, cv::Scalar(9, 9, 9));
    t.push(r);
  }
  ASSERT_EQ(t.queue().size(), 11u);  // ticks 1..11
  EXPECT_EQ(t.queue().front().tick, 1);
  const auto p = t.proprio();
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0].tick, 2);
  EXPECT_EQ(p[4].tick, 10);
  // Tick 10 at (10, 0), seen from (11, 0) facing +y (right = -x): 1 m to the right.
  EXPECT_NEAR(p[4].position.x(), 0.0, 1e-12);
  EXPECT_NEAR(p[4].position.y(), 1.0, 1e-12);
  EXPECT_NEAR(p[4].heading, -std::numbers::pi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(p[0].speed, 2.0);
  EXPECT_EQ(t.history_front().at<cv::Vec3b>(0, 0)[0], 9);  // queue[-3] = tick 9
}

TEST(AgentTiming, JpegReencodeKeepsTheSize) {
  cv::Mat img(32, 48, CV_8UC3, cv::Scalar(10, 120, 240));
  const cv::Mat r = reencode_jpeg(img, 20);
  EXPECT_EQ(r.size(), img.size());
  EXPECT_EQ(r.type(), CV_8UC3);
  EXPECT_LT(cv::norm(r, img, cv::NORM_INF), 40.0);
}

// A planner that records what it is given.
class RecordingPlanner : public WaypointPlanner {
 public:
  std::vector<int> ticks;
  std::vector<std::size_t> cameras, proprio;
  std::vector<Vec2> plan(const PlannerInput& in) override {
    ticks.push_back(in.obs->tick);
    cameras.push_back(in.cameras.size());
    proprio.push_back(in.proprio.size());
    std::vector<Vec2> w;
    for (int i = 0; i < 10; ++i) w.emplace_back(0.5 * (i + 1), 0.0);
    return w;
  }
};

TEST(DriveMoeAgent, WarmupBrakeInferenceEverySecondTickReuse) {
  auto planner = std::make_unique<RecordingPlanner>();
  RecordingPlanner* p = planner.get();
  ClosedLoopConfig cfg;
  DriveMoeAgent agent("m", std::move(planner), cfg);
  std::vector<Control> out;
  for (int k = 0; k < 16; ++k) {
    Observation o;
    o.tick = k;
    o.ego.speed = 5.0;
    o.ego.compass = std::numbers::pi / 2;
    if (agent.needs_cameras(k)) o.cameras.assign(6, cv::Mat(16, 16, CV_8UC3, cv::Scalar(50, 50, 50)));
    out.push_back(agent.act(o));
  }
  for (int k = 0; k <= 10; ++k) EXPECT_DOUBLE_EQ(out[static_cast<std::size_t>(k)].brake, 1.0) << k;
  EXPECT_EQ(p->ticks, (std::vector<int>{11, 13, 15}));
  EXPECT_EQ(p->cameras, (std::vector<std::size_t>{6, 6, 6}));
  EXPECT_EQ(p->proprio, (std::vector<std::size_t>{5, 5, 5}));
  EXPECT_DOUBLE_EQ(out[11].brake, 0.0);
  EXPECT_EQ(out[12].throttle, out[11].throttle);  // reused
  EXPECT_EQ(out[12].steer, out[11].steer);
  ASSERT_TRUE(agent.predicted_trajectory().has_value());
}

}  // namespace
}  // namespace dmoe::closed_loop
