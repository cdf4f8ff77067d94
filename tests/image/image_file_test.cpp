// read_image / write_image: format by signature on read, by extension on write.
#include "dmoe/image/image_file.h"

#include <gtest/gtest.h>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "image_pattern.h"
#include "test_support.h"

namespace dmoe::image {
namespace {

TEST(ImageFile, WriteThenReadBothFormats) {
  test::TempDir tmp;
  const cv::Mat img = test::image_pattern(), smooth = test::smooth_image_pattern();
  write_image(tmp / "a.png", img);
  write_image(tmp / "a.jpg", smooth, 95);
  EXPECT_TRUE(is_png(read_file(tmp / "a.png")));
  EXPECT_TRUE(is_jpeg(read_file(tmp / "a.jpg")));
  EXPECT_EQ(cv::norm(read_image(tmp / "a.png"), img, cv::NORM_INF), 0);
  const cv::Mat jpg = read_image(tmp / "a.jpg");
  ASSERT_EQ(jpg.size(), smooth.size());
  EXPECT_LT(cv::norm(jpg, smooth, cv::NORM_L1) / (smooth.total() * 3.0), 2.0);
  // By content, not by name.
  std::filesystem::copy_file(tmp / "a.png", tmp / "png.jpg");
  EXPECT_EQ(cv::norm(read_image(tmp / "png.jpg"), img, cv::NORM_INF), 0);
}

TEST(ImageFile, Errors) {
  test::TempDir tmp;
  try {
    (void)read_image(tmp / "missing.jpg");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
  }
  write_file_atomic(tmp / "x.jpg", "BM not an image");
  try {
    (void)read_image(tmp / "x.jpg");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_EQ(e.field(), "image");
  }
  try {
    write_image(tmp / "a.bmp", test::image_pattern());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
  }
  EXPECT_FALSE(std::filesystem::exists(tmp / "a.bmp"));
}

}  // namespace
}  // namespace dmoe::image
