// The normalization statistics (exact percentiles by radix select over side
// files, numpy's linear interpolation).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/shards/stats.h"
#include "test_support.h"

namespace dmoe::shards {
namespace {
namespace fs = std::filesystem;

TEST(Stats, RadixSelectEqualsSortedPercentiles) {
  test::TempDir dir;
  std::mt19937 gen(42);
  std::normal_distribution<float> nd(0.0f, 3.0f);
  std::vector<std::vector<float>> all(kFeatureCount);
  std::vector<fs::path> files;
  for (int shard = 0; shard < 3; ++shard) {
    FeatureValues fv;
    for (int s = 0; s < 50 + shard * 17; ++s) {
      std::vector<float> state(50), traj(20);
      for (float& x : state) x = nd(gen);
      for (float& x : traj) x = nd(gen) * 10.0f;
      state[7] = -0.0f;  // signed zeros sort like zeros
      fv.add_sample(state, traj);
    }
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      const auto& v = fv.values(static_cast<Feature>(f));
      all[f].insert(all[f].end(), v.begin(), v.end());
    }
    files.push_back(dir / ("v" + std::to_string(shard)));
    write_file_atomic(files.back(), fv.serialize());
  }
  const auto sum = summarize_values(files);
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    std::sort(all[f].begin(), all[f].end());
    EXPECT_EQ(sum[f].count, all[f].size());
    EXPECT_DOUBLE_EQ(sum[f].p1, percentile_sorted(all[f], 1.0)) << feature_name(static_cast<Feature>(f));
    EXPECT_DOUBLE_EQ(sum[f].p99, percentile_sorted(all[f], 99.0));
    EXPECT_EQ(sum[f].min, all[f].front());
    EXPECT_EQ(sum[f].max, all[f].back());
  }
  EXPECT_EQ(sum[static_cast<std::size_t>(Feature::kAcceleration)].count, (50u + 67u + 84u) * 15u);
  EXPECT_EQ(sum[static_cast<std::size_t>(Feature::kFurX)].count, (50u + 67u + 84u) * 10u);
}

TEST(Stats, PercentileMatchesNumpyLinear) {
  const std::vector<float> x = {1, 2, 3, 4, 10};
  EXPECT_DOUBLE_EQ(percentile_sorted(x, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile_sorted(x, 100), 10.0);
  EXPECT_NEAR(percentile_sorted(x, 99), 9.76, 1e-12);  // np.percentile([1,2,3,4,10], 99)
  EXPECT_NEAR(percentile_sorted(x, 1), 1.04, 1e-12);
}

TEST(Stats, LoadsOursAndDriveMoEsFileAndNormalizes) {
  test::TempDir dir;
  // DM config/statistics/b2d_statistics.json layout (drivemoe-implementation.md §4 values).
  write_file_atomic(dir / "b2d.json", R"({"speed": [-0.0215, 11.079], "acceleration": [-7.852, 10.291],
    "angular_velocity": [-0.5026, 0.4208], "theta": [-0.1864, 0.2267], "fur_x": [-0.00906, 8.0945],
    "fur_y": [-1.1331, 0.9689], "command_far_x": [3.677, 57.071], "command_far_y": [-16.137, 22.374]})");
  const NormStats n = NormStats::load(dir / "b2d.json");
  EXPECT_EQ(n.horizon, 0);
  EXPECT_FLOAT_EQ(n.normalize(Feature::kSpeed, -0.0215f), -1.0f);
  EXPECT_FLOAT_EQ(n.normalize(Feature::kSpeed, 11.079f), 1.0f);
  EXPECT_NEAR(n.denormalize(Feature::kFurX, n.normalize(Feature::kFurX, 3.0f)), 3.0f, 1e-5);
  std::vector<float> traj = {-0.00906f, 0.9689f};
  n.normalize_traj(traj);
  EXPECT_FLOAT_EQ(traj[0], -1.0f);
  EXPECT_FLOAT_EQ(traj[1], 1.0f);

  std::array<FeatureSummary, kFeatureCount> s{};
  for (auto& f : s) f = {10, -1.0, 2.0, -3.0, 4.0, 0.5};
  write_file_atomic(dir / "stats.json", stats_json(s, 20, 2).dump());
  const NormStats o = NormStats::load(dir / "stats.json");
  EXPECT_EQ(o.horizon, 20);
  EXPECT_EQ(o.p99[3], 2.0);

  write_file_atomic(dir / "bad.json", R"({"speed": [1, 1]})");
  try {
    NormStats::load(dir / "bad.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "speed");
  }
}

}  // namespace
}  // namespace dmoe::shards
