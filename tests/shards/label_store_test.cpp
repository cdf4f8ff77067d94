// DriveMoE label files (drivemoe-implementation.md §2.1, §3.1): the real
// upstream camera-label fixtures, id mappings, scheme discovery, errors.
#include <gtest/gtest.h>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/shards/label_store.h"
#include "test_support.h"

namespace dmoe::shards {
namespace {
namespace fs = std::filesystem;

TEST(Labels, CameraIdMappingNullIsBack) {
  EXPECT_EQ(camera_id_of_code(*camera_label_code("NULL")), 2);
  EXPECT_EQ(camera_id_of_code(*camera_label_code("CAM_FRONT_LEFT")), 0);
  EXPECT_EQ(camera_id_of_code(*camera_label_code("CAM_FRONT_RIGHT")), 1);
  EXPECT_EQ(camera_id_of_code(*camera_label_code("CAM_BACK")), 2);
  EXPECT_EQ(camera_id_of_code(*camera_label_code("CAM_BACK_LEFT")), 3);
  EXPECT_EQ(camera_id_of_code(*camera_label_code("CAM_BACK_RIGHT")), 4);
  EXPECT_FALSE(camera_label_code("CAM_FRONT"));
}

TEST(Labels, DriveMoe7TableWithAliases) {
  EXPECT_EQ(drivemoe7_id("MERGING_JUNCTION"), 0);
  EXPECT_EQ(drivemoe7_id("PARKING_EXIT"), 1);
  EXPECT_EQ(drivemoe7_id("OVERTAKING"), 2);
  EXPECT_EQ(drivemoe7_id("EMERGENCY_BRAKE"), 3);
  EXPECT_EQ(drivemoe7_id("GIVEWAY_HIGHWAY"), 4);
  EXPECT_EQ(drivemoe7_id("TRAFFIC_LIGHT"), 5);  // the code's mapping (§3.1 "Contradiction")
  EXPECT_EQ(drivemoe7_id("NORMAL"), 6);
  EXPECT_FALSE(drivemoe7_id("normal"));
}

TEST(Labels, RealUpstreamCameraLabelFilesParse) {
  std::size_t files = 0, frames = 0, back_left = 0;
  for (const auto& e : fs::directory_iterator(test::fixture("drivemoe-camera-labels"))) {
    if (e.path().extension() != ".json") continue;
    const auto v = read_label_file(e.path(), -1);
    ++files;
    frames += v.size();
    for (const std::string& s : v) {
      ASSERT_TRUE(camera_label_code(s)) << e.path() << " " << s;
      back_left += s == "CAM_BACK_LEFT";
    }
  }
  EXPECT_EQ(files, 86u);
  EXPECT_EQ(frames, 20846u);
  EXPECT_EQ(back_left, 1480u);
  // drivemoe-implementation.md §2.3: Accident_Town03_Route101 is BL for frames 38-89.
  const auto a = read_label_file(test::fixture("drivemoe-camera-labels/Accident_Town03_Route101_Weather23.json"), -1);
  EXPECT_EQ(a[38], "CAM_BACK_LEFT");
  EXPECT_EQ(a[89], "CAM_BACK_LEFT");
  EXPECT_EQ(a[37], "NULL");
}

TEST(Labels, MultiLabelFramesReadAsJoinedClasses) {
  // b2d5 as `dmoe annotate` writes it: a list of abilities per frame.
  test::TempDir dir;
  const fs::path f = dir / "b2d5.json";
  write_file_atomic(f, R"({"0": ["Merging", "Traffic_Signs"], "1": [], "2": "Overtaking"})");
  const auto v = read_label_file(f, 3);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], "Merging+Traffic_Signs");
  EXPECT_EQ(v[1], "NONE");
  EXPECT_EQ(v[2], "Overtaking");
  write_file_atomic(f, R"({"0": ["Merging", 3]})");
  try {
    read_label_file(f, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "\"0\"[1]");
  }
}

TEST(Labels, SchemesAreDiscoveredAndLoaded) {
  test::TempDir dir;
  const fs::path L = dir / "labels";
  write_file_atomic(L / "camera_labels" / "C.json", R"({"0": "NULL", "1": "CAM_BACK_RIGHT", "2": "CAM_FRONT_LEFT"})");
  write_file_atomic(L / "scenario_labels" / "C.json", R"({"2": "NORMAL", "0": "MERGING_HIGHWAY", "1": "TRAFFIC_LIGHT"})");
  write_file_atomic(L / "skill_labels" / "mine" / "classes.json", R"(["b", "a"])");
  write_file_atomic(L / "skill_labels" / "mine" / "C.json", R"({"0": "a", "1": "b", "2": "a"})");
  write_file_atomic(L / "skill_labels" / "auto" / "X.json", R"({"0": "zeta", "1": "alpha"})");
  write_file_atomic(L / "skill_labels" / "drivemoe7" / "C.json", R"({"0": "NORMAL"})");
  const LabelStore s = LabelStore::open(L);
  ASSERT_EQ(s.schemes().size(), 3u);
  EXPECT_EQ(s.schemes()[0].name, "drivemoe7");
  EXPECT_TRUE(s.schemes()[0].required);
  EXPECT_EQ(s.schemes()[1].name, "auto");
  EXPECT_EQ(s.schemes()[1].classes, (std::vector<std::string>{"alpha", "zeta"}));
  EXPECT_EQ(s.schemes()[1].class_source, "sorted labels");
  EXPECT_EQ(s.schemes()[2].name, "mine");
  EXPECT_EQ(s.schemes()[2].classes, (std::vector<std::string>{"b", "a"}));
  ASSERT_EQ(s.notes().size(), 1u);  // skill_labels/drivemoe7 ignored
  const ClipLabels c = s.load("C", 3);
  EXPECT_EQ(c.camera_code, (std::vector<std::uint8_t>{0, 5, 1}));
  EXPECT_EQ(c.skill[0], (std::vector<int>{0, 5, 6}));
  EXPECT_EQ(c.skill[1], (std::vector<int>{-1, -1, -1}));  // no auto/C.json: null
  EXPECT_EQ(c.skill[2], (std::vector<int>{1, 0, 1}));
  EXPECT_EQ(c.raw[0][1], "TRAFFIC_LIGHT");
}

TEST(Labels, ErrorsNameTheFileAndTheField) {
  test::TempDir dir;
  const fs::path L = dir / "labels";
  write_file_atomic(L / "camera_labels" / "A.json", R"({"0": "NULL", "1": "CAM_SIDE"})");
  write_file_atomic(L / "camera_labels" / "B.json", R"({"0": "NULL", "01": "NULL"})");
  write_file_atomic(L / "camera_labels" / "C.json", R"({"0": "NULL", "0": "NULL"})");
  write_file_atomic(L / "camera_labels" / "D.json", R"(["NULL"])");
  write_file_atomic(L / "camera_labels" / "E.json", R"({"0": 3})");
  const LabelStore s = LabelStore::open(L);
  auto err = [&](const std::string& clip, std::size_t n) -> Error {
    try {
      s.load(clip, n);
    } catch (const Error& e) {
      return e;
    }
    return Error(ExitCode::kOk, "", "", "none");
  };
  EXPECT_EQ(err("A", 2).field(), "\"1\"");
  EXPECT_EQ(err("A", 2).file(), (L / "camera_labels" / "A.json").string());
  EXPECT_EQ(err("A", 3).field(), "frames");
  EXPECT_EQ(err("B", 2).field(), "\"01\"");
  EXPECT_NE(std::string(err("C", 2).what()).find("listed twice"), std::string::npos);
  EXPECT_EQ(err("D", 1).code(), ExitCode::kDataErr);
  EXPECT_NE(std::string(err("E", 1).what()).find("expected a label string"), std::string::npos);
  EXPECT_EQ(err("Z", 1).code(), ExitCode::kNoInput);
  EXPECT_THROW(LabelStore::open(dir / "none"), Error);
}

}  // namespace
}  // namespace dmoe::shards
