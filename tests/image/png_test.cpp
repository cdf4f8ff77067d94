// libpng encode/decode: cv::imencode's bytes, lossless round trips, the
// conversions of cv::imread(IMREAD_COLOR), errors.
#include "dmoe/image/png.h"

#include <gtest/gtest.h>

#include "dmoe/core/error.h"
#include "dmoe/core/sha256.h"
#include "image_pattern.h"

namespace dmoe::image {
namespace {

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(Png, OpenCvsBytes) {
  const std::string png = encode_png(test::image_pattern());
  // cv::imencode(".png", pattern) with OpenCV 4.6, libpng 1.6.39, zlib 1.2.13 (Debian 12).
  EXPECT_EQ(png.size(), 10633u);
  EXPECT_EQ(sha256_hex(png), "46c0a704fc87e6d975786af6c8c1017315accda148586425cfe5e9ee236c3788");
}

TEST(Png, LosslessRoundTrips) {
  const cv::Mat bgr = test::image_pattern();
  EXPECT_TRUE(same(decode_png(encode_png(bgr), "x"), bgr));
  // Gray is expanded to three equal channels, alpha is dropped (IMREAD_COLOR).
  std::vector<cv::Mat> ch;
  cv::split(bgr, ch);
  cv::Mat gray3;
  cv::merge(std::vector<cv::Mat>{ch[1], ch[1], ch[1]}, gray3);
  EXPECT_TRUE(same(decode_png(encode_png(ch[1]), "x"), gray3));
  cv::Mat bgra;
  cv::merge(std::vector<cv::Mat>{ch[0], ch[1], ch[2], ch[0]}, bgra);
  EXPECT_TRUE(same(decode_png(encode_png(bgra), "x"), bgr));
  // A 1600x900 image spans many IDAT chunks.
  cv::Mat big;
  cv::repeat(bgr, 15, 17, big);
  EXPECT_TRUE(same(decode_png(encode_png(big), "x"), big));
}

TEST(Png, Errors) {
  const std::string png = encode_png(test::image_pattern());
  for (const std::string& bad :
       {std::string("GIF89a..."), png.substr(0, png.size() / 2), png.substr(0, 40)}) {
    try {
      (void)decode_png(bad, "a.png");
      ADD_FAILURE();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr);
      EXPECT_EQ(e.file(), "a.png");
      EXPECT_EQ(e.field(), "png");
    }
  }
  EXPECT_THROW((void)encode_png(cv::Mat(4, 4, CV_32FC1)), Error);
  EXPECT_THROW((void)encode_png(cv::Mat()), Error);
}

}  // namespace
}  // namespace dmoe::image
