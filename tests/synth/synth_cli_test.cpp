// `dmoe synth` from the command line: byte-identical output whatever the
// worker count, a different seed gives a different world, usage errors.
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace dmoe::synth {
namespace {
namespace fs = std::filesystem;

std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = read_file(e.path());
  return out;
}

const char* kArgs = " --clips 5 --frames 12 --map-step 0.5 --resolution 64x36 --no-progress";

TEST(SynthCli, OutputIsByteIdenticalWhateverTheWorkerCount) {
  test::TempDir a, b, c;
  const auto ra = test::run_dmoe("synth --out '" + a.path().string() + "' --seed 9 --workers 1" + kArgs);
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  const auto rb = test::run_dmoe("synth --out '" + b.path().string() + "' --seed 9 --workers 2" + kArgs);
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  const auto summary = nlohmann::json::parse(ra.out);
  EXPECT_EQ(summary["clips"], 5);
  EXPECT_EQ(summary["frames"], 60);
  for (const char* k : {"simulate", "render", "encode", "write"}) EXPECT_TRUE(summary["time_s"].contains(k)) << k;
  const auto ta = tree(a.path()), tb = tree(b.path());
  ASSERT_GT(ta.size(), 5u * 12u * 7u);  // anno + 6 cameras per frame, truth, maps, manifest
  ASSERT_EQ(ta.size(), tb.size());
  for (const auto& [name, bytes] : ta) {
    auto it = tb.find(name);
    ASSERT_NE(it, tb.end()) << name;
    EXPECT_TRUE(it->second == bytes) << name << " differs between 1 and 2 workers";
  }
  // Another seed: another world.
  const auto rc = test::run_dmoe("synth --out '" + c.path().string() + "' --seed 10 --workers 2" + kArgs);
  ASSERT_EQ(rc.exit_code, 0) << rc.err;
  const auto tc = tree(c.path());
  int same = 0;
  for (const auto& [name, bytes] : tc) {
    auto it = ta.find(name);
    same += it != ta.end() && it->second == bytes;
  }
  EXPECT_LT(same, static_cast<int>(tc.size()) / 2);
}

TEST(SynthCli, UsageErrorsExit64) {
  test::TempDir d;
  const std::string out = " --out '" + d.path().string() + "'";
  EXPECT_EQ(test::run_dmoe("synth" + out + " --resolution 400by225").exit_code, 64);
  EXPECT_EQ(test::run_dmoe("synth" + out + " --resolution 8x8").exit_code, 64);
  const auto r = test::run_dmoe("synth" + out + " --scenarios Accident,NoSuchScenario --clips 1 --frames 2");
  EXPECT_EQ(r.exit_code, 64);
  EXPECT_NE(r.err.find("NoSuchScenario"), std::string::npos) << r.err;
  EXPECT_EQ(test::run_dmoe("synth" + out + " --preset huge").exit_code, 64);
  EXPECT_EQ(test::run_dmoe("synth --preset mini").exit_code, 64);  // --out is required
  const auto h = test::run_dmoe("synth --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("Examples:"), std::string::npos);
  EXPECT_NE(h.out.find("--resolution"), std::string::npos);
}

TEST(SynthCli, SelectedScenariosOnly) {
  test::TempDir d;
  const auto r = test::run_dmoe("synth --out '" + d.path().string() +
                                "' --scenarios HighwayExit,ParkingExit --frames 5 --no-maps --resolution 32x18 --no-progress");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = nlohmann::json::parse(r.out);
  EXPECT_EQ(s["scenarios"].size(), 2u);
  EXPECT_TRUE(s["scenarios"].contains("HighwayExit"));
  EXPECT_TRUE(s["scenarios"].contains("ParkingExit"));
  EXPECT_FALSE(fs::exists(d.path() / "maps"));
  for (const auto& e : fs::directory_iterator(d.path())) {
    if (!e.is_directory()) continue;
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n.rfind("HighwayExit_", 0) == 0 || n.rfind("ParkingExit_", 0) == 0) << n;
  }
}

}  // namespace
}  // namespace dmoe::synth
