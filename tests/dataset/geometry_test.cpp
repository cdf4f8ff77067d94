// Geometry against the real Bench2Drive frame (bench2drive-format.md §2.1, §3;
// drivemoe-implementation.md §4).
#include "dmoe/dataset/geometry.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/camera_rig.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

const AnnoFrame& real_frame() {
  static const AnnoFrame f = read_anno_frame(test::real_frame_json());
  return f;
}

TEST(Geometry, CarlaRotationYawOnlyIsPlanarRotation) {
  const Mat3 r = carla_rotation(0, 0, 90);
  // x axis (forward) rotates onto +y (right in the left-handed world).
  const Vec3 fwd = r * Vec3::UnitX();
  EXPECT_NEAR(fwd.x(), 0.0, 1e-12);
  EXPECT_NEAR(fwd.y(), 1.0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

TEST(Geometry, RigidInverseInvertsTransform) {
  const Mat4 m = carla_transform(Vec3{1, 2, 3}, Vec3{10, -20, 135});
  EXPECT_TRUE((rigid_inverse(m) * m).isApprox(Mat4::Identity(), 1e-12));
}

TEST(Geometry, EgoWorld2EgoAgreesWithLocationRotation) {
  const auto& ego = real_frame().ego();
  ASSERT_TRUE(ego.has_world2local);
  const Mat4 from_pose = rigid_inverse(carla_transform(ego.location, ego.rotation));
  EXPECT_LT((from_pose - ego.world2local).cwiseAbs().maxCoeff(), 1e-4);  // float32 noise on disk
}

TEST(Geometry, CameraWorld2CamAgreesWithLocationRotationAndCam2Ego) {
  const auto& f = real_frame();
  const Mat4 w2e = f.ego().world2local;
  int cameras = 0;
  for (const auto& mount : bench2drive_cameras()) {
    const Sensor* cam = f.find_sensor(camera_sensor(mount.id));
    ASSERT_NE(cam, nullptr) << camera_sensor(mount.id);
    ++cameras;
    const Mat4 from_pose = rigid_inverse(carla_transform(cam->location, cam->rotation));
    EXPECT_LT((from_pose - cam->world2sensor).cwiseAbs().maxCoeff(), 1e-4) << camera_sensor(mount.id);
    const Mat4 chained = rigid_inverse(cam->sensor2ego) * w2e;
    EXPECT_LT((chained - cam->world2sensor).cwiseAbs().maxCoeff(), 2e-4) << camera_sensor(mount.id);
    // The rig table (§3) reproduces cam2ego and K exactly.
    EXPECT_LT((camera_to_ego(mount) - cam->sensor2ego).cwiseAbs().maxCoeff(), 1e-6)
        << camera_sensor(mount.id);
    EXPECT_LT((intrinsic_from_fov(cam->image_width, cam->image_height, mount.fov_deg) - cam->intrinsic)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-6)
        << camera_sensor(mount.id);
  }
  EXPECT_EQ(cameras, 6);
}

TEST(Geometry, MakeCameraSensorReproducesRealCalibration) {
  const auto& f = real_frame();
  const Mat4 ego_to_world = rigid_inverse(f.ego().world2local);
  for (const auto& mount : bench2drive_cameras()) {
    const Sensor made = make_camera_sensor(mount, ego_to_world);
    const Sensor* real = f.find_sensor(camera_sensor(mount.id));
    ASSERT_NE(real, nullptr);
    EXPECT_LT((made.world2sensor - real->world2sensor).cwiseAbs().maxCoeff(), 2e-4)
        << camera_sensor(mount.id);
    EXPECT_LT((made.location - real->location).cwiseAbs().maxCoeff(), 1e-3) << camera_sensor(mount.id);
    EXPECT_EQ(made.image_width, 1600);
    EXPECT_EQ(made.image_height, 900);
  }
}

TEST(Geometry, PointTenMetresAheadProjectsInsideFrontCameraOnly) {
  const auto& f = real_frame();
  const Vec3 ahead = ego_to_world(f.ego(), Vec3{10.0, 0.0, 1.0});
  const Sensor* front = f.find_sensor("CAM_FRONT");
  ASSERT_NE(front, nullptr);
  auto ip = project_world_point(*front, ahead);
  ASSERT_TRUE(ip.has_value());
  EXPECT_TRUE(ip->inside);
  EXPECT_NEAR(ip->uv.x(), 800.0, 40.0);  // near the centre column (ego roll/pitch ~1 deg)
  EXPECT_NEAR(ip->depth, 9.2, 0.3);      // camera mounted 0.8 m ahead of the origin
  const Sensor* back = f.find_sensor("CAM_BACK");
  ASSERT_NE(back, nullptr);
  EXPECT_FALSE(project_world_point(*back, ahead).has_value());  // behind the back camera
  // The ego-frame path agrees with the world path.
  auto ip2 = project_ego_point(*front, Vec3{10.0, 0.0, 1.0});
  ASSERT_TRUE(ip2.has_value());
  EXPECT_NEAR(ip2->uv.x(), ip->uv.x(), 0.5);
  EXPECT_NEAR(ip2->uv.y(), ip->uv.y(), 0.5);
}

TEST(Geometry, SidePointsFallInTheSideCameras) {
  const auto& f = real_frame();
  const Vec3 back_left = ego_to_world(f.ego(), Vec3{-8.0, -6.0, 1.0});
  const Sensor* bl = f.find_sensor("CAM_BACK_LEFT");
  const Sensor* fr = f.find_sensor("CAM_FRONT_RIGHT");
  ASSERT_TRUE(bl && fr);
  EXPECT_TRUE(within_horizontal_fov(*bl, back_left));
  EXPECT_FALSE(within_horizontal_fov(*fr, back_left));
  auto ip = project_world_point(*bl, back_left);
  ASSERT_TRUE(ip.has_value());
  EXPECT_TRUE(ip->inside);
}

TEST(Geometry, DriveMoEEgoFrameIsForwardRight) {
  const auto& f = real_frame();
  const Vec2 origin{f.ego().location.x(), f.ego().location.y()};
  const double yaw = f.ego().rotation.z() * std::numbers::pi / 180.0;  // = degrees(theta) - 90
  const Vec2 fwd{std::cos(yaw), std::sin(yaw)};
  const Vec2 right{-std::sin(yaw), std::cos(yaw)};  // left-handed world: +90 deg yaw is right
  const Vec2 a = world_to_ego_2d(origin + 10.0 * fwd, origin, f.theta);
  EXPECT_NEAR(a.x(), 10.0, 1e-3);
  EXPECT_NEAR(a.y(), 0.0, 1e-3);
  const Vec2 b = world_to_ego_2d(origin + 3.0 * right, origin, f.theta);
  EXPECT_NEAR(b.x(), 0.0, 1e-3);
  EXPECT_NEAR(b.y(), 3.0, 1e-3);
  const Vec2 back = ego_to_world_2d(Vec2{4.0, -2.0}, origin, f.theta);
  EXPECT_TRUE(world_to_ego_2d(back, origin, f.theta).isApprox(Vec2{4.0, -2.0}, 1e-9));
  // NaN theta is treated as 0 (drivemoe-implementation.md §4).
  EXPECT_DOUBLE_EQ(ego_heading_from_theta(std::nan("")), -std::numbers::pi / 2.0);
}

TEST(Geometry, EmergencyVehiclesByTypeId) {
  int police = 0;
  for (const auto& b : real_frame().boxes)
    if (is_emergency_vehicle(b.type_id)) ++police;
  EXPECT_EQ(police, 1);  // vehicle.dodge.charger_police_2020 of the Accident scenario
  EXPECT_TRUE(is_emergency_vehicle("vehicle.ford.ambulance"));
  EXPECT_TRUE(is_emergency_vehicle("vehicle.carlamotors.firetruck"));
  EXPECT_TRUE(is_emergency_vehicle("vehicle.dodge.charger_police"));
  EXPECT_FALSE(is_emergency_vehicle("vehicle.lincoln.mkz_2020"));
  EXPECT_FALSE(is_emergency_vehicle("vehicle.ford.ambulance2"));
}

}  // namespace
}  // namespace dmoe::dataset
