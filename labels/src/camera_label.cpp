#include "dmoe/labels/camera_label.h"

namespace dmoe::labels {

std::array<std::string_view, kCandidateViewCount> candidate_view_names() {
  std::array<std::string_view, kCandidateViewCount> out;
  for (std::size_t k = 0; k < kCandidateViewCount; ++k) out[k] = dataset::camera_sensor(kCandidateViews[k]);
  return out;
}

const char* camera_label_name(CameraLabel l) {
  const auto c = label_camera(l);
  return c ? dataset::camera_sensor(*c) : kNullLabel.data();
}

std::optional<CameraLabel> camera_label_from_name(std::string_view s) {
  if (s == kNullLabel) return CameraLabel::kNull;
  const auto c = dataset::camera_from_sensor(s);
  return c ? camera_label_of(*c) : std::nullopt;
}

int camera_training_id(CameraLabel l) {
  return l == CameraLabel::kNull ? kNullTrainingId : static_cast<int>(l) - 1;
}

std::optional<dataset::Camera> label_camera(CameraLabel l) {
  if (l == CameraLabel::kNull) return std::nullopt;
  return kCandidateViews[static_cast<std::size_t>(l) - 1];
}

std::optional<CameraLabel> camera_label_of(dataset::Camera c) {
  for (std::size_t k = 0; k < kCandidateViewCount; ++k)
    if (kCandidateViews[k] == c) return static_cast<CameraLabel>(k + 1);
  return std::nullopt;
}

}  // namespace dmoe::labels
