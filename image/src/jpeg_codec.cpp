#include "dmoe/image/jpeg_codec.h"

#include <turbojpeg.h>

#include <algorithm>

#include "dmoe/core/error.h"

namespace dmoe::image {

namespace {

tjhandle handle(void*& h, bool compress) {
  if (!h) h = compress ? tjInitCompress() : tjInitDecompress();
  if (!h) throw Error(ExitCode::kSoftware, "", "turbojpeg", "cannot create a libjpeg-turbo handle");
  return static_cast<tjhandle>(h);
}

int pixel_format(PixelOrder order) { return order == PixelOrder::kBgr ? TJPF_BGR : TJPF_RGB; }

}  // namespace

JpegCodec::~JpegCodec() {
  if (dec_) tjDestroy(static_cast<tjhandle>(dec_));
  if (enc_) tjDestroy(static_cast<tjhandle>(enc_));
}

void JpegCodec::dimensions(std::string_view jpeg, std::string_view source, int& width, int& height) {
  const tjhandle h = handle(dec_, false);
  int subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(h, reinterpret_cast<const unsigned char*>(jpeg.data()),
                          static_cast<unsigned long>(jpeg.size()), &width, &height, &subsamp,
                          &colorspace) != 0)
    throw_data_error(std::string(source), "jpeg", std::string("not a readable JPEG: ") + tjGetErrorStr2(h));
  if (width <= 0 || height <= 0 || width > 1 << 15 || height > 1 << 15)
    throw_data_error(std::string(source), "jpeg", "implausible JPEG size");
}

cv::Mat JpegCodec::decode(std::string_view jpeg, std::string_view source, const JpegDecode& how) {
  cv::Mat out;
  decode_into(jpeg, source, how, out);
  return out;
}

void JpegCodec::decode_into(std::string_view jpeg, std::string_view source, const JpegDecode& how,
                            cv::Mat& out) {
  int w = 0, h = 0;
  dimensions(jpeg, source, w, h);
  int sw = w, sh = h;
  if (how.min_width > 0 || how.min_height > 0) {
    // The smallest scaled size still >= the target (scan every factor <= 1).
    int n = 0;
    const tjscalingfactor* f = tjGetScalingFactors(&n);
    for (int i = 0; i < n; ++i) {
      if (f[i].num > f[i].denom) continue;
      const int cw = TJSCALED(w, f[i]), ch = TJSCALED(h, f[i]);
      if (cw >= how.min_width && ch >= how.min_height &&
          static_cast<long>(cw) * ch < static_cast<long>(sw) * sh) {
        sw = cw;
        sh = ch;
      }
    }
  }
  out.create(sh, sw, CV_8UC3);  // reuses the buffer when the size is unchanged
  const tjhandle d = static_cast<tjhandle>(dec_);
  if (tjDecompress2(d, reinterpret_cast<const unsigned char*>(jpeg.data()),
                    static_cast<unsigned long>(jpeg.size()), out.data, sw, static_cast<int>(out.step), sh,
                    pixel_format(how.order), how.fast_dct ? TJFLAG_FASTDCT : 0) != 0) {
    // Warnings (e.g. extraneous bytes) still produce an image; only errors fail.
    if (tjGetErrorCode(d) == TJERR_FATAL)
      throw_data_error(std::string(source), "jpeg", std::string("JPEG decode failed: ") + tjGetErrorStr2(d));
  }
}

std::string JpegCodec::encode(const cv::Mat& img, const JpegEncode& how) {
  if (img.empty() || img.type() != CV_8UC3)
    throw Error(ExitCode::kSoftware, "", "jpeg", "JPEG encoding expects a non-empty 8-bit 3-channel image");
  const tjhandle h = handle(enc_, true);
  const cv::Mat src = img.isContinuous() ? img : img.clone();
  const unsigned long cap = tjBufSize(src.cols, src.rows, TJSAMP_420);
  if (scratch_.size() < cap) scratch_.resize(cap);
  unsigned char* buf = scratch_.data();
  unsigned long size = cap;
  // TurboJPEG picks the fast DCT below quality 96 unless told otherwise;
  // cv::imencode (libjpeg's defaults) uses the accurate one.
  const int flags = TJFLAG_NOREALLOC | (how.fast_dct ? 0 : TJFLAG_ACCURATEDCT);
  if (tjCompress2(h, src.data, src.cols, static_cast<int>(src.step), src.rows, pixel_format(how.order), &buf,
                  &size, TJSAMP_420, std::clamp(how.quality, 1, 100), flags) != 0)
    throw Error(ExitCode::kSoftware, "", "jpeg", std::string("JPEG encode failed: ") + tjGetErrorStr2(h));
  return std::string(reinterpret_cast<const char*>(buf), size);
}

}  // namespace dmoe::image
