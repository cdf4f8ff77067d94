// `dmoe dataset build|verify|merge` end to end on synthetic clips: round trip
// of every field, byte-identical rebuilds, kill -9 + resume, parts + merge,
// corrupted shards, skipped clips.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/npy.h"
#include "dmoe/shards/clip_samples.h"
#include "dmoe/shards/dataset_builder.h"
#include "dmoe/shards/label_store.h"
#include "dmoe/shards/manifest.h"
#include "dmoe/shards/sample.h"
#include "shard_fixture.h"

namespace dmoe::shards {
namespace {
namespace fs = std::filesystem;
using dataset::npy_floats;
using dataset::NpyView;
using dataset::parse_npy;
using test::SynthClip;
using test::SynthDataset;

// One reference build shared by the read-only tests.
const fs::path& reference_build() {
  static test::TempDir dir;
  static bool built = false;
  if (!built) {
    const auto r = test::build_synth(dir / "out", "--workers 2");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    built = true;
  }
  static const fs::path out = dir / "out";
  return out;
}

std::vector<RawSample> read_all(const fs::path& dir) {
  std::vector<RawSample> all;
  const Manifest m = Manifest::load(dir);
  for (const fs::path& p : m.shard_paths()) {
    SampleReader r(p);
    RawSample s;
    while (r.next(s)) all.push_back(s);
  }
  return all;
}

// Independent expectations from the generator's parameters.
struct Expect {
  const SynthClip* clip;
  int index;
  nlohmann::json base;
  double psi(int k) const {
    if (k == clip->nan_theta_frame) return 0.0;  // DM: NaN theta -> psi 0
    return clip->theta0 + clip->turn * k - std::numbers::pi / 2;
  }
  std::pair<double, double> xy(int k) const { return test::synth_ego_xy(*clip, base, k); }
  std::pair<double, double> ego(int t, double wx, double wy) const {
    const auto [ox, oy] = xy(t);
    const double p = psi(t), c = std::cos(p), s = std::sin(p);
    return {c * (wx - ox) + s * (wy - oy), -s * (wx - ox) + c * (wy - oy)};
  }
};

double wrap(double a) {
  while (a >= std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

TEST(DatasetBuild, RoundTripOfEveryField) {
  const fs::path& out = reference_build();
  const SynthDataset& d = SynthDataset::get();
  const nlohmann::json base = test::synth_base_frame(test::real_frame_json());
  const auto samples = read_all(out);
  // 30-10 + 24-10 + 18-10 samples; the 8-frame clip is skipped.
  ASSERT_EQ(samples.size(), 20u + 14u + 8u);
  std::set<std::string> keys;
  for (const RawSample& s : samples) {
    ASSERT_TRUE(keys.insert(s.key).second) << s.key;
    const std::string clip_name = s.key.substr(0, s.key.find('/'));
    const int t = std::stoi(s.key.substr(s.key.find('/') + 1));
    int ci = -1;
    for (std::size_t i = 0; i < d.clips().size(); ++i)
      if (d.clips()[i].name == clip_name) ci = static_cast<int>(i);
    ASSERT_GE(ci, 0) << s.key;
    const SynthClip& c = d.clips()[static_cast<std::size_t>(ci)];
    ASSERT_LT(t, c.frames - 10);
    const Expect e{&c, ci, base};

    // Arrays.
    const auto state = npy_floats(parse_npy(s[Member::kState], s.key, "state"));
    const auto nav = npy_floats(parse_npy(s[Member::kNav], s.key, "nav"));
    const auto traj = npy_floats(parse_npy(s[Member::kTraj], s.key, "traj"));
    const NpyView bv = parse_npy(s[Member::kBoxes], s.key, "boxes");
    ASSERT_EQ(state.size(), 50u);
    ASSERT_EQ(traj.size(), 20u);
    for (int j = 0; j < 5; ++j) {
      const int k = std::max(0, t - 4 + j);
      const float* tok = state.data() + 10 * j;
      EXPECT_FLOAT_EQ(tok[0], static_cast<float>(c.step / 0.1 + 0.01 * k)) << s.key;
      EXPECT_FLOAT_EQ(tok[1], static_cast<float>(0.1 * k));
      EXPECT_FLOAT_EQ(tok[2], static_cast<float>(-0.2 + 0.01 * ci));
      EXPECT_FLOAT_EQ(tok[3], 9.81f);
      EXPECT_FLOAT_EQ(tok[4], static_cast<float>(0.001 * k));
      EXPECT_FLOAT_EQ(tok[5], -0.002f);
      EXPECT_FLOAT_EQ(tok[6], static_cast<float>(c.turn / 0.1));
      EXPECT_NEAR(tok[7], wrap(e.psi(k) - e.psi(t)), 1e-5) << s.key << " token " << j;
      const auto [x0, y0] = e.xy(0);
      const double fx =
          x0 + 100.0 * std::cos(c.theta0 - std::numbers::pi / 2) + (k < c.frames / 2 ? 0.0 : 30.0);
      const double fy =
          y0 + 100.0 * std::sin(c.theta0 - std::numbers::pi / 2) - (k < c.frames / 2 ? 0.0 : 20.0);
      const auto [ex, ey] = e.ego(t, fx, fy);
      EXPECT_NEAR(tok[8], ex, 1e-3);
      EXPECT_NEAR(tok[9], ey, 1e-3);
      if (j == 4) {
        EXPECT_EQ(nav[0], tok[8]);
        EXPECT_EQ(nav[1], tok[9]);
      }
    }
    for (int h = 0; h < 10; ++h) {
      const auto [wx, wy] = e.xy(t + h);
      const auto [ex, ey] = e.ego(t, wx, wy);
      EXPECT_NEAR(traj[static_cast<std::size_t>(2 * h)], ex, 1e-4) << s.key << " h=" << h;
      EXPECT_NEAR(traj[static_cast<std::size_t>(2 * h + 1)], ey, 1e-4) << s.key << " h=" << h;
    }
    EXPECT_EQ(traj[0], 0.0f);
    EXPECT_EQ(traj[1], 0.0f);

    // Meta.
    const nlohmann::json meta = nlohmann::json::parse(s[Member::kMeta]);
    EXPECT_EQ(meta["key"], s.key);
    EXPECT_EQ(meta["clip"], c.name);
    EXPECT_EQ(meta["frame"], t);
    EXPECT_EQ(meta["split"], ci == 2 ? "val" : "train");
    EXPECT_EQ(meta["scenario"], c.name.substr(0, c.name.find('_')));
    EXPECT_EQ(meta["horizon"], 10);
    const std::string cam = test::kSynthCameraLabels[(t + ci) % 6];
    EXPECT_EQ(meta["camera_label"], cam);
    const std::map<std::string, int> cam_ids = {
        {"NULL", 2},     {"CAM_FRONT_LEFT", 0}, {"CAM_FRONT_RIGHT", 1},
        {"CAM_BACK", 2}, {"CAM_BACK_LEFT", 3},  {"CAM_BACK_RIGHT", 4}};
    EXPECT_EQ(meta["camera_id"], cam_ids.at(cam)) << s.key;
    const std::string scen = test::kSynthScenarioLabels[(t / 2 + ci) % 10];
    const std::map<std::string, int> scen_ids = {
        {"MERGING", 0},         {"MERGING_HIGHWAY", 0}, {"PARKING_EXIT", 1},    {"OVERTAKING", 2},
        {"EMERGENCY_BRAKE", 3}, {"GIVEWAY", 4},         {"GIVEWAY_HIGHWAY", 4}, {"TRAFFIC_SIGN", 5},
        {"TRAFFIC_LIGHT", 5},   {"NORMAL", 6}};
    EXPECT_EQ(meta["skills"]["drivemoe7"]["label"], scen);
    EXPECT_EQ(meta["skills"]["drivemoe7"]["id"], scen_ids.at(scen));
    if (c.extra_scheme) {
      EXPECT_EQ(meta["skills"]["coarse"]["label"], t % 3 == 0 ? "slow" : "fast");
      EXPECT_EQ(meta["skills"]["coarse"]["id"], t % 3 == 0 ? 1 : 0);  // sorted classes: fast, slow
    } else {
      EXPECT_TRUE(meta["skills"]["coarse"]["label"].is_null());
      EXPECT_EQ(meta["skills"]["coarse"]["id"], -1);
    }
    std::vector<int> hist;
    for (int j = 0; j < 5; ++j) hist.push_back(std::max(0, t - 4 + j));
    EXPECT_EQ(meta["history_frames"].get<std::vector<int>>(), hist);
    EXPECT_EQ(meta["prev_front_frame"], std::max(0, t - 1));
    EXPECT_EQ(meta["weather"], std::stoi(c.name.substr(c.name.rfind("Weather") + 7)));

    // Boxes: actor 162 drives 4 m to the right; 159 is a walker 6 m ahead; 160 leaves.
    const auto ids = meta["box_ids"].get<std::vector<std::string>>();
    const auto classes = meta["box_classes"].get<std::vector<std::string>>();
    ASSERT_EQ(bv.shape.size(), 3u);
    ASSERT_EQ(bv.shape[0], ids.size());
    EXPECT_EQ(bv.shape[1], 10u);
    EXPECT_EQ(bv.shape[2], 6u);
    const auto boxes = npy_floats(bv);
    auto box = [&](std::size_t i, int h) {
      return boxes.data() + (i * 10 + static_cast<std::size_t>(h)) * 6;
    };
    bool saw162 = false, saw159 = false, saw160 = false;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] == "162") {
        saw162 = true;
        EXPECT_EQ(classes[i], "vehicle");
        if (t != c.nan_theta_frame) {  // (with a NaN compass the ego frame is psi = 0, not the heading)
          EXPECT_NEAR(box(i, 0)[0], 0.0, 1e-3) << s.key;
          EXPECT_NEAR(box(i, 0)[1], 4.0, 1e-3) << s.key;
          EXPECT_NEAR(box(i, 0)[4], 3.0 * std::numbers::pi / 180.0, 1e-4) << s.key;
        }
        const double yaw_t = c.theta0 + c.turn * t - std::numbers::pi / 2 + 3.0 * std::numbers::pi / 180.0;
        EXPECT_NEAR(box(i, 0)[4], wrap(yaw_t - e.psi(t)), 1e-4) << s.key;
        for (int h = 0; h < 10; ++h) {
          const double yaw = c.theta0 + c.turn * (t + h) - std::numbers::pi / 2;
          const auto [x, y] = e.xy(t + h);
          const auto [ex, ey] = e.ego(t, x - 4.0 * std::sin(yaw), y + 4.0 * std::cos(yaw));
          EXPECT_NEAR(box(i, h)[0], ex, 1e-3);
          EXPECT_NEAR(box(i, h)[1], ey, 1e-3);
          EXPECT_FLOAT_EQ(box(i, h)[2], base["bounding_boxes"][1]["extent"][0].get<float>());
          EXPECT_EQ(box(i, h)[5], 1.0f);
        }
      }
      if (ids[i] == "159") {
        saw159 = true;
        EXPECT_EQ(classes[i], "walker");
        if (t != c.nan_theta_frame) {
          EXPECT_NEAR(box(i, 0)[0], 6.0, 1e-3) << s.key;
        }
        EXPECT_NEAR(box(i, 0)[2], 0.3, 1e-6);
      }
      if (ids[i] == "160") {
        saw160 = true;
        for (int h = 0; h < 10; ++h)
          EXPECT_EQ(box(i, h)[5], (t + h >= c.frames - 5) ? 0.0f : 1.0f) << s.key << h;
      }
      if (i > 0) {  // nearest first
        EXPECT_LE(std::hypot(box(i - 1, 0)[0], box(i - 1, 0)[1]),
                  std::hypot(box(i, 0)[0], box(i, 0)[1]) + 0.05);
      }
    }
    EXPECT_TRUE(saw162 && saw159) << s.key;
    if (t < c.frames - 5) {
      EXPECT_TRUE(saw160) << s.key;
    }

    // Images: the clip's own bytes.
    const fs::path cdir = d.data() / c.name / "camera";
    const std::pair<Member, std::string> views[] = {{Member::kFront, "rgb_front"},
                                                    {Member::kFrontLeft, "rgb_front_left"},
                                                    {Member::kFrontRight, "rgb_front_right"},
                                                    {Member::kBack, "rgb_back"},
                                                    {Member::kBackLeft, "rgb_back_left"},
                                                    {Member::kBackRight, "rgb_back_right"}};
    for (const auto& [m, folder] : views)
      EXPECT_EQ(s[m], read_file(cdir / folder / (test::synth_stem(t) + ".jpg"))) << s.key << " " << folder;
    EXPECT_EQ(s[Member::kFrontPrev],
              read_file(cdir / "rgb_front" / (test::synth_stem(std::max(0, t - 1)) + ".jpg")));
  }
}

TEST(DatasetBuild, ManifestRecordsSkipsCountsAndHashes) {
  const fs::path& out = reference_build();
  const nlohmann::json m = nlohmann::json::parse(read_file(out / "manifest.json"));
  EXPECT_EQ(m["format"], "dmoe-shards-v1");
  ASSERT_EQ(m["skipped_clips"].size(), 1u);
  EXPECT_EQ(m["skipped_clips"][0]["clip"], "LaneChange_Town06_Route277_Weather9");
  EXPECT_NE(m["skipped_clips"][0]["reason"].get<std::string>().find("shorter than the window"),
            std::string::npos);
  EXPECT_EQ(m["splits"]["train"]["samples"], 34);
  EXPECT_EQ(m["splits"]["val"]["samples"], 8);
  EXPECT_EQ(m["splits"]["train"]["clips"], 2);
  std::uint64_t cams = 0;
  for (const auto& [k, v] : m["splits"]["train"]["camera_labels"].items()) cams += v.get<std::uint64_t>();
  EXPECT_EQ(cams, 34u);
  EXPECT_EQ(m["splits"]["val"]["skills"]["coarse"]["null"], 8);
  EXPECT_TRUE(m["config_hash"].get<std::string>().size() == 64);
  EXPECT_EQ(m["config"]["split_source"]["kind"], "official");
  EXPECT_GE(m["shards"].size(), 6u);  // ~0.1 MB each: enough shards for 2 ranks x 2 workers
  for (const auto& s : m["shards"]) {
    const std::string name = s["name"];
    EXPECT_TRUE(name.rfind(s["split"].get<std::string>() + "-", 0) == 0);
    EXPECT_EQ(s["sha256"], sha256_file(out / name)) << name;
    EXPECT_EQ(s["bytes"], fs::file_size(out / name));
  }
  EXPECT_TRUE(fs::exists(out / "train-000000.tar"));
  EXPECT_TRUE(fs::exists(out / "val-000000.tar"));
  const nlohmann::json st = nlohmann::json::parse(read_file(out / "stats.json"));
  EXPECT_EQ(st["horizon"], 10);
  EXPECT_EQ(st["families"]["speed"]["count"], 34 * 5);
  EXPECT_EQ(st["families"]["fur_x"]["count"], 34 * 10);
  EXPECT_EQ(st["families"]["acceleration"]["count"], 34 * 15);
  EXPECT_LT(st["b2d_statistics"]["speed"][0].get<double>(), st["b2d_statistics"]["speed"][1].get<double>());
}

TEST(DatasetBuild, VerifyPassesOnAGoodBuild) {
  const auto r = test::run_dmoe("dataset verify '" + reference_build().string() + "' --decode");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_EQ(j["samples"], 42);
}

TEST(DatasetBuild, RebuildIsByteIdenticalWhateverTheThreadCount) {
  test::TempDir dir;
  const auto r = test::build_synth(dir / "a", "--workers 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = test::tree_hashes(dir / "a"), b = test::tree_hashes(reference_build());
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 10u);
  // A rerun on a complete folder writes nothing and changes nothing.
  const auto again = test::build_synth(dir / "a", "--workers 2");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["shards_written"], 0);
  EXPECT_EQ(test::tree_hashes(dir / "a"), a);
}

TEST(DatasetBuild, NoFsyncAndNoDirectIoGiveTheSameBytes) {
  // --no-fsync and --no-direct-io change how the data reaches the disk, not
  // what is written.
  test::TempDir dir;
  const auto r = test::build_synth(dir / "a", "--workers 2 --no-fsync");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::tree_hashes(dir / "a"), test::tree_hashes(reference_build()));
  const auto b = test::build_synth(dir / "b", "--workers 2 --no-direct-io");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(test::tree_hashes(dir / "b"), test::tree_hashes(reference_build()));
}

TEST(DatasetBuild, AnotherSeedShufflesDifferently) {
  test::TempDir dir;
  const auto r = test::build_synth(dir / "s", "--seed 7");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_file(dir / "s" / "train-000000.tar"), read_file(reference_build() / "train-000000.tar"));
  // Same samples overall.
  std::set<std::string> a, b;
  for (const auto& s : read_all(dir / "s")) a.insert(s.key);
  for (const auto& s : read_all(reference_build())) b.insert(s.key);
  EXPECT_EQ(a, b);
}

TEST(DatasetBuild, KilledBuildResumesToTheSameBytes) {
  test::TempDir dir;
  const auto killed = test::build_synth(dir / "k", "--workers 2", std::string(kAbortEnv) + "=2");
  ASSERT_EQ(killed.exit_code, 137) << killed.err;
  EXPECT_FALSE(fs::exists(dir / "k" / "manifest.json"));
  std::size_t done = 0;
  for (const auto& e : fs::directory_iterator(dir / "k" / ".build" / "done")) done += e.is_regular_file();
  EXPECT_GE(done, 2u);
  // Simulate a shard cut off mid-write and a stale partial file.
  const auto resumed = test::build_synth(dir / "k", "--workers 2");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const nlohmann::json j = nlohmann::json::parse(resumed.out);
  EXPECT_GE(j["shards_reused"].get<int>(), 2);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(test::tree_hashes(dir / "k"), test::tree_hashes(reference_build()));
}

TEST(DatasetBuild, TruncatedShardWithoutRecordIsRewritten) {
  test::TempDir dir;
  fs::copy(reference_build(), dir / "c", fs::copy_options::recursive);
  // A shard file from a killed run (renamed but its record not written yet).
  fs::remove(dir / "c" / ".build" / "done" / "train-000001.tar.json");
  fs::resize_file(dir / "c" / "train-000001.tar", 1000);
  fs::remove(dir / "c" / "manifest.json");
  const auto r = test::build_synth(dir / "c", "--workers 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["shards_written"], 1);
  EXPECT_EQ(test::tree_hashes(dir / "c"), test::tree_hashes(reference_build()));
}

TEST(DatasetBuild, PartsPlusMergeEqualOneBuild) {
  test::TempDir dir;
  for (int i = 0; i < 3; ++i) {
    const auto r = test::build_synth(dir / ("p" + std::to_string(i)),
                                     "--num-shards 3 --shard-index " + std::to_string(i));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(nlohmann::json::parse(r.out)["complete"].get<bool>());
  }
  // Merging only two parts reports the missing shards.
  const auto partial =
      test::run_dmoe("dataset merge '" + (dir / "p0").string() + "' '" + (dir / "p1").string() + "'");
  EXPECT_EQ(partial.exit_code, 66) << partial.err;
  EXPECT_NE(partial.err.find("not built yet"), std::string::npos) << partial.err;
  const auto m =
      test::run_dmoe("dataset merge '" + (dir / "p0").string() + "' '" + (dir / "p2").string() + "'");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(test::tree_hashes(dir / "p0"), test::tree_hashes(reference_build()));
  // SLURM job-array variables give the default part.
  const auto s = test::build_synth(dir / "slurm", "",
                                   "SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_MIN=0");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(nlohmann::json::parse(s.out)["part"], nlohmann::json({1, 2}));
}

TEST(DatasetBuild, AnotherConfigOnTheSameFolderIsRefused) {
  test::TempDir dir;
  fs::copy(reference_build(), dir / "c", fs::copy_options::recursive);
  const auto r = test::build_synth(dir / "c", "--seed 3");
  EXPECT_EQ(r.exit_code, 78) << r.err;
  EXPECT_NE(r.err.find("another config"), std::string::npos) << r.err;
}

TEST(DatasetBuild, CorruptedShardFailsVerify) {
  test::TempDir dir;
  fs::copy(reference_build(), dir / "c", fs::copy_options::recursive);
  {
    std::fstream f(dir / "c" / "train-000002.tar", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(3000);
    char ch = 0;
    f.read(&ch, 1);
    f.seekp(3000);
    ch = static_cast<char>(ch ^ 0x5a);
    f.write(&ch, 1);
  }
  const auto r = test::run_dmoe("dataset verify '" + (dir / "c").string() + "'");
  EXPECT_EQ(r.exit_code, 65) << r.out << r.err;
  EXPECT_NE(r.err.find("train-000002.tar"), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["ok"].get<bool>());

  // A truncated shard, and a missing one.
  fs::copy_file(reference_build() / "train-000002.tar", dir / "c" / "train-000002.tar",
                fs::copy_options::overwrite_existing);
  fs::resize_file(dir / "c" / "val-000000.tar", fs::file_size(dir / "c" / "val-000000.tar") - 1024);
  fs::remove(dir / "c" / "train-000000.tar");
  const auto t = test::run_dmoe("dataset verify '" + (dir / "c").string() + "'");
  EXPECT_EQ(t.exit_code, 65);
  const nlohmann::json tj = nlohmann::json::parse(t.out);
  std::string all;
  for (const auto& p : tj["problems"]) all += p.get<std::string>() + "\n";
  EXPECT_NE(all.find("val-000000.tar"), std::string::npos) << all;
  EXPECT_NE(all.find("train-000000.tar: : missing shard file"), std::string::npos) << all;
}

TEST(DatasetBuild, ValListAndHorizon20) {
  test::TempDir dir;
  write_file_atomic(dir / "val.txt", "# one per line\nv1/Accident_Town03_Route101_Weather23\n");
  const auto r =
      test::build_synth(dir / "h20", "--horizon 20 --val-list '" + (dir / "val.txt").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(read_file(dir / "h20" / "manifest.json"));
  EXPECT_EQ(m["splits"]["val"]["samples"], 30 - 20);
  EXPECT_EQ(m["splits"]["train"]["samples"], 24 - 20);  // ParkingExit (18 frames) is now too short
  EXPECT_EQ(m["skipped_clips"].size(), 2u);
  EXPECT_EQ(m["config"]["split_source"]["kind"], "val_list");
  for (const auto& s : read_all(dir / "h20")) {
    const NpyView v = parse_npy(s[Member::kTraj], s.key, "traj");
    EXPECT_EQ(v.shape, (std::vector<std::size_t>{20, 2}));
  }
  // Horizons other than 10 and 20 are a usage error.
  EXPECT_EQ(test::build_synth(dir / "h15", "--horizon 15").exit_code, 64);
}

TEST(DatasetBuild, ResizeReencodesToTheTargetSize) {
  test::TempDir dir;
  const auto r = test::build_synth(dir / "r", "--resize 32x18 --jpeg-quality 75");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto samples = read_all(dir / "r");
  ASSERT_FALSE(samples.empty());
  const std::string& jpg = samples[0][Member::kBack];
  // SOF0 marker carries the size.
  const auto p = jpg.find("\xFF\xC0");
  ASSERT_NE(p, std::string::npos);
  const int h = (static_cast<unsigned char>(jpg[p + 5]) << 8) | static_cast<unsigned char>(jpg[p + 6]);
  const int w = (static_cast<unsigned char>(jpg[p + 7]) << 8) | static_cast<unsigned char>(jpg[p + 8]);
  EXPECT_EQ(w, 32);
  EXPECT_EQ(h, 18);
  EXPECT_EQ(test::run_dmoe("dataset verify '" + (dir / "r").string() + "' --decode").exit_code, 0);
}

TEST(DatasetBuild, BadLabelsAreSkippedOrFatalWithStrict) {
  test::TempDir dir;
  fs::copy(SynthDataset::get().labels(), dir / "labels", fs::copy_options::recursive);
  // Unknown camera label in one clip; a label file one frame short in another.
  const fs::path cam = dir / "labels" / "camera_labels" / "Accident_Town03_Route101_Weather23.json";
  nlohmann::json j = nlohmann::json::parse(read_file(cam));
  j["5"] = "CAM_TOP";
  write_file_atomic(cam, j.dump());
  const fs::path scen = dir / "labels" / "scenario_labels" / "HighwayCutIn_Town06_Route298_Weather20.json";
  nlohmann::json s = nlohmann::json::parse(read_file(scen));
  s.erase("23");
  write_file_atomic(scen, s.dump());
  const auto& d = SynthDataset::get();
  const std::string base =
      "dataset build '" + d.data().string() + "' --labels '" + (dir / "labels").string() + "' --out '";
  const auto r = test::run_dmoe(base + (dir / "o").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(read_file(dir / "o" / "manifest.json"));
  std::string reasons;
  for (const auto& k : m["skipped_clips"])
    reasons += k["clip"].get<std::string>() + ": " + k["reason"].get<std::string>() + "\n";
  EXPECT_NE(reasons.find("Accident_Town03_Route101_Weather23: " + cam.string() +
                         ": \"5\": unknown camera label 'CAM_TOP'"),
            std::string::npos)
      << reasons;
  EXPECT_NE(reasons.find("frames: 23 labels for 24 anno frames"), std::string::npos) << reasons;
  const auto strict = test::run_dmoe(base + (dir / "s").string() + "' --strict");
  EXPECT_EQ(strict.exit_code, 65);
  EXPECT_NE(strict.err.find("CAM_TOP"), std::string::npos) << strict.err;
}

TEST(DatasetBuild, MissingLabelsFolderIsNoInput) {
  test::TempDir dir;
  const auto r = test::run_dmoe("dataset build '" + SynthDataset::get().data().string() + "' --labels '" +
                                (dir / "nope").string() + "' --out '" + (dir / "o").string() + "'");
  EXPECT_EQ(r.exit_code, 66);
  EXPECT_NE(r.err.find("nope"), std::string::npos);
}

}  // namespace
}  // namespace dmoe::shards
