// The synthetic cameras see the world where the anno geometry says: a vehicle
// placed back-left of the ego changes pixels in CAM_BACK_LEFT and not in
// CAM_FRONT_RIGHT (issue 3), rendered from a real town and the anno sensors.
#include <gtest/gtest.h>

#include <map>
#include <opencv2/core.hpp>

#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/synth/anno_builder.h"
#include "dmoe/synth/scene_renderer.h"
#include "dmoe/synth/town.h"
#include "dmoe/synth/weather_presets.h"
#include "dmoe/synth/world_scene.h"

namespace dmoe::synth {
namespace {

int changed_pixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  int n = 0;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const cv::Vec3b p = d.at<cv::Vec3b>(y, x);
      n += (p[0] > 8 || p[1] > 8 || p[2] > 8);
    }
  return n;
}

TEST(SynthCamera, AVehicleBackLeftShowsInTheBackLeftViewOnly) {
  const Town town = build_town("Town12", 0.5);
  World w(town, 1);
  // The ego on the highway's middle lane, away from junctions.
  Actor ego;
  ego.id = 100;
  ego.extent = Vec3(2.45, 0.92, 0.75);
  ego.bbx_loc = Vec3(0, 0, 0.75);
  const Lane& lane = town.lane({town.highway.h1, -2});
  const Pose2 q = lane.pose_at(200.0);
  ego.pos = q.p;
  ego.yaw = q.yaw;
  w.add_actor(ego);
  const dataset::Weather& weather = weather_preset(0);
  const AnnoBuilder ab(160, 90, weather, 20, 40);
  const auto sensors = ab.sensors(w.ego());
  RenderOptions ro;
  ro.width = 160;
  ro.height = 90;
  SceneRenderer r(town.scene, ro);
  const DynamicScene empty = snapshot_scene(w, weather);
  // A car beside and behind the ego, one lane to the left: ego frame (-2.5, -lane width).
  Actor car;
  car.id = 101;
  car.kind = ActorKind::kCar;
  car.extent = Vec3(2.3, 1.0, 0.75);
  car.bbx_loc = Vec3(0, 0, 0.75);
  car.rgb[0] = 200;
  car.rgb[1] = 30;
  car.rgb[2] = 30;
  car.pos = q.p - 2.5 * heading_vec(q.yaw) - town.highway.lane_width * right_vec(q.yaw);
  car.yaw = q.yaw;
  w.add_actor(car);
  const DynamicScene with_car = snapshot_scene(w, weather);
  ASSERT_EQ(with_car.actors.size(), 1u);
  // The box centre projects into CAM_BACK_LEFT (the reader's own projection).
  const auto* bl = &sensors[static_cast<std::size_t>(dataset::Camera::kBackLeft)];
  const auto ip = dataset::project_world_point(*bl, with_car.actors[0].center);
  ASSERT_TRUE(ip.has_value());
  EXPECT_TRUE(ip->inside);
  std::map<std::string, int> changed;
  for (int c = 0; c < 6; ++c) {
    const auto& s = sensors[static_cast<std::size_t>(c)];
    changed[s.name] = changed_pixels(r.render(empty, s), r.render(with_car, s));
  }
  EXPECT_GT(changed["CAM_BACK_LEFT"], 200) << "the car should cover part of the back-left view";
  EXPECT_EQ(changed["CAM_FRONT_RIGHT"], 0);
  EXPECT_EQ(changed["CAM_FRONT"], 0);
  EXPECT_EQ(changed["CAM_BACK_RIGHT"], 0);
}

}  // namespace
}  // namespace dmoe::synth
