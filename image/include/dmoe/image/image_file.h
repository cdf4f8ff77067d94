// Image files by content and by name: the replacement of cv::imread/imwrite.
#pragma once

#include <filesystem>
#include <string_view>

#include <opencv2/core.hpp>

namespace dmoe::image {

// True when `bytes` start with the JPEG (FF D8 FF) or PNG signature.
bool is_jpeg(std::string_view bytes) noexcept;
bool is_png(std::string_view bytes) noexcept;

// A JPEG or PNG (told by its signature, not its name) decoded to CV_8UC3 BGR,
// with the accurate IDCT (cv::imread's pixels). Error(kNoInput) when the file
// is missing or unreadable, Error(kDataErr, path, "image", ...) when it is
// neither format or is damaged.
cv::Mat read_image(const std::filesystem::path& path);

// Writes `img` (see encode_png / JpegCodec::encode, BGR) atomically as PNG
// (.png) or JPEG (.jpg/.jpeg, `jpeg_quality`, accurate DCT), by the
// extension; Error(kUsage, path, "image", ...) for another extension.
void write_image(const std::filesystem::path& path, const cv::Mat& img, int jpeg_quality = 95);

}  // namespace dmoe::image
