#include "dmoe/dataset/camera_rig.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dmoe/dataset/geometry.h"

namespace dmoe::dataset {

const std::array<CameraMount, kCameraCount>& bench2drive_cameras() {
  // bench2drive-format.md §3 (data_collect.py::sensors).
  static const std::array<CameraMount, kCameraCount> kRig = {{
      {Camera::kFront, 0.80, 0.00, 1.60, 0.0, 70.0},
      {Camera::kFrontLeft, 0.27, -0.55, 1.60, -55.0, 70.0},
      {Camera::kFrontRight, 0.27, 0.55, 1.60, 55.0, 70.0},
      {Camera::kBack, -2.00, 0.00, 1.60, 180.0, 110.0},
      {Camera::kBackLeft, -0.32, -0.55, 1.60, -110.0, 70.0},
      {Camera::kBackRight, -0.32, 0.55, 1.60, 110.0, 70.0},
  }};
  return kRig;
}

const CameraMount& camera_mount(Camera id) { return bench2drive_cameras()[static_cast<std::size_t>(id)]; }

Mat4 camera_to_ego(const CameraMount& mount) {
  return carla_transform(Vec3{mount.x, mount.y, mount.z}, Vec3{0.0, 0.0, mount.yaw_deg});
}

Sensor make_camera_sensor(const CameraMount& mount, const Mat4& ego_to_world, int width, int height) {
  Sensor s;
  s.name = camera_sensor(mount.id);
  s.kind = SensorKind::kCamera;
  s.sensor2ego = camera_to_ego(mount);
  const Mat4 cam_to_world = ego_to_world * s.sensor2ego;
  s.world2sensor = rigid_inverse(cam_to_world);
  s.location = cam_to_world.topRightCorner<3, 1>();
  // Recover [pitch, roll, yaw] from the rotation (inverse of carla_rotation).
  const Mat3 r = cam_to_world.topLeftCorner<3, 3>();
  constexpr double kRad = 180.0 / std::numbers::pi;
  const double pitch = std::asin(std::clamp(r(2, 0), -1.0, 1.0)) * kRad;
  const double roll = std::atan2(-r(2, 1), r(2, 2)) * kRad;
  const double yaw = std::atan2(r(1, 0), r(0, 0)) * kRad;
  s.rotation = Vec3{pitch, roll, yaw};
  s.intrinsic = intrinsic_from_fov(width, height, mount.fov_deg);
  s.fov = mount.fov_deg;
  s.image_width = width;
  s.image_height = height;
  return s;
}

}  // namespace dmoe::dataset
