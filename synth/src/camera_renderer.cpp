#include "camera_renderer.h"

#include <chrono>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "dmoe/core/error.h"

#if __has_include("dmoe/synth/scene_renderer.h")
#include "dmoe/synth/scene_renderer.h"
#define DMOE_SYNTH_HAVE_RENDERER 1
#else
#define DMOE_SYNTH_HAVE_RENDERER 0
#endif

namespace dmoe::synth {
namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

#if DMOE_SYNTH_HAVE_RENDERER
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

std::string CameraRenderer::render_jpeg(const DynamicScene& scene, const dataset::Sensor& camera, double& render_s,
                                        double& encode_s) const {
  auto t0 = std::chrono::steady_clock::now();
  thread_local cv::Mat img;  // reused between frames (no allocation / page faults per image)
  impl_->renderer.render(scene, camera, img);
  render_s += since(t0);
  t0 = std::chrono::steady_clock::now();
  std::string jpg = impl_->renderer.encode_jpeg(img);
  encode_s += since(t0);
  return jpg;
}

bool CameraRenderer::is_placeholder() { return false; }
#else
struct CameraRenderer::Impl {
  int width, height, quality;
};

CameraRenderer::CameraRenderer(const StaticScene&, int width, int height, int jpeg_quality) {
  impl_ = std::make_unique<Impl>(Impl{width, height, jpeg_quality});
}

std::string CameraRenderer::render_jpeg(const DynamicScene& scene, const dataset::Sensor& camera, double& render_s,
                                        double& encode_s) const {
  auto t0 = std::chrono::steady_clock::now();
  const int h = impl_->height, w = impl_->width;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(200, 170, 120));  // sky (BGR)
  const int tint = static_cast<int>(camera.name.size() * 17 % 60);
  img(cv::Rect(0, h / 2, w, h - h / 2)).setTo(cv::Scalar(70 + tint, 90, 80));
  (void)scene;
  render_s += since(t0);
  t0 = std::chrono::steady_clock::now();
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, impl_->quality});
  encode_s += since(t0);
  return std::string(buf.begin(), buf.end());
}

bool CameraRenderer::is_placeholder() { return true; }
#endif

CameraRenderer::~CameraRenderer() = default;

}  // namespace dmoe::synth
