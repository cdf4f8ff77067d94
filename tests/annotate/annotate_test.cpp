// `dmoe annotate` end to end on a small data root made from the real anno
// frame: outputs and their formats, a corrupt clip, strict mode, determinism
// across worker counts and shards (byte-identical), resume, merge errors.
#include "dmoe/annotate/annotate.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "../dataset/hd_map_support.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/labels/label_file.h"
#include "dmoe/rules/rule_types.h"
#include "dmoe/rules/skill_schemes.h"
#include "test_support.h"

namespace {

// A single-label file's values, frame by frame.
std::vector<std::string> read_labels(const std::filesystem::path& p) {
  return dmoe::labels::read_label_file(p, {std::nullopt, dmoe::labels::LabelValues::kStrings}).strings();
}

namespace fs = std::filesystem;
using dmoe::annotate::AnnotateOptions;
using Json = nlohmann::ordered_json;

// Clips: frames shifted along the ego heading; one clip with a corrupt frame,
// one with an unknown scenario name; a Town03 HD map in DATA/maps.
const char* kMakeData = R"PY(
import json, gzip, math, os, sys, copy
src, root = sys.argv[1], sys.argv[2]
base = json.load(open(src))
def clip(name, n, corrupt=None, cmd=None):
    d = os.path.join(root, name, 'anno'); os.makedirs(d)
    for k in range(n):
        f = copy.deepcopy(base)
        yaw = math.radians(f['bounding_boxes'][0]['rotation'][2])
        dx, dy = 0.5 * k * math.cos(yaw), 0.5 * k * math.sin(yaw)
        for key in ('location', 'center'):
            f['bounding_boxes'][0][key][0] += dx; f['bounding_boxes'][0][key][1] += dy
        f['x'] += dx; f['y'] += dy
        if cmd is not None and 3 <= k < 7: f['command_near'] = cmd
        p = os.path.join(d, '%05d.json.gz' % k)
        data = gzip.compress(json.dumps(f, indent=4).encode(), 9)
        if corrupt == k: data = data[: len(data) // 2]
        open(p, 'wb').write(data)
clip('Accident_Town03_Route101_Weather23', 10)
clip('ParkingExit_Town12_Route1305_Weather18', 8, cmd=5)
clip('Accident_Town03_Route102_Weather1', 6, corrupt=3)
clip('NotAScenario_Town03_Route7_Weather2', 5)
clip('SignalizedJunctionLeftTurn_Town05_Route232_Weather23', 7, cmd=1)
os.makedirs(os.path.join(root, 'maps'))
)PY";

class AnnotateTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new dmoe::test::TempDir();
    const auto r =
        dmoe::test::run_python(kMakeData, dmoe::test::real_frame_json().string() + " " + data().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Town03 map (the synthetic two-way road of the dataset tests).
    const std::string map_script =
        std::string(dmoe::dataset::testmaps::kMapLib) + "\nsave(sys.argv[1], town())\n";
    const auto m = dmoe::test::run_python(map_script, (data() / "maps/Town03_HD_map.npz").string());
    ASSERT_EQ(m.exit_code, 0) << m.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path data() { return dir_->path() / "data"; }
  static fs::path out(const std::string& name) { return dir_->path() / name; }

  static AnnotateOptions options(const std::string& out_name, int workers = 2) {
    AnnotateOptions o;
    o.data_root = data();
    o.out = out(out_name);
    o.workers = workers;
    o.progress = 0;
    return o;
  }

  static dmoe::test::TempDir* dir_;
};
dmoe::test::TempDir* AnnotateTest::dir_ = nullptr;

// Every file under `root`, relative path -> bytes.
std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) m[fs::relative(e.path(), root).string()] = dmoe::read_file(e.path());
  return m;
}

Json manifest(const fs::path& out) { return Json::parse(dmoe::read_file(out / "manifest.json")); }

TEST_F(AnnotateTest, LabelsGoodClipsAndRecordsTheCorruptOne) {
  const Json s = dmoe::annotate::run_annotate(options("run1"));
  EXPECT_EQ(s["clips_found"], 5);
  EXPECT_EQ(s["clips_labelled"], 4);
  EXPECT_EQ(s["clips_skipped"], 1);
  EXPECT_EQ(s["frames"], 10 + 8 + 5 + 7);
  const fs::path o = out("run1");
  // Upstream-format files, one entry per anno frame.
  const auto cam = read_labels(o / "camera_labels/Accident_Town03_Route101_Weather23.json");
  ASSERT_EQ(cam.size(), 10u);
  for (const auto& l : cam) EXPECT_TRUE(dmoe::labels::camera_label_from_name(l).has_value()) << l;
  const auto sc = read_labels(o / "scenario_labels/ParkingExit_Town12_Route1305_Weather18.json");
  ASSERT_EQ(sc.size(), 8u);
  for (const auto& l : sc) EXPECT_TRUE(l == "PARKING_EXIT" || l == "NORMAL") << l;
  EXPECT_EQ(sc.front(), "PARKING_EXIT");  // clip_start opens its active part
  // The lane-change command frames of the ParkingExit clip (no map for Town12): rear-left.
  const auto pcam = read_labels(o / "camera_labels/ParkingExit_Town12_Route1305_Weather18.json");
  EXPECT_EQ(pcam[3], "CAM_BACK_LEFT");
  EXPECT_EQ(pcam[6], "CAM_BACK_LEFT");
  EXPECT_EQ(pcam[0], "NULL");
  // Skill schemes.
  const auto d6 = read_labels(o / "skill_labels/drivemoe6/Accident_Town03_Route101_Weather23.json");
  EXPECT_EQ(d6, std::vector<std::string>(10, "OVERTAKING"));
  const auto s44 =
      read_labels(o / "skill_labels/scenario44/SignalizedJunctionLeftTurn_Town05_Route232_Weather23.json");
  EXPECT_EQ(s44, std::vector<std::string>(7, "SignalizedJunctionLeftTurn"));
  const Json b2d5 = Json::parse(
      dmoe::read_file(o / "skill_labels/b2d5/SignalizedJunctionLeftTurn_Town05_Route232_Weather23.json"));
  EXPECT_EQ(b2d5["0"], Json::array({"Merging", "Traffic_Signs"}));
  EXPECT_EQ(b2d5.size(), 7u);
  EXPECT_FALSE(fs::exists(o / "skill_labels/drivemoe7"));  // drivemoe7 lives in scenario_labels/
  // Unknown scenario: the fallbacks.
  EXPECT_EQ(read_labels(o / "scenario_labels/NotAScenario_Town03_Route7_Weather2.json"),
            std::vector<std::string>(5, "NORMAL"));
  EXPECT_EQ(read_labels(o / "skill_labels/scenario44/NotAScenario_Town03_Route7_Weather2.json"),
            std::vector<std::string>(5, "UNKNOWN"));
  // The corrupt clip: nothing written, recorded with its reason.
  EXPECT_FALSE(fs::exists(o / "camera_labels/Accident_Town03_Route102_Weather1.json"));
  const Json m = manifest(o);
  ASSERT_EQ(m["skipped"].size(), 1u);
  EXPECT_EQ(m["skipped"][0]["clip"], "Accident_Town03_Route102_Weather1");
  const std::string reason = m["skipped"][0]["reason"];
  EXPECT_NE(reason.find("Accident_Town03_Route102_Weather1/anno/00003.json.gz"), std::string::npos) << reason;
  EXPECT_EQ(reason.find(data().string()), std::string::npos) << "paths are relative to DATA_ROOT: " << reason;
  // Manifest: version, hash, counts, map availability per clip.
  EXPECT_EQ(m["format"], "dmoe-annotate-manifest");
  EXPECT_EQ(m["config"]["hash"], s["config_hash"]);
  EXPECT_EQ(m["config"]["hash"].get<std::string>().size(), 64u);
  EXPECT_EQ(m["frames"], 30);
  std::size_t cam_total = 0;
  for (auto& [k, v] : m["counts"]["camera"].items()) cam_total += v.get<std::size_t>();
  EXPECT_EQ(cam_total, 30u);
  std::size_t skill_total = 0;
  for (auto& [k, v] : m["counts"]["drivemoe7"].items()) skill_total += v.get<std::size_t>();
  EXPECT_EQ(skill_total, 30u);
  std::map<std::string, std::string> map_status;
  for (const Json& c : m["clips"]) map_status[c["clip"]] = c["map"]["status"];
  EXPECT_EQ(map_status["Accident_Town03_Route101_Weather23"], "loaded");
  EXPECT_EQ(map_status["ParkingExit_Town12_Route1305_Weather18"], "missing");
  EXPECT_EQ(m["maps"]["clips_with_map"], 2);
  EXPECT_EQ(m["scenarios"]["unknown"], 1);
  // Provenance: a header with the record, then one line per frame.
  std::ifstream in(o / "provenance/Accident_Town03_Route101_Weather23.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const Json h = Json::parse(line);
  EXPECT_EQ(h["config_hash"], s["config_hash"]);
  EXPECT_EQ(h["record"]["frames"], 10);
  int n = 0;
  while (std::getline(in, line)) {
    const Json f = Json::parse(line);
    EXPECT_EQ(f["i"], n);
    EXPECT_EQ(f["label"], cam[static_cast<std::size_t>(n)]);
    EXPECT_TRUE(f["considered"].contains("lane_change"));
    EXPECT_TRUE(f.contains("rule"));
    ++n;
  }
  EXPECT_EQ(n, 10);
}

TEST_F(AnnotateTest, StrictStopsWithExit65) {
  AnnotateOptions o = options("strict");
  o.strict = true;
  try {
    dmoe::annotate::run_annotate(o);
    FAIL();
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kDataErr);
    // The data root holds two bad clips (a corrupt frame in Route102, an unknown
    // scenario); --strict stops at whichever a worker meets first.
    const std::string what = e.what();
    EXPECT_TRUE(what.find("Route102") != std::string::npos || what.find("NotAScenario") != std::string::npos)
        << what;
    EXPECT_NE(what.find("clip not labelled (--strict)"), std::string::npos) << what;
  }
  const auto r = dmoe::test::run_dmoe("annotate " + data().string() + " --out " + out("strict_cli").string() +
                                      " --strict --no-progress");
  EXPECT_EQ(r.exit_code, 65) << r.err;
}

TEST_F(AnnotateTest, UnknownScenarioIsAnErrorInStrictMode) {
  dmoe::test::TempDir d;
  const auto r = dmoe::test::run_python("import shutil,sys; shutil.copytree(sys.argv[1], sys.argv[2])",
                                        (data() / "NotAScenario_Town03_Route7_Weather2").string() + " " +
                                            (d.path() / "NotAScenario_Town03_Route7_Weather2").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  AnnotateOptions o;
  o.data_root = d.path();
  o.out = d.path() / "out";
  o.progress = 0;
  o.strict = true;
  try {
    dmoe::annotate::run_annotate(o);
    FAIL();
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kDataErr);
    EXPECT_NE(std::string(e.what()).find("unknown scenario type 'NotAScenario'"), std::string::npos)
        << e.what();
  }
}

TEST_F(AnnotateTest, ByteIdenticalAcrossRunsWorkersAndShards) {
  dmoe::annotate::run_annotate(options("det1", 1));
  dmoe::annotate::run_annotate(options("det2", 2));
  const auto a = tree(out("det1")), b = tree(out("det2"));
  ASSERT_GT(a.size(), 20u);
  EXPECT_EQ(a, b);
  // Two shards into one folder, then merge: the same files as the unsharded run.
  for (int i = 0; i < 2; ++i) {
    AnnotateOptions o = options("det3", 1);
    o.num_shards = 2;
    o.shard_index = i;
    const Json s = dmoe::annotate::run_annotate(o);
    EXPECT_LT(s["clips_in_shard"].get<int>(), 5);
  }
  EXPECT_FALSE(fs::exists(out("det3") / "manifest.json"));
  const auto r = dmoe::test::run_dmoe("annotate merge " + out("det3").string() + " --compact");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto c = tree(out("det3"));
  EXPECT_EQ(c.erase("manifest.shard-00000-of-00002.json"), 1u);
  EXPECT_EQ(c.erase("manifest.shard-00001-of-00002.json"), 1u);
  EXPECT_EQ(a, c);
}

TEST_F(AnnotateTest, ResumeSkipsClipsWithTheSameConfigHash) {
  dmoe::annotate::run_annotate(options("resume"));
  const auto before = tree(out("resume"));
  const Json again = dmoe::annotate::run_annotate(options("resume"));
  EXPECT_EQ(again["clips_reused"], 4);
  EXPECT_EQ(tree(out("resume")), before);
  // A label file cut short (e.g. lost before the final sync): that clip is relabelled.
  const fs::path cam = out("resume") / "camera_labels/Accident_Town03_Route101_Weather23.json";
  dmoe::write_file_atomic(cam, dmoe::read_file(cam).substr(0, 40));
  AnnotateOptions each = options("resume");
  each.sync_each_file = true;
  EXPECT_EQ(dmoe::annotate::run_annotate(each)["clips_reused"], 3);
  EXPECT_EQ(tree(out("resume")), before);
  // A different config: everything is relabelled, the manifest has the new hash.
  const fs::path cfg = out("resume_cfg.yaml");
  dmoe::write_file_atomic(cfg, "schema_version: 1\ncamera:\n  smoothing:\n    fill_gap_frames: 5\n");
  AnnotateOptions o = options("resume");
  o.config = cfg;
  const Json changed = dmoe::annotate::run_annotate(o);
  EXPECT_EQ(changed["clips_reused"], 0);
  EXPECT_NE(changed["config_hash"], again["config_hash"]);
  EXPECT_EQ(manifest(out("resume"))["config"]["hash"], changed["config_hash"]);
  // --force relabels even with the same hash.
  o.force = true;
  EXPECT_EQ(dmoe::annotate::run_annotate(o)["clips_reused"], 0);
}

TEST_F(AnnotateTest, ShardDefaultsFromSlurmAndMergeErrors) {
  const fs::path o = out("slurm");
  const auto r = dmoe::test::run_command(
      "SLURM_ARRAY_TASK_COUNT=3 SLURM_ARRAY_TASK_ID=7 SLURM_ARRAY_TASK_MIN=6 " + std::string(DMOE_BINARY) +
      " annotate " + data().string() + " --out " + o.string() + " --no-progress --compact");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(o / "manifest.shard-00001-of-00003.json"));
  const Json s = Json::parse(r.out);
  EXPECT_EQ(s["clips_in_shard"], 2);  // clips 1 and 4 of the sorted five
  const auto m = dmoe::test::run_dmoe("annotate merge " + o.string());
  EXPECT_EQ(m.exit_code, 65);
  EXPECT_NE(m.err.find("missing: 0, 2"), std::string::npos) << m.err;
  const auto none = dmoe::test::run_dmoe("annotate merge " + out("nothing_here").string());
  EXPECT_EQ(none.exit_code, 66);
}

TEST_F(AnnotateTest, BadOptionsAreUsageErrors) {
  EXPECT_EQ(dmoe::test::run_dmoe("annotate " + data().string()).exit_code, 64);  // no --out
  EXPECT_EQ(
      dmoe::test::run_dmoe("annotate " + data().string() + " --out " + out("x").string() + " --schemes b2d6")
          .exit_code,
      64);
  EXPECT_EQ(dmoe::test::run_dmoe("annotate " + data().string() + " --out " + out("x").string() +
                                 " --num-shards 2 --shard-index 2")
                .exit_code,
            64);
  EXPECT_EQ(dmoe::test::run_dmoe("annotate /nonexistent/data --out " + out("x").string()).exit_code, 66);
  dmoe::write_file_atomic(out("bad.yaml"), "schema_version: 1\ncamera:\n  lane:\n    lane_width: -2\n");
  const auto r = dmoe::test::run_dmoe("annotate " + data().string() + " --out " + out("x").string() +
                                      " --config " + out("bad.yaml").string());
  EXPECT_EQ(r.exit_code, 78);
  EXPECT_NE(r.err.find("camera.lane.lane_width"), std::string::npos) << r.err;
}

TEST_F(AnnotateTest, SchemesOptionAndProfile) {
  const fs::path prof = out("profile.json");
  const auto r =
      dmoe::test::run_dmoe("annotate " + data().string() + " --out " + out("schemes").string() +
                           " --schemes drivemoe7,scenario13 --no-progress --profile " + prof.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out("schemes") / "skill_labels/drivemoe7/Accident_Town03_Route101_Weather23.json"));
  EXPECT_TRUE(fs::exists(out("schemes") / "skill_labels/scenario13/Accident_Town03_Route101_Weather23.json"));
  EXPECT_FALSE(fs::exists(out("schemes") / "skill_labels/b2d5"));
  EXPECT_EQ(
      dmoe::read_file(out("schemes") / "skill_labels/drivemoe7/Accident_Town03_Route101_Weather23.json"),
      dmoe::read_file(out("schemes") / "scenario_labels/Accident_Town03_Route101_Weather23.json"));
  const Json p = Json::parse(dmoe::read_file(prof));
  for (const char* k : {"read_s", "inflate_s", "parse_s", "map_s", "rules_s", "write_s"})
    EXPECT_TRUE(p["split_s"].contains(k)) << k;
  EXPECT_EQ(p["frames"], 30);
}

}  // namespace
