// A deterministic test image (no RNG): smooth gradients and XOR texture.
#pragma once

#include <opencv2/core.hpp>

namespace dmoe::test {

// 97x61 BGR (odd sizes: partial 4:2:0 MCUs).
inline cv::Mat image_pattern() {
  cv::Mat m(61, 97, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>((x * 7 + y * 3) & 255), static_cast<uchar>((x * x + y) & 255),
                    static_cast<uchar>(((x ^ y) * 5) & 255));
  return m;
}

// The same size, smooth gradients only: what JPEG keeps well (a round trip
// is close), unlike the XOR texture whose chroma 4:2:0 throws away.
inline cv::Mat smooth_image_pattern() {
  cv::Mat m(61, 97, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(2 * x), static_cast<uchar>(3 * y), static_cast<uchar>(x + y));
  return m;
}

}  // namespace dmoe::test
