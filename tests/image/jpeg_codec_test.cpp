// TurboJPEG encode/decode: cv::imencode's bytes with the accurate DCT, the
// scaled decode, pixel order, errors naming the source.
#include "dmoe/image/jpeg_codec.h"

#include <gtest/gtest.h>

#include "dmoe/core/error.h"
#include "dmoe/core/sha256.h"
#include "image_pattern.h"

namespace dmoe::image {
namespace {

TEST(JpegCodec, AccurateDctGivesOpenCvsBytes) {
  JpegCodec c;
  const std::string jpg = c.encode(test::image_pattern(), {PixelOrder::kBgr, 85, false});
  // cv::imencode(".jpg", pattern, {IMWRITE_JPEG_QUALITY, 85}) with OpenCV 4.6 (Debian 12).
  EXPECT_EQ(jpg.size(), 3367u);
  EXPECT_EQ(sha256_hex(jpg), "9c7c6243d005f71a1836193e716e10d5a51cc50fdc8620bddd1e4392a3bb296f");
  // TurboJPEG's default (the fast DCT below quality 96) is another encoding of the same image.
  const std::string fast = c.encode(test::image_pattern(), {PixelOrder::kBgr, 85, true});
  EXPECT_NE(fast, jpg);
  EXPECT_EQ(c.encode(test::image_pattern(), {PixelOrder::kBgr, 100, true}),
            c.encode(test::image_pattern(), {PixelOrder::kBgr, 100, false}));
}

TEST(JpegCodec, DecodeRoundTripAndPixelOrder) {
  JpegCodec c;
  const cv::Mat img = test::image_pattern(), smooth = test::smooth_image_pattern();
  const cv::Mat bgr = c.decode(c.encode(smooth, {PixelOrder::kBgr, 95, false}), "x");
  ASSERT_EQ(bgr.size(), img.size());
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_LT(cv::norm(bgr, smooth, cv::NORM_L1) / (smooth.total() * 3.0), 2.0);
  const std::string jpg = c.encode(img, {PixelOrder::kBgr, 95, false});
  const cv::Mat bgr2 = c.decode(jpg, "x"), rgb = c.decode(jpg, "x", {PixelOrder::kRgb});
  for (int y = 0; y < img.rows; y += 7)
    for (int x = 0; x < img.cols; x += 5) {
      EXPECT_EQ(rgb.at<cv::Vec3b>(y, x)[0], bgr2.at<cv::Vec3b>(y, x)[2]);
      EXPECT_EQ(rgb.at<cv::Vec3b>(y, x)[2], bgr2.at<cv::Vec3b>(y, x)[0]);
    }
  // A view into a larger image (not continuous) encodes like its copy.
  cv::Mat wide(img.rows, img.cols + 3, CV_8UC3, cv::Scalar(1, 2, 3));
  img.copyTo(wide(cv::Rect(2, 0, img.cols, img.rows)));
  EXPECT_EQ(c.encode(wide(cv::Rect(2, 0, img.cols, img.rows)), {}), c.encode(img, {}));
}

TEST(JpegCodec, ScalingFactorChoiceAndBadJpeg) {
  JpegCodec c;
  cv::Mat big(900, 1600, CV_8UC3, cv::Scalar(40, 90, 200));
  const std::string jpg = c.encode(big, {PixelOrder::kBgr, 50, false});
  int w = 0, h = 0;
  c.dimensions(jpg, "x", w, h);
  EXPECT_EQ(w, 1600);
  EXPECT_EQ(h, 900);
  EXPECT_EQ(c.decode(jpg, "x", {PixelOrder::kRgb, 224, 224, true}).size(), cv::Size(400, 225));
  EXPECT_EQ(c.decode(jpg, "x", {PixelOrder::kRgb, 0, 0, true}).size(), cv::Size(1600, 900));
  EXPECT_EQ(c.decode(jpg, "x", {PixelOrder::kRgb, 800, 450, true}).size(), cv::Size(800, 450));
  EXPECT_EQ(c.decode(jpg, "x", {PixelOrder::kRgb, 801, 100, true}).size(), cv::Size(1000, 563));  // 5/8
  try {
    (void)c.decode("not a jpeg", "shard.tar: k.rgb_front.jpg");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_EQ(e.file(), "shard.tar: k.rgb_front.jpg");
    EXPECT_EQ(e.field(), "jpeg");
  }
  EXPECT_THROW((void)c.encode(cv::Mat(4, 4, CV_8UC1), {}), Error);
}

}  // namespace
}  // namespace dmoe::image
