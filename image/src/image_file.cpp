#include "dmoe/image/image_file.h"

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/image/jpeg_codec.h"
#include "dmoe/image/png.h"

namespace dmoe::image {

bool is_jpeg(std::string_view b) noexcept {
  return b.size() >= 3 && b[0] == '\xFF' && b[1] == '\xD8' && b[2] == '\xFF';
}

bool is_png(std::string_view b) noexcept { return b.size() >= 8 && b.substr(0, 8) == "\x89PNG\r\n\x1a\n"; }

cv::Mat read_image(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);
  if (is_jpeg(bytes)) {
    JpegCodec codec;
    return codec.decode(bytes, path.string());
  }
  if (is_png(bytes)) return decode_png(bytes, path.string());
  throw_data_error(path.string(), "image", "neither a JPEG nor a PNG");
}

void write_image(const std::filesystem::path& path, const cv::Mat& img, int jpeg_quality) {
  const std::string ext = path.extension().string();
  if (ext == ".png") return write_file_atomic(path, encode_png(img));
  if (ext == ".jpg" || ext == ".jpeg") {
    JpegCodec codec;
    return write_file_atomic(path, codec.encode(img, {PixelOrder::kBgr, jpeg_quality, false}));
  }
  throw Error(ExitCode::kUsage, path.string(), "image", "expected a .png, .jpg or .jpeg name");
}

}  // namespace dmoe::image
