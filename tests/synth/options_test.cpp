#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "dmoe/synth/cli.h"
#include "dmoe/synth/synth_runner.h"
#include "options_support.h"

namespace dmoe::synth {
namespace {

SynthOptions good() {
  SynthOptions o;
  o.out = "out";
  return o;
}

template <class Edit>
void expect_refused(Edit edit, const std::string& option) {
  test::expect_refused(good(), edit, option);
}

TEST(SynthOptionsValidate, RefusesBadValuesNamingThem) {
  expect_refused([](SynthOptions& o) { o.out.clear(); }, "--out");
  expect_refused([](SynthOptions& o) { o.preset = "huge"; }, "preset");
  expect_refused([](SynthOptions& o) { o.width = 8; }, "--resolution");
  expect_refused([](SynthOptions& o) { o.frames = -1; }, "--frames");
  expect_refused([](SynthOptions& o) { o.map_step = 0; }, "--map-step");
  expect_refused([](SynthOptions& o) { o.map_step = std::numeric_limits<double>::quiet_NaN(); },
                 "--map-step");
  expect_refused([](SynthOptions& o) { o.jpeg_quality = 101; }, "--jpeg-quality");
}

TEST(SynthOptionsValidate, RunSynthCallsIt) {
  SynthOptions o;
  test::expect_usage_error([&] { (void)run_synth(o); }, "--out");
}

TEST(SynthCli, DefaultsAreSynthOptions) {
  const SynthOptions o;
  const auto d = [](const char* opt) { return test::cli_default(register_cli, {"synth"}, opt); };
  EXPECT_EQ(d("--preset"), o.preset);
  EXPECT_EQ(std::stoull(d("--seed")), o.seed);
  EXPECT_EQ(d("--resolution"), std::to_string(o.width) + "x" + std::to_string(o.height));
  EXPECT_EQ(std::stod(d("--map-step")), o.map_step);
  EXPECT_EQ(std::stoi(d("--jpeg-quality")), o.jpeg_quality);
}

}  // namespace
}  // namespace dmoe::synth
