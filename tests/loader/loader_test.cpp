// The LibTorch loader on a synthetic build: each sample exactly once per epoch
// across 2 ranks x 2 workers, determinism by seed and epoch, tensor shapes,
// normalization with stats.json, decoded pixels.
#include "dmoe/loader/loader.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "../shards/shard_fixture.h"
#include "dmoe/core/error.h"
#include "dmoe/shards/manifest.h"

namespace dmoe::shards {
namespace {
namespace fs = std::filesystem;

const fs::path& built() {
  static test::TempDir dir;
  static const fs::path out = dir / "out";
  static bool once = [&] {
    const auto r = test::build_synth(out, "--workers 2");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return true;
  }();
  (void)once;
  return out;
}

std::vector<std::string> epoch_keys(LoaderOptions o, std::uint64_t epoch) {
  Loader l(std::move(o));
  l.set_epoch(epoch);
  std::vector<std::string> keys;
  while (auto b = l.next()) keys.insert(keys.end(), b->keys.begin(), b->keys.end());
  return keys;
}

TEST(Loader, EachSampleExactlyOncePerEpochAcrossTwoRanksTimesTwoWorkers) {
  const Manifest m = Manifest::load(built());
  std::multiset<std::string> want;
  for (const fs::path& p : m.shard_paths("train")) {
    SampleReader r(p);
    RawSample s;
    while (r.next(s, false)) want.insert(s.key);
  }
  ASSERT_EQ(want.size(), 34u);
  ASSERT_GE(m.shard_paths("train").size(), 4u);
  for (std::uint64_t epoch : {0u, 1u}) {
    std::multiset<std::string> got;
    std::vector<std::size_t> per_rank;
    for (int rank = 0; rank < 2; ++rank) {
      LoaderOptions o = Loader::for_split(built(), "train");
      o.stream.rank = rank;
      o.stream.world_size = 2;
      o.stream.workers = 2;
      o.stream.width = 32;
      o.stream.height = 32;
      o.batch_size = 5;
      const auto keys = epoch_keys(o, epoch);
      per_rank.push_back(keys.size());
      got.insert(keys.begin(), keys.end());
    }
    EXPECT_EQ(got, want) << "epoch " << epoch;  // the same multiset: every key once
    EXPECT_GT(per_rank[0], 0u);
    EXPECT_GT(per_rank[1], 0u);
  }
}

TEST(Loader, DeterministicBySeedAndEpoch) {
  LoaderOptions o = Loader::for_split(built(), "train");
  o.stream.workers = 2;
  o.stream.width = 16;
  o.stream.height = 16;
  o.stream.shuffle_buffer = 6;
  o.stream.seed = 11;
  const auto a = epoch_keys(o, 3), b = epoch_keys(o, 3), c = epoch_keys(o, 4);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(std::multiset<std::string>(a.begin(), a.end()), std::multiset<std::string>(c.begin(), c.end()));
  o.stream.seed = 12;
  EXPECT_NE(epoch_keys(o, 3), a);
}

TEST(Loader, BatchTensorsShapesAndNormalization) {
  LoaderOptions o = Loader::for_split(built(), "train");
  ASSERT_TRUE(o.stats.has_value());
  o.stream.workers = 1;
  o.stream.width = 24;
  o.stream.height = 20;
  o.stream.shuffle_buffer = 1;
  o.stream.shuffle_shards = false;
  o.batch_size = 4;
  o.with_boxes = true;
  Loader l(o);
  auto b = l.next();
  ASSERT_TRUE(b);
  EXPECT_EQ(b->images.sizes(), (std::vector<int64_t>{4, 7, 3, 20, 24}));
  EXPECT_EQ(b->state.sizes(), (std::vector<int64_t>{4, 5, 10}));
  EXPECT_EQ(b->nav.sizes(), (std::vector<int64_t>{4, 2}));
  EXPECT_EQ(b->traj.sizes(), (std::vector<int64_t>{4, 10, 2}));
  EXPECT_EQ(b->camera_id.sizes(), (std::vector<int64_t>{4}));
  EXPECT_EQ(b->skill_id.sizes(), (std::vector<int64_t>{4, 2}));
  EXPECT_EQ(b->boxes.dim(), 5 - 1);
  EXPECT_EQ(b->boxes.size(2), 10);
  EXPECT_LE(b->images.max().item<float>(), 1.0f);
  EXPECT_GE(b->images.min().item<float>(), -1.0f);

  // The raw values of the first row, from the shard itself, normalized by hand.
  const Manifest m = Manifest::load(built());
  SampleReader r(m.shard_paths("train")[0]);
  RawSample s;
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(b->keys[0], s.key);
  StreamOptions so;
  so.images = ImageOutput::kNone;
  StreamSample raw;
  decode_sample(s, so, 0, raw, "t");
  const NormStats& st = *o.stats;
  EXPECT_NEAR(b->state[0][4][0].item<float>(), st.normalize(Feature::kSpeed, raw.state[40]), 1e-6);
  EXPECT_NEAR(b->state[0][2][5].item<float>(), st.normalize(Feature::kAngularVelocity, raw.state[25]), 1e-6);
  EXPECT_NEAR(b->traj[0][3][1].item<float>(), st.normalize(Feature::kFurY, raw.traj[7]), 1e-6);
  EXPECT_NEAR(b->nav[0][0].item<float>(), st.normalize(Feature::kCommandFarX, raw.nav[0]), 1e-6);
  EXPECT_EQ(b->camera_id[0].item<int64_t>(), raw.camera_id);
  EXPECT_EQ(b->skill_id[0][0].item<int64_t>(), raw.skill_ids[0]);

  // uint8 images: the synthetic images are flat colours (B = (k*9 + clip*50) % 256 in BGR order).
  o.uint8_images = true;
  Loader u(o);
  auto ub = u.next();
  ASSERT_TRUE(ub);
  EXPECT_EQ(ub->images.scalar_type(), torch::kUInt8);
  EXPECT_EQ(ub->images.sizes(), (std::vector<int64_t>{4, 7, 20, 24, 3}));
  const auto fl = ub->images[0][2];  // CAM_FRONT_LEFT: G = 1 * 40
  EXPECT_NEAR(fl[2][2][1].item<std::uint8_t>(), 40, 6);
}

TEST(Loader, AugmentationIsDeterministicAndChangesPixels) {
  LoaderOptions o = Loader::for_split(built(), "val");
  o.stream.workers = 2;
  o.stream.width = 32;
  o.stream.height = 32;
  o.batch_size = 8;
  o.stream.augment = true;
  o.stream.seed = 5;
  auto a = Loader(o).next(), b = Loader(o).next();
  ASSERT_TRUE(a && b);
  EXPECT_TRUE(torch::equal(a->images, b->images));
  o.stream.augment = false;
  auto c = Loader(o).next();
  ASSERT_TRUE(c);
  EXPECT_EQ(a->keys, c->keys);
  EXPECT_FALSE(torch::equal(a->images, c->images));
}

TEST(Loader, BadShardIsADataError) {
  test::TempDir dir;
  fs::copy(built(), dir / "c", fs::copy_options::recursive);
  fs::resize_file(dir / "c" / "val-000000.tar", 5000);
  LoaderOptions o = Loader::for_split(dir / "c", "val");
  o.stream.width = 8;
  o.stream.height = 8;
  Loader l(o);
  try {
    while (l.next()) {
    }
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_NE(std::string(e.what()).find("val-000000.tar"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dmoe::shards
