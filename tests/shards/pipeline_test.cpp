// The whole data path through the binary, as scripts/run.sh runs it:
// `dmoe synth` -> `dmoe annotate` -> `dmoe dataset build` -> `dmoe dataset
// verify`. It checks that the shard builder reads every label file that
// annotate writes (camera, drivemoe7, and each skill scheme, b2d5 being
// multi-label), not only the hand-made ones of the other shard tests.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using dmoe::test::run_dmoe;

TEST(Pipeline, SynthAnnotateBuildVerify) {
  dmoe::test::TempDir dir;
  const std::string data = (dir / "synth").string(), labels = (dir / "labels").string(),
                    shards = (dir / "shards").string();
  const auto syn = run_dmoe("synth --out " + data +
                            " --scenarios Accident,HighwayExit,ParkingExit --frames 40 --resolution 64x36"
                            " --seed 3 --no-progress");
  ASSERT_EQ(syn.exit_code, 0) << syn.err;
  const auto ann = run_dmoe("annotate " + data + " --out " + labels + " --no-progress");
  ASSERT_EQ(ann.exit_code, 0) << ann.err;
  const Json a = Json::parse(ann.out);
  ASSERT_EQ(a["clips_labelled"], 3) << ann.out;

  const auto b =
      run_dmoe("dataset build " + data + " --labels " + labels + " --out " + shards + " --no-progress");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const Json m = Json::parse(dmoe::read_file(dir / "shards" / "manifest.json"));
  EXPECT_TRUE(m["skipped_clips"].empty()) << m["skipped_clips"].dump();
  const Json& train = m["splits"]["train"];
  for (const char* want : {"drivemoe7", "b2d5", "drivemoe6", "scenario13", "scenario44"}) {
    ASSERT_TRUE(train["skills"].contains(want)) << want << " missing: " << train["skills"].dump();
    EXPECT_EQ(train["skills"][want]["null"], 0) << want;  // every sample has a label of every scheme
  }
  EXPECT_EQ(train["skills"]["scenario44"]["ParkingExit"], train["skills"]["drivemoe6"]["PARKING_EXIT"]);
  // Every sample of the 3 clips: 40 frames each, less the DriveMoE window.
  const long long samples = train["samples"].get<long long>();
  EXPECT_GT(samples, 3 * 10);
  EXPECT_LE(samples, 3 * 40);

  const auto v = run_dmoe("dataset verify " + shards);
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
}

}  // namespace
