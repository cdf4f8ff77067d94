// The six-camera renderer behind the clip writer: SceneRenderer (synth/
// scene_renderer.h) when it is part of the build, else a flat-colour
// placeholder (sky above, ground below the horizon) so the rest of the
// pipeline runs; both give JPEG bytes at the requested quality.
#pragma once

#include <memory>
#include <string>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/synth/scene.h"

namespace dmoe::synth {

class CameraRenderer {
 public:
  CameraRenderer(const StaticScene& scene, int width, int height, int jpeg_quality);
  ~CameraRenderer();
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;

  // JPEG of one camera; adds the seconds spent rendering / encoding.
  std::string render_jpeg(const DynamicScene& scene, const dataset::Sensor& camera, double& render_s,
                          double& encode_s) const;
  static bool is_placeholder();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dmoe::synth
