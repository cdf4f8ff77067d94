#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "dmoe/shards/cli.h"
#include "dmoe/shards/dataset_builder.h"
#include "dmoe/shards/sample_stream.h"
#include "options_support.h"

namespace dmoe::shards {
namespace {

BuildConfig good_build() {
  BuildConfig c;
  c.data_root = "data";
  c.labels = "labels";
  c.out = "out";
  return c;
}

template <class Edit>
void expect_build_refused(Edit edit, const std::string& option) {
  test::expect_refused(good_build(), edit, option);
}

TEST(BuildConfigValidate, AcceptsTheDefaults) { EXPECT_NO_THROW(good_build().validate()); }

TEST(BuildConfigValidate, RefusesBadValuesNamingThem) {
  expect_build_refused([](BuildConfig& c) { c.labels.clear(); }, "--labels");
  expect_build_refused([](BuildConfig& c) { c.horizon = 15; }, "--horizon");
  expect_build_refused([](BuildConfig& c) { c.shard_size_mb = 0; }, "--shard-size");
  expect_build_refused([](BuildConfig& c) { c.shard_size_mb = std::nan(""); }, "--shard-size");
  expect_build_refused([](BuildConfig& c) { c.shard_size_mb = 1e300; }, "--shard-size");
  expect_build_refused([](BuildConfig& c) { c.part_index = 2, c.num_parts = 2; }, "--shard-index");
  expect_build_refused([](BuildConfig& c) { c.num_parts = 0; }, "--num-shards");
  expect_build_refused([](BuildConfig& c) { c.resize_width = 400; }, "--resize");
  expect_build_refused([](BuildConfig& c) { c.jpeg_quality = 0; }, "--jpeg-quality");
  expect_build_refused([](BuildConfig& c) { c.box_radius = std::numeric_limits<double>::infinity(); },
                       "--box-radius");
  expect_build_refused([](BuildConfig& c) { c.max_boxes = -1; }, "--max-boxes");
  expect_build_refused([](BuildConfig& c) { c.threads = -1; }, "--workers");
}

TEST(BuildConfigValidate, BuildDatasetCallsIt) {
  BuildConfig c = good_build();
  c.horizon = 5;
  test::expect_usage_error([&] { (void)build_dataset(c); }, "--horizon");
}

TEST(StreamOptionsValidate, RefusesBadValuesNamingThem) {
  StreamOptions o;
  EXPECT_NO_THROW(o.validate());
  o.rank = 1;
  test::expect_usage_error([&] { o.validate(); }, "rank");
  o = {};
  o.workers = 0;
  test::expect_usage_error([&] { SampleStream s(o); }, "workers");
  o = {};
  o.height = 0;
  test::expect_usage_error([&] { o.validate(); }, "height");
  o.images = ImageOutput::kNone;  // no decode: the image size does not matter
  EXPECT_NO_THROW(o.validate());
  o.queue_capacity = 0;
  test::expect_usage_error([&] { o.validate(); }, "queue_capacity");
}

TEST(ShardsCli, DefaultsAreBuildConfigs) {
  const BuildConfig c;
  const auto d = [](const char* opt) { return test::cli_default(register_cli, {"dataset", "build"}, opt); };
  EXPECT_EQ(std::stoi(d("--horizon")), c.horizon);
  EXPECT_EQ(std::stod(d("--shard-size")), c.shard_size_mb);
  EXPECT_EQ(std::stoull(d("--seed")), c.seed);
  EXPECT_EQ(std::stoi(d("--jpeg-quality")), c.jpeg_quality);
  EXPECT_EQ(std::stod(d("--box-radius")), c.box_radius);
  EXPECT_EQ(std::stoi(d("--max-boxes")), c.max_boxes);
}

}  // namespace
}  // namespace dmoe::shards
