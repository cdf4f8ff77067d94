// JPEG encode and decode with libjpeg-turbo's TurboJPEG API, on OpenCV
// matrices (8-bit, 3 channels, BGR or RGB). Always 4:2:0 chroma subsampling
// on encode, as cv::imencode and cv2.imwrite (which Bench2Drive uses).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

namespace dmoe::image {

enum class PixelOrder { kBgr, kRgb };

struct JpegEncode {
  PixelOrder order = PixelOrder::kBgr;
  int quality = 95;  // 1..100 (cv::imencode's default: 95)
  // true: TurboJPEG's default, the fast integer DCT below quality 96 (the
  // accurate one from 96 on); false: always the accurate integer DCT, byte for
  // byte what cv::imencode writes.
  bool fast_dct = false;
};

struct JpegDecode {
  PixelOrder order = PixelOrder::kBgr;
  // Decode at the smallest TurboJPEG scaling factor (DCT-domain, several
  // times cheaper than a full decode) whose output is at least
  // min_width x min_height; both 0: full size.
  int min_width = 0, min_height = 0;
  // true: the fast integer IDCT; false: the accurate one (cv::imdecode's pixels).
  bool fast_dct = false;
};

// Not thread-safe (one TurboJPEG handle per direction, created on first use,
// and a reused output buffer): use one per thread.
class JpegCodec {
 public:
  JpegCodec() = default;
  ~JpegCodec();
  JpegCodec(const JpegCodec&) = delete;
  JpegCodec& operator=(const JpegCodec&) = delete;

  // Image size from the header. Error(kDataErr, source, "jpeg", ...) for bad data.
  void dimensions(std::string_view jpeg, std::string_view source, int& width, int& height);
  // Decodes to CV_8UC3. Error(kDataErr, source, "jpeg", ...) for bad data;
  // warnings (e.g. extraneous bytes) still give an image.
  cv::Mat decode(std::string_view jpeg, std::string_view source, const JpegDecode& how = {});
  // Same, into `out` (its buffer reused when the size matches).
  void decode_into(std::string_view jpeg, std::string_view source, const JpegDecode& how, cv::Mat& out);
  // Encodes a CV_8UC3 image. Error(kSoftware, "", "jpeg", ...) when it fails.
  std::string encode(const cv::Mat& img, const JpegEncode& how);

 private:
  void* dec_ = nullptr;
  void* enc_ = nullptr;
  // Worst-case output size, reused: a fresh 4 MB buffer per 1600x900 image
  // costs ~1,000 page faults and a zero fill each time.
  std::vector<unsigned char> scratch_;
};

}  // namespace dmoe::image
