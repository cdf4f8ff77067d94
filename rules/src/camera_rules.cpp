// The cameras of a frame as the camera rules see them: the six camera sensors
// (or the nominal rig), the camera facing a point, the side cameras. The
// engine is in camera_rule_engine.cpp, the rules in rule_*.cpp.
#include "dmoe/rules/camera_rules.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "camera_rule_state.h"
#include "dmoe/dataset/camera.h"
#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"

namespace dmoe::rules {
namespace detail {
namespace {

// The six cameras in rig order (dmoe/dataset/camera.h).
std::string_view camera_name(std::size_t i) { return dataset::camera_sensor(dataset::kAllCameras[i]); }

}  // namespace

Cameras::Cameras(const dataset::AnnoFrame& f) {
  for (std::size_t i = 0; i < 6; ++i) {
    const dataset::Sensor* p = f.find_sensor(camera_name(i));
    if (!p || p->kind != dataset::SensorKind::kCamera || !(p->fov > 0)) {
      fallback = true;
      break;
    }
    s[i] = p;
  }
  if (fallback) {
    const dataset::Mat4 ego_to_world =
        f.boxes.empty() ? dataset::Mat4::Identity()
                        : dataset::carla_transform(f.boxes.front().location, f.boxes.front().rotation);
    const auto& mounts = dataset::bench2drive_cameras();
    for (std::size_t i = 0; i < 6; ++i) {
      rig[i] = dataset::make_camera_sensor(mounts[i], ego_to_world);
      s[i] = &rig[i];
    }
  }
}

FacingResult facing_among(const Cameras& cams, const dataset::Vec3& p, const FacingOptions& o) {
  FacingResult best;
  int best_rank = 1 << 20;
  bool have = false;
  for (std::size_t i = 0; i < 6; ++i) {
    const dataset::Sensor& s = *cams.s[i];
    const double b = dataset::bearing_deg(s, p);
    const double half = s.fov / 2.0;
    const double score = o.score == FacingScore::kMargin ? std::fabs(b) - half : std::fabs(b) / half;
    const auto it = std::find(o.tie_order.begin(), o.tie_order.end(), s.name);
    const int rank = static_cast<int>(it - o.tie_order.begin());
    if (!have || score < best.score - o.tie_epsilon ||
        (std::fabs(score - best.score) <= o.tie_epsilon && rank < best_rank)) {
      have = true;
      best.camera = camera_name(i);
      best.bearing = b;
      best.score = score;
      best_rank = rank;
    }
  }
  if (const auto cam = dataset::camera_from_sensor(best.camera)) best.label = labels::camera_label_of(*cam);
  return best;
}

std::optional<CameraLabel> side_among(const Cameras& cams, const SideCameraOptions& o, double ego_yaw,
                                      int side, bool rear) {
  std::optional<CameraLabel> out;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < 6; ++i) {
    const auto label = labels::camera_label_of(dataset::kAllCameras[i]);
    if (!label) continue;
    const double rel = wrap_deg(cams.s[i]->rotation.z() - ego_yaw);
    const double a = std::fabs(rel);
    if ((rel < 0 ? -1 : 1) != side) continue;
    const bool ok = rear ? (a > 90.0 && a < o.rear_max_yaw) : (a > o.front_min_yaw && a < 90.0);
    if (ok && a < best) {
      best = a;
      out = label;
    }
  }
  return out;
}

}  // namespace detail

FacingResult camera_facing(const dataset::AnnoFrame& frame, const dataset::Vec3& world_point,
                           const FacingOptions& options) {
  const detail::Cameras cams(frame);
  return detail::facing_among(cams, world_point, options);
}

std::optional<CameraLabel> side_camera(const dataset::AnnoFrame& frame, int side, bool rear,
                                       const SideCameraOptions& options) {
  if (frame.boxes.empty()) return std::nullopt;
  const detail::Cameras cams(frame);
  return detail::side_among(cams, options, detail::wrap_deg(detail::finite_or(frame.ego().rotation.z(), 0.0)),
                            side, rear);
}

}  // namespace dmoe::rules
