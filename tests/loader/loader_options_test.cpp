#include <gtest/gtest.h>

#include "dmoe/loader/loader.h"
#include "options_support.h"

namespace dmoe::shards {
namespace {

TEST(LoaderOptionsValidate, RefusesABadBatchSizeNamingIt) {
  LoaderOptions o;
  EXPECT_NO_THROW(o.validate());
  o.batch_size = 0;
  test::expect_usage_error([&] { o.validate(); }, "batch_size");
  test::expect_usage_error([&] { Loader l(o); }, "batch_size");
}

}  // namespace
}  // namespace dmoe::shards
