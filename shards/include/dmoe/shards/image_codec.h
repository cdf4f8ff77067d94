// The loader's view decode: libjpeg-turbo with DCT-domain scaling
// (dmoe/image/jpeg_codec.h: decoding straight to 1/2, 1/4 or 1/8 size is
// several times cheaper than a full decode) + OpenCV resize, and the DriveMoE
// image augmentation (drivemoe-implementation.md §4:
// random-resized-crop scale [0.8, 1], ratio [0.9, 1.1]; brightness ±0.1,
// contrast [0.9, 1.1], saturation [0.9, 1.1], hue ±0.05, in that order).
#pragma once

#include <cstdint>
#include <string_view>

#include <opencv2/core.hpp>

#include "dmoe/core/random.h"
#include "dmoe/image/jpeg_codec.h"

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
class ViewDecoder {
 public:
  // Decode (RGB, fast IDCT, DCT-scaled to at least width x height) + optional
  // crop + resize to width x height + optional colour augmentation, into
  // `out` (width*height*3 bytes, RGB, row-major HWC).
  // Resize: INTER_LINEAR for the factor < 2 left after DCT scaling, else INTER_AREA.
  // Error(kDataErr, source, "jpeg", ...) for bad data.
  void decode_to(std::string_view jpeg, std::string_view source, int width, int height,
                 const AugmentParams* aug, std::uint8_t* out);
  image::JpegCodec& codec() noexcept { return codec_; }

 private:
  image::JpegCodec codec_;
  cv::Mat scratch_;
};

// Applies brightness, contrast, saturation and hue (in that order) to an RGB image in place.
void apply_color_jitter(cv::Mat& rgb, const AugmentParams& a);

}  // namespace dmoe::shards
