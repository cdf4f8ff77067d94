// The upstream DriveMoE label-file format, checked against the 86 real
// camera-label files of ../shared/fixtures/drivemoe-camera-labels/.
#include "dmoe/rules/label_file.h"

#include <gtest/gtest.h>

#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/rules/rule_types.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> fixture_files() {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(dmoe::test::fixture("drivemoe-camera-labels")))
    if (e.path().extension() == ".json") v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

TEST(LabelFile, UpstreamFilesRoundTripByteExactly) {
  const auto files = fixture_files();
  ASSERT_EQ(files.size(), 86u);
  std::size_t frames = 0;
  for (const auto& p : files) {
    const std::string text = dmoe::read_file(p);
    const std::vector<std::string> labels = dmoe::rules::read_label_file(p);
    ASSERT_FALSE(labels.empty()) << p;
    for (const auto& l : labels)
      ASSERT_TRUE(dmoe::rules::camera_label_from_name(l).has_value()) << p << " " << l;
    std::vector<std::string_view> views(labels.begin(), labels.end());
    EXPECT_EQ(dmoe::rules::format_label_file(views), text) << p.filename();
    frames += labels.size();
  }
  EXPECT_EQ(frames, 20846u);  // SUMMARY.md: total frames of the 86 files
}

TEST(LabelFile, MatchesPythonJsonDumpsIndent4) {
  const std::vector<std::string_view> v = {"NULL", "CAM_BACK_LEFT", "CAM_FRONT_RIGHT"};
  const std::vector<std::vector<std::string>> m = {{"Merging", "Traffic_Signs"}, {}, {"Overtaking"}};
  dmoe::test::TempDir dir;
  const auto r = dmoe::test::run_python(R"PY(
import json, sys
a = {str(i): s for i, s in enumerate(["NULL", "CAM_BACK_LEFT", "CAM_FRONT_RIGHT"])}
b = {"0": ["Merging", "Traffic_Signs"], "1": [], "2": ["Overtaking"]}
open(sys.argv[1] + "/a.json", "w").write(json.dumps(a, indent=4))
open(sys.argv[1] + "/b.json", "w").write(json.dumps(b, indent=4))
open(sys.argv[1] + "/c.json", "w").write(json.dumps({}, indent=4))
)PY",
                                        dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(dmoe::rules::format_label_file(v), dmoe::read_file(dir / "a.json"));
  EXPECT_EQ(dmoe::rules::format_multi_label_file(m), dmoe::read_file(dir / "b.json"));
  EXPECT_EQ(dmoe::rules::format_label_file({}), dmoe::read_file(dir / "c.json"));
}

TEST(LabelFile, BadShapesAreDataErrors) {
  auto expect_bad = [](const std::string& text, const std::string& field) {
    try {
      dmoe::rules::parse_label_file(text, "x.json");
      FAIL() << text;
    } catch (const dmoe::Error& e) {
      EXPECT_EQ(e.code(), dmoe::ExitCode::kDataErr);
      EXPECT_EQ(e.file(), "x.json");
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  expect_bad(R"({"0": "NULL", "2": "NULL"})", "key 2");
  expect_bad(R"({"1": "NULL"})", "key 1");
  expect_bad(R"({"0": 3})", "value of 0");
  expect_bad(R"(["NULL"])", "<root>");
  EXPECT_THROW(dmoe::rules::parse_label_file("{\"0\": ", "x.json"), dmoe::Error);
  EXPECT_TRUE(dmoe::rules::parse_label_file("{}", "x.json").empty());
}

TEST(LabelFile, CameraLabelTrainingIds) {
  using dmoe::rules::CameraLabel;
  EXPECT_EQ(dmoe::rules::camera_training_id(CameraLabel::kFrontLeft), 0);
  EXPECT_EQ(dmoe::rules::camera_training_id(CameraLabel::kFrontRight), 1);
  EXPECT_EQ(dmoe::rules::camera_training_id(CameraLabel::kBack), 2);
  EXPECT_EQ(dmoe::rules::camera_training_id(CameraLabel::kNull), 2);
  EXPECT_EQ(dmoe::rules::camera_training_id(CameraLabel::kBackLeft), 3);
  EXPECT_EQ(dmoe::rules::camera_training_id(CameraLabel::kBackRight), 4);
  for (auto l : dmoe::rules::kAllCameraLabels)
    EXPECT_EQ(dmoe::rules::camera_label_from_name(dmoe::rules::camera_label_name(l)), l);
  EXPECT_FALSE(dmoe::rules::camera_label_from_name("CAM_FRONT").has_value());
}

}  // namespace
