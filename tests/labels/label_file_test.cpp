// The upstream DriveMoE label-file format, checked against the 86 real
// camera-label files of ../shared/fixtures/drivemoe-camera-labels/, Python's
// json.dumps, and bad files (each refusal names the file and the field).
#include "dmoe/labels/label_file.h"

#include <gtest/gtest.h>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/labels/camera_label.h"
#include "test_support.h"

namespace dmoe::labels {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> fixture_files() {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(test::fixture("drivemoe-camera-labels")))
    if (e.path().extension() == ".json") v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

TEST(LabelFile, UpstreamFilesRoundTripByteExactly) {
  const auto files = fixture_files();
  ASSERT_EQ(files.size(), 86u);
  std::size_t frames = 0, back_left = 0;
  for (const auto& p : files) {
    const std::string text = read_file(p);
    const std::vector<std::string> labels =
        read_label_file(p, {std::nullopt, LabelValues::kStrings}).strings();
    ASSERT_FALSE(labels.empty()) << p;
    for (const auto& l : labels) {
      ASSERT_TRUE(camera_label_from_name(l).has_value()) << p << " " << l;
      back_left += l == "CAM_BACK_LEFT";
    }
    std::vector<std::string_view> views(labels.begin(), labels.end());
    EXPECT_EQ(format_label_file(views), text) << p.filename();
    frames += labels.size();
  }
  EXPECT_EQ(frames, 20846u);  // SUMMARY.md: total frames of the 86 files
  EXPECT_EQ(back_left, 1480u);
  // drivemoe-implementation.md §2.3: Accident_Town03_Route101 is BL for frames 38-89.
  const LabelFile a =
      read_label_file(test::fixture("drivemoe-camera-labels/Accident_Town03_Route101_Weather23.json"));
  EXPECT_EQ(a.label(38), "CAM_BACK_LEFT");
  EXPECT_EQ(a.label(89), "CAM_BACK_LEFT");
  EXPECT_EQ(a.label(37), "NULL");
}

TEST(LabelFile, MatchesPythonJsonDumpsIndent4) {
  const std::vector<std::string_view> v = {"NULL", "CAM_BACK_LEFT", "CAM_FRONT_RIGHT"};
  const std::vector<std::vector<std::string>> m = {{"Merging", "Traffic_Signs"}, {}, {"Overtaking"}};
  test::TempDir dir;
  const auto r = test::run_python(R"PY(
import json, sys
a = {str(i): s for i, s in enumerate(["NULL", "CAM_BACK_LEFT", "CAM_FRONT_RIGHT"])}
b = {"0": ["Merging", "Traffic_Signs"], "1": [], "2": ["Overtaking"]}
open(sys.argv[1] + "/a.json", "w").write(json.dumps(a, indent=4))
open(sys.argv[1] + "/b.json", "w").write(json.dumps(b, indent=4))
open(sys.argv[1] + "/c.json", "w").write(json.dumps({}, indent=4))
)PY",
                                  dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(format_label_file(v), read_file(dir / "a.json"));
  EXPECT_EQ(format_multi_label_file(m), read_file(dir / "b.json"));
  EXPECT_EQ(format_label_file({}), read_file(dir / "c.json"));
}

TEST(LabelFile, MultiLabelFramesAreListsAndNoneIsEmpty) {
  const std::vector<std::vector<std::string>> m = {{"Merging", "Traffic_Signs"}, {}, {"Overtaking"}};
  const LabelFile f = parse_label_file(format_multi_label_file(m), "b2d5.json", {3, LabelValues::kLists});
  ASSERT_EQ(f.size(), 3u);
  for (std::size_t k = 0; k < m.size(); ++k) {
    EXPECT_TRUE(f.is_list(k));
    EXPECT_EQ(std::vector<std::string>(f.labels(k).begin(), f.labels(k).end()), m[k]);
  }
  // One string per frame where a class name is needed (the shards' b2d5 classes).
  EXPECT_EQ(f.strings(), (std::vector<std::string>{"Merging+Traffic_Signs", "NONE", "Overtaking"}));
  EXPECT_EQ(multi_label_key({}), kNoLabels);
  // Mixed values read with kAny; keys in any order.
  const LabelFile g = parse_label_file(R"({"1": "Overtaking", "0": ["Merging"]})", "x.json");
  EXPECT_TRUE(g.is_list(0));
  EXPECT_FALSE(g.is_list(1));
  EXPECT_EQ(g.label(1), "Overtaking");
  EXPECT_EQ(g.labels(1).size(), 1u);
}

TEST(LabelFile, BadShapesNameTheFileAndTheField) {
  auto field_of = [](const std::string& text, const LabelFileShape& shape = {}) -> std::string {
    try {
      parse_label_file(text, "x.json", shape);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr) << e.what();
      EXPECT_EQ(e.file(), "x.json") << e.what();
      return e.field();
    }
    return "(accepted)";
  };
  EXPECT_EQ(field_of(R"({"0": "NULL", "2": "NULL"})"), "\"2\"");  // outside 0..1
  EXPECT_EQ(field_of(R"({"1": "NULL"})"), "\"1\"");
  EXPECT_EQ(field_of(R"({"0": "NULL", "01": "NULL"})"), "\"01\"");  // no frame index
  EXPECT_EQ(field_of(R"({"0": "NULL", "0": "NULL"})"), "\"0\"");    // listed twice
  EXPECT_EQ(field_of(R"({"0": 3})"), "\"0\"");
  EXPECT_EQ(field_of(R"({"0": ["Merging", 3]})"), "\"0\"[1]");
  EXPECT_EQ(field_of(R"({"0": ["Merging"]})", {std::nullopt, LabelValues::kStrings}), "\"0\"");
  EXPECT_EQ(field_of(R"({"0": "Merging"})", {std::nullopt, LabelValues::kLists}), "\"0\"");
  EXPECT_EQ(field_of(R"({"0": "NULL"})", {2, LabelValues::kAny}), "frames");
  EXPECT_EQ(field_of(R"(["NULL"])"), "<root>");
  EXPECT_THROW(parse_label_file("{\"0\": ", "x.json"), Error);
  EXPECT_TRUE(parse_label_file("{}", "x.json").empty());
  try {
    read_label_file("/nonexistent/x.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
  }
}

}  // namespace
}  // namespace dmoe::labels
