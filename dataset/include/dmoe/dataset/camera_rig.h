// The Bench2Drive camera rig (bench2drive-format.md §3): the six RGB cameras,
// their folders, mounts in the ego frame and fields of view.
#pragma once

#include <array>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/dataset/camera.h"

namespace dmoe::dataset {

struct CameraMount {
  Camera id;       // its sensor name and image folder: camera_sensor(id), camera_folder(id)
  double x, y, z;  // mount in the ego frame (CARLA axes), metres
  double yaw_deg;  // positive = right
  double fov_deg;
};

// The six cameras in Camera order (§3 table).
const std::array<CameraMount, kCameraCount>& bench2drive_cameras();
const CameraMount& camera_mount(Camera id);

inline constexpr int kDefaultImageWidth = 1600, kDefaultImageHeight = 900;

// cam2ego for a mount: translation (x, y, z), rotation yaw only (pitch = roll = 0).
Mat4 camera_to_ego(const CameraMount& mount);
// A complete camera Sensor for an ego whose actor->world transform is `ego_to_world`,
// as Bench2Drive writes it: location/rotation in world, world2cam = inv(cam2ego)·world2ego.
Sensor make_camera_sensor(const CameraMount& mount, const Mat4& ego_to_world, int width = kDefaultImageWidth,
                          int height = kDefaultImageHeight);

}  // namespace dmoe::dataset
