#include <gtest/gtest.h>

#include <string>

#include "dmoe/annotate/annotate.h"
#include "dmoe/annotate/cli.h"
#include "options_support.h"

namespace dmoe::annotate {
namespace {

AnnotateOptions good() {
  AnnotateOptions o;
  o.data_root = "data";
  o.out = "labels";
  return o;
}

template <class Edit>
void expect_refused(Edit edit, const std::string& option) {
  test::expect_refused(good(), edit, option);
}

TEST(AnnotateOptionsValidate, RefusesBadValuesNamingThem) {
  expect_refused([](AnnotateOptions& a) { a.data_root.clear(); }, "DATA_ROOT");
  expect_refused([](AnnotateOptions& a) { a.out.clear(); }, "--out");
  expect_refused([](AnnotateOptions& a) { a.num_shards = 0; }, "--num-shards");
  expect_refused([](AnnotateOptions& a) { a.num_shards = 2, a.shard_index = 2; }, "--shard-index");
  expect_refused([](AnnotateOptions& a) { a.workers = -1; }, "--workers");
  expect_refused([](AnnotateOptions& a) { a.max_maps = 0; }, "--max-maps");
}

TEST(AnnotateOptionsValidate, RunAnnotateCallsIt) {
  AnnotateOptions o;
  o.data_root = "data";
  test::expect_usage_error([&] { (void)run_annotate(o); }, "--out");
}

TEST(AnnotateCli, DefaultsAreAnnotateOptions) {
  const AnnotateOptions o;
  EXPECT_EQ(std::stoi(test::cli_default(register_cli, {"annotate"}, "--max-maps")), o.max_maps);
  EXPECT_EQ(test::cli_default(register_cli, {"annotate"}, "--sync"), o.sync_each_file ? "file" : "run");
}

}  // namespace
}  // namespace dmoe::annotate
