// End-to-end agreement of the camera labels with the synthetic world's truth
// sidecar (`dmoe synth --preset mini --seed 1`, synth/README.md): per scenario
// type, reported on stdout, and asserted (issue 4): at least 95% on the frames
// where the sidecar names a critical view (critical_camera != "NULL"), and
// NULL on at least 95% of plain lane following.
//
// The sidecar's critical_camera follows DriveMoE's camera rules from the
// world's own truth (the maneuver being executed, the true actors); the
// engine must reach it from the Bench2Drive files alone.
//
// Plain lane following: sidecar maneuver lane_follow with no involved actor
// and no actor of the clip's scenario roles within 50 m (a blocked lane ahead,
// an approaching emergency vehicle or a merge partner is not plain driving).
//
// The truth files are read into memory and deleted before annotating, so the
// engine provably labels from the Bench2Drive files alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <set>

#include "dmoe/annotate/annotate.h"
#include "dmoe/core/file_io.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/labels/label_file.h"
#include "dmoe/labels/truth.h"
#include "test_support.h"

namespace {

// A single-label file's values, frame by frame.
std::vector<std::string> read_labels(const std::filesystem::path& p) {
  return dmoe::labels::read_label_file(p, {std::nullopt, dmoe::labels::LabelValues::kStrings}).strings();
}

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

bool names_view(const std::string& cam) { return cam != "NULL"; }

struct Count {
  std::size_t n = 0, ok = 0;
  void add(bool good) { ++n, ok += good ? 1 : 0; }
  double rate() const { return n ? static_cast<double>(ok) / static_cast<double>(n) : 1.0; }
};

TEST(SynthAgreement, CameraLabelsAgreeWithTheTruthSidecar) {
  dmoe::test::TempDir dir;
  const fs::path world = dir / "world", labels = dir / "labels";
  const auto syn = dmoe::test::run_dmoe("synth --out " + world.string() +
                                        " --preset mini --seed 1 --resolution 160x90 --progress never");
  ASSERT_EQ(syn.exit_code, 0) << syn.err;

  std::map<std::string, dmoe::labels::SynthTruth> truth;
  for (const fs::path& clip : dmoe::dataset::discover_clips(world)) {
    const fs::path t = clip / dmoe::labels::kTruthFile;
    ASSERT_TRUE(fs::exists(t)) << t;
    truth[clip.filename().string()] = dmoe::labels::read_truth(t);
    fs::remove(t);
  }
  ASSERT_EQ(truth.size(), 20u);

  dmoe::annotate::AnnotateOptions o;
  o.data_root = world;
  o.out = labels;
  o.progress = 0;
  const Json s = dmoe::annotate::run_annotate(o);
  ASSERT_EQ(s["clips_labelled"], 20) << s.dump();

  std::map<std::string, Count> critical, plain;
  std::map<std::string, Count> by_maneuver;
  Count all_plain, all_critical;
  dmoe::dataset::AnnoReader reader;
  for (const auto& [name, t] : truth) {
    const std::string& scenario = t.scenario;
    const auto cam = read_labels(labels / ("camera_labels/" + name + ".json"));
    const dmoe::dataset::Clip clip = dmoe::dataset::open_clip(world / name);
    ASSERT_EQ(cam.size(), clip.frame_count()) << name;
    std::set<std::string> roles;
    for (const auto& [role, ids] : t.roles) roles.insert(ids.begin(), ids.end());
    for (const dmoe::labels::TruthFrame& e : t.labels) {
      const auto k = static_cast<std::size_t>(e.frame);
      ASSERT_LT(k, cam.size());
      const std::string &want = e.critical_camera, &got = cam[k], &m = e.maneuver;
      if (names_view(want)) {
        critical[scenario].add(got == want);
        all_critical.add(got == want);
        by_maneuver[m].add(got == want);
      }
      if (m == "lane_follow" && e.actors.empty()) {
        const dmoe::dataset::AnnoFrame f = reader.read(clip.anno_files[k]);
        bool near = false;
        for (const auto& b : f.boxes)
          if (b.cls != dmoe::dataset::BoxClass::kEgoVehicle && roles.count(b.id) && b.distance <= 50.0)
            near = true;
        if (!near) {
          plain[scenario].add(got == "NULL");
          all_plain.add(got == "NULL");
        }
      }
    }
  }

  std::printf("\n%-44s %17s %17s\n", "scenario type", "critical view", "plain -> NULL");
  std::set<std::string> types;
  for (const auto& [k, v] : truth) types.insert(v.scenario);
  auto cell = [](const std::map<std::string, Count>& m, const std::string& k) {
    const auto it = m.find(k);
    if (it == m.end() || it->second.n == 0) return std::string("-");
    char buf[64];
    std::snprintf(buf, sizeof buf, "%zu/%zu %5.1f%%", it->second.ok, it->second.n, 100.0 * it->second.rate());
    return std::string(buf);
  };
  for (const auto& ty : types)
    std::printf("%-44s %17s %17s\n", ty.c_str(), cell(critical, ty).c_str(), cell(plain, ty).c_str());
  std::map<std::string, Count> all = {{"ALL", all_critical}}, all_p = {{"ALL", all_plain}};
  std::printf("%-44s %17s %17s\n", "ALL", cell(all, "ALL").c_str(), cell(all_p, "ALL").c_str());
  std::printf("\nper sidecar maneuver (critical frames): agreement\n");
  for (const auto& [m, c] : by_maneuver)
    std::printf("  %-40s %4zu/%-4zu %5.1f%%\n", m.c_str(), c.ok, c.n, 100.0 * c.rate());
  ::testing::Test::RecordProperty("critical_agreement", std::to_string(all_critical.rate()));
  ::testing::Test::RecordProperty("plain_lane_following_null", std::to_string(all_plain.rate()));

  ASSERT_GT(all_critical.n, 600u);
  ASSERT_GT(all_plain.n, 200u);
  EXPECT_GE(all_critical.rate(), 0.95);
  EXPECT_GE(all_plain.rate(), 0.95);
}

}  // namespace
