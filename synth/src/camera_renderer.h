// The six-camera renderer behind the clip writer: SceneRenderer (synth/
// scene_renderer.h) with the stage timing the synth summary reports; JPEG
// bytes at the requested quality.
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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dmoe::synth
