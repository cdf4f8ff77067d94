// SceneRenderer: draws one Bench2Drive camera view of a synthetic scene with
// OpenCV matrices and a small software rasteriser.
//
// Geometry is exactly the reader's (dataset/geometry.h): world -> camera UE axes
// with the sensor's world2sensor, then the standard (y, -z, x) permutation and
// the intrinsic K (bench2drive-format.md §2.1), so a label computed with
// project_world_point() lands on the pixels drawn here.
//
// Pipeline per view (all in the camera's standard frame x right, y down, z fwd):
//   1. background: sky gradient above the horizon, a far ground plane below;
//   2. ground polygons (lowest first, see below), lane markings, contact shadows
//      (painter's order: all lie on the ground);
//   3. distance fog / haze over every ground pixel (exact per-pixel ground depth);
//   4. actors, traffic lights and stop signs as shaded planar faces with a
//      per-pixel z-buffer (inverse depth), fogged per face.
// Every polygon is clipped in camera space against the near plane and the four
// side planes of the frustum BEFORE projection, so nothing behind the camera
// can wrap around.
//
// Conventions for the scene description (scene.h):
//   - ground patches are drawn lowest `height` first, then grass < sidewalk <
//     road < parking < junction, then in vector order (later on top);
//   - LaneMarking.width is the width of one line; kDoubleYellow draws two such
//     lines 0.12 m apart, kBrokenWhite 3 m dashes with 6 m gaps;
//   - TrafficLightHead.position is the head centre; its lamps (red top, yellow,
//     green bottom) are on the face pointing along yaw_deg (towards the traffic
//     it controls); a pole runs down to the ground patch under it;
//   - StopSignPost.position is the foot of the post; the red octagon (centre
//     2.2 m up) faces along yaw_deg;
//   - ActorBox models (wheels, cabins, light bars) stay inside the box, except
//     2 cm lamp plates and bands; every actor casts a contact shadow;
//   - the ground plane used for the horizon and the fog is at the camera height
//     minus its mount height (sensor2ego z, 1.6 m in the rig; the ego origin is
//     at ground level, bench2drive-format.md §2.1).
//
// Thread-safety: render() and encode_jpeg() are const and keep no shared
// mutable state (per-thread scratch buffers only); one renderer may draw the
// six cameras of a frame in parallel.
// Determinism: the same inputs give byte-identical images (no randomness, no
// time, fixed iteration order).
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/synth/scene.h"

namespace dmoe::synth {

struct RenderOptions {
  int width = 400;
  int height = 225;
  int jpeg_quality = 20;  // as Bench2Drive (bench2drive-format.md §1.3: IMWRITE_JPEG_QUALITY = 20)
  // Actors, lights, signs and markings farther than this from the camera are
  // not drawn (fog/haze makes the cut-off hard to see). Ground polygons are
  // only frustum-culled.
  double max_distance = 150.0;
  double near_plane = 0.05;  // metres, camera-space clip plane
};

class SceneRenderer {
 public:
  // Precomputes the static scene: ground draw order and bounds, dashed marking
  // quads, stop-sign faces. Throws dmoe::Error (kConfig) on bad options.
  SceneRenderer(const StaticScene& world, RenderOptions opt);
  ~SceneRenderer();
  SceneRenderer(SceneRenderer&&) noexcept;
  SceneRenderer& operator=(SceneRenderer&&) noexcept;
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Renders one camera (a dataset::Sensor with world2sensor and intrinsic; its
  // image size must equal the options' size) to an 8-bit BGR image (CV_8UC3).
  // Throws dmoe::Error (kDataErr, field "image_width"/"image_height") on a size mismatch.
  cv::Mat render(const DynamicScene& frame, const dataset::Sensor& camera) const;
  // The same into `out`, reusing its buffer when it is already H x W CV_8UC3
  // (saves the allocation and page faults of a fresh image, ~5 MB at 1600x900).
  // `out` must not share its buffer with another image being rendered.
  void render(const DynamicScene& frame, const dataset::Sensor& camera, cv::Mat& out) const;

  // JPEG bytes at opt.jpeg_quality, 4:2:0 like OpenCV's default (TurboJPEG,
  // dmoe/image/jpeg_codec.h, with its default DCT). Expects CV_8UC3 BGR.
  std::string encode_jpeg(const cv::Mat& bgr) const;

  const RenderOptions& options() const noexcept { return opt_; }

 private:
  struct Impl;  // prepared static scene (synth/src/scene_renderer.cpp), immutable after construction
  RenderOptions opt_;
  std::unique_ptr<const Impl> impl_;
};

}  // namespace dmoe::synth
