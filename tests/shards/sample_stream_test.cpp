// The torch-free streaming core: work split by rank x worker, determinism,
// decoders (libjpeg-turbo DCT scaling vs a full decode + OpenCV resize), augmentation.
#include "dmoe/shards/sample_stream.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/random.h"
#include "dmoe/dataset/npy.h"
#include "dmoe/shards/image_codec.h"
#include "dmoe/shards/manifest.h"
#include "shard_fixture.h"

namespace dmoe::shards {
namespace {
namespace fs = std::filesystem;
using dataset::encode_npy;

const fs::path& built() {
  static test::TempDir dir;
  static const fs::path out = dir / "out";
  static const bool once = [] {
    const auto r = test::build_synth(out, "--workers 2");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return true;
  }();
  (void)once;
  return out;
}

std::vector<std::string> keys_of(StreamOptions o, std::uint64_t epoch) {
  SampleStream s(std::move(o));
  s.start_epoch(epoch);
  StreamSample x;
  std::vector<std::string> keys;
  while (s.next(x)) keys.push_back(x.key);
  return keys;
}

TEST(SampleStream, AssignmentCoversEveryShardOnce) {
  StreamOptions o;
  for (int i = 0; i < 11; ++i) o.shards.push_back("s" + std::to_string(i));
  o.world_size = 3;
  o.workers = 2;
  for (std::uint64_t epoch : {0u, 1u, 2u}) {
    std::multiset<std::size_t> all;
    for (int r = 0; r < 3; ++r) {
      o.rank = r;
      for (const auto& w : SampleStream::assignment(o, epoch)) all.insert(w.begin(), w.end());
    }
    EXPECT_EQ(all.size(), 11u);
    EXPECT_EQ(std::set<std::size_t>(all.begin(), all.end()).size(), 11u);
  }
  o.rank = 0;
  EXPECT_NE(SampleStream::assignment(o, 0), SampleStream::assignment(o, 1));
  o.rank = 3;
  EXPECT_THROW(SampleStream::assignment(o, 0), Error);
}

TEST(SampleStream, EachSampleOnceAcrossRanksAndWorkersAndDeterministic) {
  const Manifest m = Manifest::load(built());
  StreamOptions o;
  o.shards = m.shard_paths();
  o.images = ImageOutput::kNone;
  o.world_size = 2;
  o.workers = 2;
  o.shuffle_buffer = 4;
  std::multiset<std::string> all;
  for (int r = 0; r < 2; ++r) {
    o.rank = r;
    const auto k = keys_of(o, 5);
    EXPECT_EQ(k, keys_of(o, 5));
    all.insert(k.begin(), k.end());
  }
  EXPECT_EQ(all.size(), 42u);
  EXPECT_EQ(std::set<std::string>(all.begin(), all.end()).size(), 42u);
}

TEST(SampleStream, TurboScaledDecodeMatchesFullOpenCvDecode) {
  // A big image so that DCT scaling kicks in (1600x900 -> 400x225 for 224x224).
  const std::string jpg = test::synth_textured_jpeg(1600, 900, 90, 3);
  RawSample raw;
  raw.key = "c/00000";
  const std::size_t st[2] = {5, 10}, nv[1] = {2}, tr[2] = {10, 2}, bx[3] = {0, 10, 6};
  const std::vector<float> z50(50, 0.5f), z2(2, 0.0f), z20(20, 1.0f), none;
  raw[Member::kState] = encode_npy(z50, st);
  raw[Member::kNav] = encode_npy(z2, nv);
  raw[Member::kTraj] = encode_npy(z20, tr);
  raw[Member::kBoxes] = encode_npy(none, bx);
  raw[Member::kMeta] = R"({"camera_id": 3, "skills": {"drivemoe7": {"label": "NORMAL", "id": 6}}})";
  for (Member v : kViews) raw[v] = jpg;
  StreamOptions o;
  o.images = ImageOutput::kUint8HWC;
  StreamSample a, b;
  decode_sample(raw, o, 0, a, "mem");
  o.decoder = Decoder::kOpenCvFull;
  decode_sample(raw, o, 0, b, "mem");
  ASSERT_EQ(a.pixels.size(), 7u * 224 * 224 * 3);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  double diff = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) diff += std::abs(int(a.pixels[i]) - int(b.pixels[i]));
  EXPECT_LT(diff / static_cast<double>(a.pixels.size()), 6.0);  // same picture, different filters
  EXPECT_EQ(a.camera_id, 3);
  EXPECT_EQ(a.skill_ids, std::vector<int>{6});
  EXPECT_EQ(a.horizon, 10);
  EXPECT_EQ(a.state[7], 0.5f);

  // Float CHW output is the same pixels scaled to [-1, 1].
  o.decoder = Decoder::kTurboScaled;
  o.images = ImageOutput::kFloatCHW;
  StreamSample f;
  decode_sample(raw, o, 0, f, "mem");
  const std::size_t plane = 224 * 224;
  EXPECT_FLOAT_EQ(f.fpixels[plane + 5], a.pixels[3 * 5 + 1] / 127.5f - 1.0f);  // G of pixel 5, view 0

  // Augmentation: deterministic per (seed, epoch, key, view), different across epochs.
  o.images = ImageOutput::kUint8HWC;
  o.augment = true;
  StreamSample g1, g2, g3;
  decode_sample(raw, o, 0, g1, "mem");
  decode_sample(raw, o, 0, g2, "mem");
  decode_sample(raw, o, 1, g3, "mem");
  EXPECT_EQ(g1.pixels, g2.pixels);
  EXPECT_NE(g1.pixels, g3.pixels);
  EXPECT_NE(g1.pixels, a.pixels);
}

TEST(ImageCodec, AugmentDraws) {
  SplitMix64 rng(1);
  for (int i = 0; i < 100; ++i) {
    const AugmentParams a = draw_augment(rng);
    EXPECT_GE(a.w * a.h, 0.8 - 1e-9);
    EXPECT_LE(a.w, 1.0);
    EXPECT_LE(a.h, 1.0);
    EXPECT_GE(a.x0, 0.0);
    EXPECT_LE(a.x0 + a.w, 1.0 + 1e-12);
    EXPECT_LE(std::abs(a.brightness), 0.1);
    EXPECT_LE(std::abs(a.hue), 0.05);
  }
}

}  // namespace
}  // namespace dmoe::shards
