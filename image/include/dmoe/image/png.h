// PNG encode and decode with libpng, on OpenCV matrices.
#pragma once

#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace dmoe::image {

// Encodes an 8-bit image (CV_8UC1 gray, CV_8UC3 BGR, CV_8UC4 BGRA) with
// cv::imencode's default settings (SUB filter, zlib level 1, Z_RLE), so the
// bytes are those OpenCV writes with the same libpng and zlib.
// Error(kSoftware, "", "png", ...) for another type or a libpng failure.
std::string encode_png(const cv::Mat& img);

// Decodes to CV_8UC3 BGR as cv::imread(IMREAD_COLOR) does: 16-bit reduced
// to 8, palette and gray expanded, alpha dropped, gamma ignored.
// Error(kDataErr, source, "png", ...) for bad data.
cv::Mat decode_png(std::string_view png, std::string_view source);

}  // namespace dmoe::image
