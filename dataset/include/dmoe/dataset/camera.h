// The six RGB cameras of the Bench2Drive rig (bench2drive-format.md §3): the
// one camera vocabulary of the toolkit. Their sensor names are the anno
// `sensors` keys and the camera label strings; their folders hold the images
// (camera/rgb_*). Mounts and fields of view: camera_rig.h. The Vision router's
// labels (NULL + five candidate views) are built on these: dmoe/labels/camera_label.h.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace dmoe::dataset {

// In the sensor order of §3 (CAM_FRONT … CAM_BACK_RIGHT).
enum class Camera : std::uint8_t { kFront, kFrontLeft, kFrontRight, kBack, kBackLeft, kBackRight };
inline constexpr std::size_t kCameraCount = 6;
inline constexpr std::array<Camera, kCameraCount> kAllCameras = {Camera::kFront,      Camera::kFrontLeft,
                                                                 Camera::kFrontRight, Camera::kBack,
                                                                 Camera::kBackLeft,   Camera::kBackRight};
const char* camera_sensor(Camera c);  // "CAM_FRONT", … (anno `sensors` keys)
const char* camera_folder(Camera c);  // "rgb_front", … (image folders under camera/)
std::optional<Camera> camera_from_sensor(std::string_view sensor_name);  // "CAM_BACK_LEFT" -> kBackLeft

}  // namespace dmoe::dataset
