#include "camera_renderer.h"

#include <chrono>
#include <opencv2/core.hpp>

#include "dmoe/synth/scene_renderer.h"

namespace dmoe::synth {
namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

struct CameraRenderer::Impl {
  SceneRenderer renderer;
  Impl(const StaticScene& s, RenderOptions o) : renderer(s, o) {}
};

CameraRenderer::CameraRenderer(const StaticScene& scene, int width, int height, int jpeg_quality) {
  RenderOptions o;
  o.width = width;
  o.height = height;
  o.jpeg_quality = jpeg_quality;
  impl_ = std::make_unique<Impl>(scene, o);
}

std::string CameraRenderer::render_jpeg(const DynamicScene& scene, const dataset::Sensor& camera,
                                        double& render_s, double& encode_s) const {
  auto t0 = std::chrono::steady_clock::now();
  thread_local cv::Mat img;  // reused between frames (no allocation / page faults per image)
  impl_->renderer.render(scene, camera, img);
  render_s += since(t0);
  t0 = std::chrono::steady_clock::now();
  std::string jpg = impl_->renderer.encode_jpeg(img);
  encode_s += since(t0);
  return jpg;
}

CameraRenderer::~CameraRenderer() = default;

}  // namespace dmoe::synth
