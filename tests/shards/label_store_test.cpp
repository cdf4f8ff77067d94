// The builder's view of a LABELS folder (drivemoe-implementation.md §2.1,
// §3.1): scheme discovery, class ids, errors. The label files themselves and
// the vocabulary are tested in tests/labels/.
#include <gtest/gtest.h>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/shards/label_store.h"
#include "test_support.h"

namespace dmoe::shards {
namespace {
namespace fs = std::filesystem;

TEST(Labels, SchemesAreDiscoveredAndLoaded) {
  test::TempDir dir;
  const fs::path L = dir / "labels";
  write_file_atomic(L / "camera_labels" / "C.json",
                    R"({"0": "NULL", "1": "CAM_BACK_RIGHT", "2": "CAM_FRONT_LEFT"})");
  write_file_atomic(L / "scenario_labels" / "C.json",
                    R"({"2": "NORMAL", "0": "MERGING_HIGHWAY", "1": "TRAFFIC_LIGHT"})");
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
  using labels::CameraLabel;
  EXPECT_EQ(c.camera,
            (std::vector<CameraLabel>{CameraLabel::kNull, CameraLabel::kBackRight, CameraLabel::kFrontLeft}));
  EXPECT_EQ(c.skill[0], (std::vector<int>{0, 5, 6}));
  EXPECT_EQ(c.skill[1], (std::vector<int>{-1, -1, -1}));  // no auto/C.json: null
  EXPECT_EQ(c.skill[2], (std::vector<int>{1, 0, 1}));
  EXPECT_EQ(c.raw[0][1], "TRAFFIC_LIGHT");
}

TEST(Labels, MultiLabelSchemesGetOneClassPerCombination) {
  // b2d5 as `dmoe annotate` writes it (no classes.json): the sorted combinations.
  test::TempDir dir;
  const fs::path L = dir / "labels";
  write_file_atomic(L / "camera_labels" / "C.json", R"({"0": "NULL", "1": "NULL", "2": "NULL"})");
  write_file_atomic(L / "skill_labels" / "b2d5" / "C.json",
                    R"({"0": ["Merging", "Traffic_Signs"], "1": [], "2": ["Merging"]})");
  const LabelStore s = LabelStore::open(L);
  ASSERT_EQ(s.schemes().size(), 1u);
  EXPECT_EQ(s.schemes()[0].classes, (std::vector<std::string>{"Merging", "Merging+Traffic_Signs", "NONE"}));
  const ClipLabels c = s.load("C", 3);
  EXPECT_EQ(c.skill[0], (std::vector<int>{1, 2, 0}));
  EXPECT_EQ(c.raw[0][1], "NONE");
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
