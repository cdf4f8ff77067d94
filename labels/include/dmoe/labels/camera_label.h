// The Vision router's label of a frame (drivemoe-implementation.md §2.1):
// NULL (no critical view) or one of the five candidate views, each a camera
// of the rig (dmoe/dataset/camera.h; CAM_FRONT is always an input, never a
// label). The label strings are the upstream file values: "NULL" and the
// views' sensor names.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "dmoe/dataset/camera.h"

namespace dmoe::labels {

// Value = the label code the shards and the audit store (NULL 0, then the
// candidate views in order).
enum class CameraLabel : std::uint8_t { kNull, kFrontLeft, kFrontRight, kBack, kBackLeft, kBackRight };
inline constexpr std::size_t kCameraLabelCount = 6;
inline constexpr std::array<CameraLabel, kCameraLabelCount> kAllCameraLabels = {
    CameraLabel::kNull, CameraLabel::kFrontLeft, CameraLabel::kFrontRight,
    CameraLabel::kBack, CameraLabel::kBackLeft,  CameraLabel::kBackRight};
inline constexpr std::string_view kNullLabel = "NULL";

// The candidate views in training-id order FL, FR, B, BL, BR: the camera of
// label k (k >= 1) is kCandidateViews[k - 1] and its training id is k - 1.
inline constexpr std::size_t kCandidateViewCount = 5;
inline constexpr std::array<dataset::Camera, kCandidateViewCount> kCandidateViews = {
    dataset::Camera::kFrontLeft, dataset::Camera::kFrontRight, dataset::Camera::kBack,
    dataset::Camera::kBackLeft, dataset::Camera::kBackRight};
// NULL trains as CAM_BACK (upstream get_cam_id).
inline constexpr int kNullTrainingId = 2;

// The candidate views' label names, index = training id.
std::array<std::string_view, kCandidateViewCount> candidate_view_names();

const char* camera_label_name(CameraLabel l);                           // "NULL", "CAM_FRONT_LEFT", …
std::optional<CameraLabel> camera_label_from_name(std::string_view s);  // "CAM_FRONT" -> nullopt
// Upstream get_cam_id (§2.1): FL 0, FR 1, BACK 2 (NULL too), BL 3, BR 4.
int camera_training_id(CameraLabel l);
std::optional<dataset::Camera> label_camera(CameraLabel l);     // nullopt for NULL
std::optional<CameraLabel> camera_label_of(dataset::Camera c);  // nullopt for CAM_FRONT

}  // namespace dmoe::labels
