#include "dmoe/shards/image_codec.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace dmoe::shards {

AugmentParams draw_augment(SplitMix64& rng) {
  AugmentParams a;
  // Random-resized-crop (torchvision/TF convention): area fraction s, aspect
  // ratio r (log-uniform); 10 tries, then the whole image.
  bool ok = false;
  for (int i = 0; i < 10 && !ok; ++i) {
    const double s = rng.uniform(0.8, 1.0);
    const double r = std::exp(rng.uniform(std::log(0.9), std::log(1.1)));
    const double w = std::sqrt(s * r), h = std::sqrt(s / r);
    if (w <= 1.0 && h <= 1.0) {
      a.w = w;
      a.h = h;
      a.x0 = rng.uniform() * (1.0 - w);
      a.y0 = rng.uniform() * (1.0 - h);
      ok = true;
    }
  }
  a.brightness = rng.uniform(-0.1, 0.1);
  a.contrast = rng.uniform(0.9, 1.1);
  a.saturation = rng.uniform(0.9, 1.1);
  a.hue = rng.uniform(-0.05, 0.05);
  a.color = true;
  return a;
}

void apply_color_jitter(cv::Mat& rgb, const AugmentParams& a) {
  cv::Mat f;
  rgb.convertTo(f, CV_32FC3, 1.0 / 255.0);
  // brightness: add delta (TF adjust_brightness)
  f += cv::Scalar::all(a.brightness);
  // contrast: per-channel mean (TF adjust_contrast)
  const cv::Scalar mean = cv::mean(f);
  f = (f - mean) * a.contrast + mean;
  cv::min(cv::max(f, 0.0), 1.0, f);
  // saturation and hue in HSV (OpenCV float HSV: H in [0, 360), S and V in [0, 1])
  cv::Mat hsv;
  cv::cvtColor(f, hsv, cv::COLOR_RGB2HSV);
  const float dh = static_cast<float>(a.hue * 360.0);
  const float sf = static_cast<float>(a.saturation);
  for (int y = 0; y < hsv.rows; ++y) {
    auto* p = hsv.ptr<cv::Vec3f>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      float hh = p[x][0] + dh;
      if (hh < 0) hh += 360.0f;
      if (hh >= 360.0f) hh -= 360.0f;
      p[x][0] = hh;
      p[x][1] = std::min(1.0f, p[x][1] * sf);
    }
  }
  cv::cvtColor(hsv, f, cv::COLOR_HSV2RGB);
  f.convertTo(rgb, CV_8UC3, 255.0);  // saturating
}

void ViewDecoder::decode_to(std::string_view jpeg, std::string_view source, int width, int height,
                            const AugmentParams* aug, std::uint8_t* out) {
  // The crop keeps at least sqrt(0.8 * 0.9) of each side, so decoding at the
  // target size (not the cropped one) is enough resolution.
  codec_.decode_into(jpeg, source, {image::PixelOrder::kRgb, width, height, true}, scratch_);
  const cv::Mat& img = scratch_;
  cv::Mat dst(height, width, CV_8UC3, out);
  cv::Mat src = img;
  if (aug) {
    const int x0 = std::clamp(static_cast<int>(std::lround(aug->x0 * img.cols)), 0, img.cols - 1);
    const int y0 = std::clamp(static_cast<int>(std::lround(aug->y0 * img.rows)), 0, img.rows - 1);
    const int cw = std::clamp(static_cast<int>(std::lround(aug->w * img.cols)), 1, img.cols - x0);
    const int ch = std::clamp(static_cast<int>(std::lround(aug->h * img.rows)), 1, img.rows - y0);
    src = img(cv::Rect(x0, y0, cw, ch));
  }
  if (src.cols == width && src.rows == height) {
    src.copyTo(dst);
  } else {
    // After the DCT-domain downscale what is left is a factor < 2 in the
    // limiting dimension: bilinear is enough there (and ~4x cheaper than
    // INTER_AREA); larger factors (no DCT scaling possible) use INTER_AREA.
    const bool small = src.cols < 2 * width && src.rows < 2 * height;
    cv::resize(src, dst, cv::Size(width, height), 0, 0, small ? cv::INTER_LINEAR : cv::INTER_AREA);
  }
  if (aug && aug->color) apply_color_jitter(dst, *aug);
}

}  // namespace dmoe::shards
