#include "dmoe/shards/image_codec.h"

#include <turbojpeg.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "dmoe/core/error.h"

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

JpegCodec::JpegCodec() {
  dec_ = tjInitDecompress();
  enc_ = tjInitCompress();
  if (!dec_ || !enc_)
    throw Error(ExitCode::kSoftware, "", "turbojpeg", "cannot create a libjpeg-turbo handle");
}

JpegCodec::~JpegCodec() {
  if (dec_) tjDestroy(static_cast<tjhandle>(dec_));
  if (enc_) tjDestroy(static_cast<tjhandle>(enc_));
}

void JpegCodec::dimensions(std::string_view jpeg, std::string_view source, int& width, int& height) {
  int subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(static_cast<tjhandle>(dec_), reinterpret_cast<const unsigned char*>(jpeg.data()),
                          static_cast<unsigned long>(jpeg.size()), &width, &height, &subsamp,
                          &colorspace) != 0)
    throw_data_error(std::string(source), "jpeg",
                     std::string("not a readable JPEG: ") + tjGetErrorStr2(static_cast<tjhandle>(dec_)));
  if (width <= 0 || height <= 0 || width > 1 << 15 || height > 1 << 15)
    throw_data_error(std::string(source), "jpeg", "implausible JPEG size");
}

cv::Mat JpegCodec::decode_rgb(std::string_view jpeg, std::string_view source, int min_width, int min_height) {
  cv::Mat out;
  decode_rgb_into(jpeg, source, min_width, min_height, out);
  return out;
}

void JpegCodec::decode_rgb_into(std::string_view jpeg, std::string_view source, int min_width, int min_height,
                                cv::Mat& out) {
  int w = 0, h = 0;
  dimensions(jpeg, source, w, h);
  int sw = w, sh = h;
  if (min_width > 0 || min_height > 0) {
    // The smallest scaled size still >= the target (scan every factor <= 1).
    int n = 0;
    const tjscalingfactor* f = tjGetScalingFactors(&n);
    for (int i = 0; i < n; ++i) {
      if (f[i].num > f[i].denom) continue;
      const int cw = TJSCALED(w, f[i]), ch = TJSCALED(h, f[i]);
      if (cw >= min_width && ch >= min_height && static_cast<long>(cw) * ch < static_cast<long>(sw) * sh) {
        sw = cw;
        sh = ch;
      }
    }
  }
  out.create(sh, sw, CV_8UC3);  // reuses the buffer when the size is unchanged
  if (tjDecompress2(static_cast<tjhandle>(dec_), reinterpret_cast<const unsigned char*>(jpeg.data()),
                    static_cast<unsigned long>(jpeg.size()), out.data, sw, static_cast<int>(out.step), sh,
                    TJPF_RGB, TJFLAG_FASTDCT) != 0) {
    // Warnings (e.g. extraneous bytes) still produce an image; only errors fail.
    if (tjGetErrorCode(static_cast<tjhandle>(dec_)) == TJERR_FATAL)
      throw_data_error(std::string(source), "jpeg",
                       std::string("JPEG decode failed: ") + tjGetErrorStr2(static_cast<tjhandle>(dec_)));
  }
}

std::string JpegCodec::encode_rgb(const cv::Mat& rgb, int quality) {
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  if (tjCompress2(static_cast<tjhandle>(enc_), rgb.data, rgb.cols, static_cast<int>(rgb.step), rgb.rows,
                  TJPF_RGB, &buf, &size, TJSAMP_420, std::clamp(quality, 1, 100), 0) != 0) {
    if (buf) tjFree(buf);
    throw Error(ExitCode::kSoftware, "", "jpeg",
                std::string("JPEG encode failed: ") + tjGetErrorStr2(static_cast<tjhandle>(enc_)));
  }
  std::string out(reinterpret_cast<const char*>(buf), size);
  tjFree(buf);
  return out;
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

void JpegCodec::decode_to(std::string_view jpeg, std::string_view source, int width, int height,
                          const AugmentParams* aug, std::uint8_t* out) {
  // The crop keeps at least sqrt(0.8 * 0.9) of each side, so decoding at the
  // target size (not the cropped one) is enough resolution.
  decode_rgb_into(jpeg, source, width, height, scratch_);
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
