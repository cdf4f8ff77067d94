// Unit tests of the audit's building blocks: the config, the statistics, the
// label-set reader and the SVG/HTML helpers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "dmoe/audit/audit_config.h"
#include "dmoe/audit/html_report.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/audit/label_stats.h"
#include "dmoe/audit/pictures.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/dataset/anno_reader.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using namespace dmoe::audit;

fs::path shipped() { return fs::path(DMOE_SOURCE_DIR) / "audit/config/audit_v1.yaml"; }

void expect_config_error(const std::string& yaml, const std::string& key) {
  try {
    parse_audit_config(yaml, "t.yaml");
    FAIL() << "no error for " << key;
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kConfig) << e.what();
    EXPECT_EQ(e.file(), "t.yaml");
    EXPECT_EQ(e.field(), key) << e.what();
  }
}

TEST(AuditConfig, ShippedFileEqualsBuiltInDefaults) {
  const AuditConfig file = load_audit_config(shipped());
  EXPECT_EQ(to_json(file).dump(), to_json(AuditConfig{}).dump());
  EXPECT_EQ(config_hash(file), config_hash(AuditConfig{}));
  EXPECT_EQ(config_hash(file).size(), 64u);
  EXPECT_EQ(file.thresholds.min_kappa_truth, std::nullopt);
  ASSERT_TRUE(file.thresholds.max_flip_rate.has_value());
  EXPECT_DOUBLE_EQ(*file.thresholds.max_flip_rate, 0.05);
}

TEST(AuditConfig, UnknownKeysAndBadValuesNameTheKey) {
  expect_config_error("thresholds:\n  max_flip_rat: 0.1\n", "thresholds.max_flip_rat");
  expect_config_error("colour: red\n", "colour");
  expect_config_error("thresholds:\n  min_kappa_against: high\n", "thresholds.min_kappa_against");
  expect_config_error("thresholds:\n  max_flip_rate: 1.5\n", "thresholds.max_flip_rate");
  expect_config_error("thresholds:\n  heads: [camera, nonsense]\n", "thresholds.heads[1]");
  expect_config_error("temporal:\n  short_segment_frames: 0\n", "temporal.short_segment_frames");
  expect_config_error("truth:\n  front_view_label: CAM_SIDE\n", "truth.front_view_label");
  expect_config_error("schema_version: 2\n", "schema_version");
  expect_config_error("pictures: [1, 2]\n", "pictures");
  expect_config_error("thresholds: {max_flip_rate: [0.1]}\n", "thresholds.max_flip_rate");
}

TEST(AuditConfig, NullDisablesAThresholdAndMissingFileIs66) {
  const AuditConfig c =
      parse_audit_config("thresholds:\n  max_flip_rate: null\n  min_kappa_truth: 0.5\n", "t");
  EXPECT_FALSE(c.thresholds.max_flip_rate.has_value());
  ASSERT_TRUE(c.thresholds.min_kappa_truth.has_value());
  EXPECT_DOUBLE_EQ(*c.thresholds.min_kappa_truth, 0.5);
  EXPECT_NE(config_hash(c), config_hash(AuditConfig{}));
  try {
    load_audit_config("/nonexistent/audit.yaml");
    FAIL();
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kNoInput);
  }
}

TEST(AuditStats, EntropyAndBalancedWeights) {
  const std::vector<std::uint64_t> uniform = {5, 5, 5, 5}, one = {0, 9, 0}, two = {10, 30, 0};
  EXPECT_NEAR(normalized_entropy(uniform), 1.0, 1e-12);
  EXPECT_NEAR(normalized_entropy(one), 0.0, 1e-12);
  // H = -(1/4 ln 1/4 + 3/4 ln 3/4) over ln 3 (three classes, one empty).
  EXPECT_NEAR(normalized_entropy(two), (0.25 * std::log(4.0) + 0.75 * std::log(4.0 / 3.0)) / std::log(3.0),
              1e-12);
  // sklearn "balanced": n / (k * count), k = classes present.
  const auto w = balanced_class_weights(two);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR(*w[0], 40.0 / (2 * 10), 1e-12);
  EXPECT_NEAR(*w[1], 40.0 / (2 * 30), 1e-12);
  EXPECT_FALSE(w[2].has_value());
}

TEST(AuditStats, CohensKappaMatchesSklearnsExample) {
  // sklearn's docs: cohen_kappa_score([2, 0, 2, 2, 0, 1], [0, 0, 2, 2, 0, 2]) = 0.4285714...
  const int a[] = {2, 0, 2, 2, 0, 1}, b[] = {0, 0, 2, 2, 0, 2};
  Confusion m(3);
  for (int i = 0; i < 6; ++i) m.add(static_cast<std::size_t>(a[i]), static_cast<std::size_t>(b[i]));
  EXPECT_EQ(m.total(), 6u);
  EXPECT_EQ(m.agree(), 4u);
  EXPECT_NEAR(*m.raw_agreement(), 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(*m.kappa(), 0.42857142857142855, 1e-12);
  Confusion same(2);
  same.add(1, 1, 10);
  EXPECT_FALSE(same.kappa().has_value());  // one class on both sides: undefined
  EXPECT_FALSE(Confusion(2).raw_agreement().has_value());
}

TEST(AuditStats, SegmentsFlipsAndIsolatedRuns) {
  //                                     0  1  2  3  4  5  6  7  8  9 10 11 12
  const std::vector<std::uint16_t> c = {0, 0, 0, 1, 0, 0, 0, 2, 2, 0, 0, 0, 3};
  std::vector<Segment> iso;
  const TemporalStats t = temporal_stats(c, 2, &iso);
  EXPECT_EQ(t.frames, 13u);
  EXPECT_EQ(t.transitions, 12u);
  EXPECT_EQ(t.flips, 5u);
  EXPECT_EQ(t.segments, 6u);
  EXPECT_EQ(t.isolated_segments, 2u);  // the 1 at 3 and the 2 2 at 7-8
  EXPECT_EQ(t.isolated_frames, 3u);
  EXPECT_EQ(t.border_short_segments, 1u);  // the 3 at the end
  ASSERT_EQ(iso.size(), 2u);
  EXPECT_EQ(iso[0].first, 3u);
  EXPECT_EQ(iso[1].first, 7u);
  EXPECT_EQ(iso[1].length, 2u);
  const std::vector<std::uint16_t> flat(5, 4);
  EXPECT_EQ(temporal_stats(flat, 2).flips, 0u);
  EXPECT_EQ(temporal_stats(flat, 2).border_short_segments, 0u);
  EXPECT_EQ(segment_bucket(1), 0u);
  EXPECT_EQ(segment_bucket(7), 3u);
  EXPECT_EQ(segment_bucket(500), 7u);
}

TEST(AuditStats, SeededShuffleIsADeterministicPermutation) {
  std::vector<std::size_t> a(50), b;
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = i;
  b = a;
  std::vector<std::size_t> c = a;
  seeded_shuffle(a, 7);
  seeded_shuffle(b, 7);
  seeded_shuffle(c, 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(std::set<std::size_t>(a.begin(), a.end()).size(), 50u);
}

TEST(AuditLabelSet, ReadsHeadsRecordsBadFilesAndFlatFolders) {
  dmoe::test::TempDir dir;
  const fs::path L = dir / "labels";
  fs::create_directories(L / "camera_labels");
  fs::create_directories(L / "skill_labels/b2d5");
  dmoe::write_file_atomic(
      L / "camera_labels/A_Town01_Route1_Weather1.json",
      "{\n    \"0\": \"NULL\",\n    \"1\": \"CAM_BACK_LEFT\",\n    \"2\": \"CAM_SIDEWAYS\"\n}");
  dmoe::write_file_atomic(L / "camera_labels/B_Town01_Route2_Weather1.json", "{\"1\": \"NULL\"}");
  dmoe::write_file_atomic(L / "skill_labels/b2d5/A_Town01_Route1_Weather1.json",
                          "{\"0\": [\"Merging\", \"Traffic_Signs\"], \"1\": []}");
  const LabelSet s = load_label_set(L);
  EXPECT_FALSE(s.flat);
  EXPECT_EQ(s.heads, (std::vector<std::string>{"camera", "b2d5"}));
  const HeadFile* a = s.find("camera", "A_Town01_Route1_Weather1");
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->codes.size(), 3u);
  EXPECT_EQ(a->codes[0], 0u);
  EXPECT_EQ(a->codes[1], 4u);  // CAM_BACK_LEFT is class 4 of the camera head
  EXPECT_EQ(a->codes[2], kInvalidCode);
  EXPECT_EQ(a->invalid.at("CAM_SIDEWAYS"), 1u);
  const HeadFile* b = s.find("camera", "B_Town01_Route2_Weather1");
  ASSERT_NE(b, nullptr);
  EXPECT_NE(b->error.find("\"1\": frame index outside 0..0"), std::string::npos) << b->error;
  const HeadFile* m = s.find("b2d5", "A_Town01_Route1_Weather1");
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->codes.size(), 2u);
  EXPECT_EQ(code_name(*find_head("b2d5"), m->codes[0]), "Merging+Traffic_Signs");
  EXPECT_EQ(code_name(*find_head("b2d5"), m->codes[1]), "NONE");  // labels::multi_label_key
  EXPECT_EQ(s.labels_sha256.size(), 64u);

  // The upstream release: a flat folder of camera label files.
  const LabelSet up = load_label_set(dmoe::test::fixture("drivemoe-camera-labels"));
  EXPECT_TRUE(up.flat);
  EXPECT_GE(up.files.at("camera").size(), 80u);
  for (const auto& [clip, f] : up.files.at("camera")) EXPECT_TRUE(f.error.empty()) << clip << ": " << f.error;

  try {
    load_label_set(dir / "nothing");
    FAIL();
  } catch (const dmoe::Error& e) {
    EXPECT_EQ(e.code(), dmoe::ExitCode::kNoInput);
  }
}

TEST(AuditHtml, SvgChartsAndEscaping) {
  const std::string bars = svg_bar_chart({"NULL", "CAM_<X>"}, {10, 5}, "t & u");
  EXPECT_EQ(bars.rfind("<svg", 0), 0u);
  EXPECT_NE(bars.find("CAM_&lt;X&gt;"), std::string::npos);
  EXPECT_NE(bars.find("t &amp; u"), std::string::npos);
  EXPECT_EQ(std::count(bars.begin(), bars.end(), '<') - std::count(bars.begin(), bars.end(), '>'), 0);
  const std::string conf = svg_confusion({"A", "B"}, {{3, 1}, {0, 4}}, "c", "labels", "ref");
  std::size_t rects = 0;
  for (std::size_t p = conf.find("<rect"); p != std::string::npos; p = conf.find("<rect", p + 1)) ++rects;
  EXPECT_EQ(rects, 4u);
  EXPECT_NE(conf.find(">3<"), std::string::npos);
  EXPECT_EQ(base64_encode("Man"), "TWFu");
  EXPECT_EQ(base64_encode("Ma"), "TWE=");
  EXPECT_EQ(base64_encode("M"), "TQ==");
  EXPECT_EQ(base64_encode(""), "");
}

}  // namespace

namespace {

TEST(AuditPictures, BevAndContactSheetOfTheRealFrame) {
  const dmoe::dataset::AnnoFrame f = dmoe::dataset::read_anno_frame(dmoe::test::real_frame_json());
  std::vector<dmoe::dataset::Vec3> future;
  for (int k = 1; k <= 20; ++k) future.push_back(f.ego().location + dmoe::dataset::Vec3(0.5 * k, 0, 0));
  const std::vector<ViewMark> marks = {{"labels", "CAM_BACK_LEFT"}, {"truth", "CAM_FRONT"}};
  BevOptions o;
  const cv::Mat bev = draw_bev(f, future, nullptr, marks, o, "real frame");
  ASSERT_EQ(bev.rows, o.pixels);
  ASSERT_EQ(bev.cols, o.pixels);
  // The wedge of the labelled camera is drawn in the labels' colour (orange), behind-left of the ego.
  const cv::Scalar orange = mark_colour("labels");
  std::size_t left_back = 0, right_front = 0;
  for (int y = 0; y < bev.rows; ++y)
    for (int x = 0; x < bev.cols; ++x) {
      const cv::Vec3b p = bev.at<cv::Vec3b>(y, x);
      if (p[0] != orange[0] || p[1] != orange[1] || p[2] != orange[2]) continue;
      if (x < bev.cols / 2 && y > bev.rows / 2) ++left_back;
      if (x > bev.cols / 2 && y < bev.rows / 2) ++right_front;
    }
  EXPECT_GT(left_back, 50u);
  EXPECT_EQ(right_front, 0u);

  dmoe::test::TempDir dir;
  dmoe::dataset::Clip clip;
  clip.path = dir.path();
  const cv::Mat sheet = contact_sheet(clip, 0, marks, 160, "no images");
  EXPECT_EQ(sheet.cols, 3 * 160);
  EXPECT_EQ(sheet.rows, 2 * 90 + 26);
  // Grey "missing image" tiles, an orange outline around CAM_BACK_LEFT (bottom-left tile).
  const cv::Vec3b edge = sheet.at<cv::Vec3b>(90 + 3, 40);
  EXPECT_EQ(edge, cv::Vec3b(static_cast<uchar>(orange[0]), static_cast<uchar>(orange[1]),
                            static_cast<uchar>(orange[2])));
}

}  // namespace
