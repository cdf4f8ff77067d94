// .npy v1.0 encode/parse and the normalization statistics (exact percentiles
// by radix select over side files, numpy's linear interpolation).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/shards/npy.h"
#include "dmoe/shards/stats.h"
#include "test_support.h"

namespace dmoe::shards {
namespace {
namespace fs = std::filesystem;

TEST(Npy, HeaderIsNumpysAndAligned) {
  const std::size_t shape[2] = {5, 10};
  const std::string h = npy_header(NpyType::kFloat32, shape);
  EXPECT_EQ(h.size() % 64, 0u);
  EXPECT_EQ(h.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_NE(h.find("{'descr': '<f4', 'fortran_order': False, 'shape': (5, 10), }"), std::string::npos);
  EXPECT_EQ(h.back(), '\n');
  const std::size_t one[1] = {2};
  EXPECT_NE(npy_header(NpyType::kFloat32, one).find("'shape': (2,), }"), std::string::npos);
  const std::size_t empty[3] = {0, 10, 6};
  EXPECT_NE(npy_header(NpyType::kFloat32, empty).find("(0, 10, 6)"), std::string::npos);
}

TEST(Npy, RoundTripAndNumpyReadsIt) {
  std::vector<float> v(12);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i) * 0.5f - 2.0f;
  const std::size_t shape[2] = {3, 4};
  const std::string bytes = encode_npy(v, shape);
  const NpyView p = parse_npy(bytes, "mem", "x");
  EXPECT_EQ(p.shape, (std::vector<std::size_t>{3, 4}));
  EXPECT_EQ(npy_floats(p), v);
  test::TempDir dir;
  write_file_atomic(dir / "a.npy", bytes);
  const std::vector<std::int64_t> ints = {-1, 7};
  const std::size_t ishape[1] = {2};
  write_file_atomic(dir / "b.npy", encode_npy(ints, ishape));
  const auto r = test::run_python(
      "import numpy as np, sys\n"
      "a = np.load(sys.argv[1] + '/a.npy', allow_pickle=False)\n"
      "b = np.load(sys.argv[1] + '/b.npy', allow_pickle=False)\n"
      "assert a.dtype == np.float32 and a.shape == (3, 4) and a[2, 3] == 3.5 and a[0, 0] == -2.0\n"
      "assert b.dtype == np.int64 and list(b) == [-1, 7]\n"
      "np.save(sys.argv[1] + '/c.npy', np.arange(6, dtype='<f4').reshape(2, 3))\n"
      "print('ok')\n",
      "'" + dir.path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string c = read_file(dir / "c.npy");
  const NpyView pc = parse_npy(c, "c.npy", "");
  EXPECT_EQ(pc.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(npy_floats(pc)[5], 5.0f);
}

TEST(Npy, BadInputsAreDataErrors) {
  const std::size_t shape[1] = {2};
  const std::vector<float> v = {1, 2};
  std::string good = encode_npy(v, shape);
  auto fails = [](const std::string& b, const std::string& what) {
    try {
      parse_npy(b, "f.tar", "k.state.npy");
      ADD_FAILURE() << "no error: " << what;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr);
      EXPECT_EQ(e.field(), "k.state.npy");
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails("hello", "bad magic");
  fails(good.substr(0, good.size() - 1), "data is 7 bytes");
  std::string big = good;
  big.replace(big.find("<f4"), 3, ">f4");
  fails(big, "unsupported dtype");
  std::string obj = good;
  obj.replace(obj.find("'<f4'"), 5, "'|O' ");
  fails(obj, "unsupported dtype");
  std::string fo = good;
  fo.replace(fo.find("False"), 5, "True ");
  fails(fo, "Fortran");
  std::string trunc = good.substr(0, 20);
  fails(trunc, "truncated");
}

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
