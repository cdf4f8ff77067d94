#include "dmoe/dataset/camera.h"

namespace dmoe::dataset {
namespace {

struct Names {
  const char* sensor;
  const char* folder;
};
// bench2drive-format.md §3 (data_collect.py::sensors), in Camera order.
constexpr std::array<Names, kCameraCount> kNames = {{
    {"CAM_FRONT", "rgb_front"},
    {"CAM_FRONT_LEFT", "rgb_front_left"},
    {"CAM_FRONT_RIGHT", "rgb_front_right"},
    {"CAM_BACK", "rgb_back"},
    {"CAM_BACK_LEFT", "rgb_back_left"},
    {"CAM_BACK_RIGHT", "rgb_back_right"},
}};

}  // namespace

const char* camera_sensor(Camera c) { return kNames[static_cast<std::size_t>(c)].sensor; }
const char* camera_folder(Camera c) { return kNames[static_cast<std::size_t>(c)].folder; }

std::optional<Camera> camera_from_sensor(std::string_view sensor_name) {
  for (Camera c : kAllCameras)
    if (sensor_name == camera_sensor(c)) return c;
  return std::nullopt;
}

}  // namespace dmoe::dataset
