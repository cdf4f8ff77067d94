// JPEG decode for the loader and the optional re-encode of the builder:
// libjpeg-turbo with DCT-domain scaling (decoding straight to 1/2, 1/4 or 1/8
// size is several times cheaper than a full decode) + OpenCV INTER_AREA
// resize, and the DriveMoE image augmentation (drivemoe-implementation.md §4:
// random-resized-crop scale [0.8, 1], ratio [0.9, 1.1]; brightness ±0.1,
// contrast [0.9, 1.1], saturation [0.9, 1.1], hue ±0.05, in that order).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "dmoe/core/random.h"

namespace dmoe::shards {

struct AugmentParams {
  // Crop rectangle in [0, 1] image coordinates (of the 224x224-resized image).
  double x0 = 0, y0 = 0, w = 1, h = 1;
  double brightness = 0;  // added, in [0, 1] units
  double contrast = 1, saturation = 1;
  double hue = 0;  // fraction of a full turn
  bool color = false;
};
// Draws one set of DriveMoE augmentation parameters.
AugmentParams draw_augment(SplitMix64& rng);

// Not thread-safe (one libjpeg-turbo handle); use one per thread.
class JpegCodec {
 public:
  JpegCodec();
  ~JpegCodec();
  JpegCodec(const JpegCodec&) = delete;
  JpegCodec& operator=(const JpegCodec&) = delete;

  // Image size from the header. Error(kDataErr, source, "jpeg", ...) for bad data.
  void dimensions(std::string_view jpeg, std::string_view source, int& width, int& height);
  // Decodes to RGB (CV_8UC3), at the smallest libjpeg-turbo scaling factor
  // whose output is at least min_width x min_height (both 0 = full size).
  cv::Mat decode_rgb(std::string_view jpeg, std::string_view source, int min_width = 0, int min_height = 0);
  // Same, into `out` (its buffer reused when the size matches).
  void decode_rgb_into(std::string_view jpeg, std::string_view source, int min_width, int min_height,
                       cv::Mat& out);
  // Encodes RGB (CV_8UC3) at `quality` with 4:2:0 subsampling.
  std::string encode_rgb(const cv::Mat& rgb, int quality);

  // Decode + optional crop + resize to width x height + optional colour
  // augmentation, into `out` (width*height*3 bytes, RGB, row-major HWC).
  // Resize: INTER_LINEAR for the factor < 2 left after DCT scaling, else INTER_AREA.
  void decode_to(std::string_view jpeg, std::string_view source, int width, int height,
                 const AugmentParams* aug, std::uint8_t* out);

 private:
  void* dec_ = nullptr;
  void* enc_ = nullptr;
  cv::Mat scratch_;
};

// Applies brightness, contrast, saturation and hue (in that order) to an RGB image in place.
void apply_color_jitter(cv::Mat& rgb, const AugmentParams& a);

}  // namespace dmoe::shards
