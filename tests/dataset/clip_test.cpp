// Clip discovery and clip folder scanning on fake clip folders (bench2drive-format.md §1.1, §1.4).
#include "dmoe/dataset/clip.h"

#include <gtest/gtest.h>

#include <fstream>

#include "dmoe/core/error.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {
namespace fs = std::filesystem;

void touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "x";
}

struct FakeClipOptions {
  int frames = 5;
  bool gz = true;
  bool images = true;
  bool expert = true;
  bool lidar = true;
  bool radar = true;
};

// A clip folder with anno/, the 6 rgb folders, expert_assessment/ (offset -1), lidar/, radar/.
fs::path make_clip(const fs::path& dir, const FakeClipOptions& o = {}) {
  fs::create_directories(dir / "anno");
  for (int k = 0; k < o.frames; ++k) {
    const std::string stem = frame_stem(k);
    touch(dir / "anno" / (stem + (o.gz ? ".json.gz" : ".json")));
    if (o.images)
      for (Camera c : kAllCameras) touch(dir / "camera" / camera_folder(c) / (stem + ".jpg"));
    if (o.expert) touch(dir / "expert_assessment" / (frame_stem(k - 1) + ".npz"));
    if (o.lidar) touch(dir / "lidar" / (stem + ".laz"));
    if (o.radar) touch(dir / "radar" / (stem + ".h5"));
  }
  return dir;
}

template <class Fn>
Error catch_error(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return Error(ExitCode::kOk, "", "", "");
}

TEST(FrameStem, MatchesPythonFormat) {
  EXPECT_EQ(frame_stem(0), "00000");
  EXPECT_EQ(frame_stem(93), "00093");
  EXPECT_EQ(frame_stem(123456), "123456");
  EXPECT_EQ(frame_stem(-1), "-0001");
  EXPECT_EQ(frame_stem(-12345), "-12345");
  const auto py = test::run_python("for k in (0, 93, 123456, -1, -12345): print(f'{k:05}')");
  ASSERT_EQ(py.exit_code, 0) << py.err;
  EXPECT_EQ(py.out, "00000\n00093\n123456\n-0001\n-12345\n");
}

TEST(Clip, OpensACompleteClip) {
  test::TempDir tmp;
  const fs::path dir = make_clip(tmp / "Accident_Town03_Route24816_Weather25");
  const Clip c = open_clip(dir);
  EXPECT_EQ(c.folder_name, "Accident_Town03_Route24816_Weather25");
  ASSERT_TRUE(c.name.has_value());
  EXPECT_EQ(c.name->route_id, "24816");
  EXPECT_EQ(c.frame_count(), 5u);
  EXPECT_EQ(c.frames, (std::vector<long long>{0, 1, 2, 3, 4}));
  EXPECT_EQ(c.anno_files[3], dir / "anno" / "00003.json.gz");
  EXPECT_EQ(c.gz_frames, 5u);
  EXPECT_TRUE(c.contiguous());
  for (std::size_t i = 0; i < kCameraCount; ++i) {
    EXPECT_TRUE(c.camera_folder_present[i]);
    EXPECT_TRUE(c.missing_images[i].empty());
  }
  EXPECT_EQ(c.expert_assessment.present, 5u);
  EXPECT_EQ(c.expert_assessment.missing, 0u);
  EXPECT_EQ(c.lidar.present, 5u);
  EXPECT_EQ(c.radar.present, 5u);
  EXPECT_TRUE(c.notes.empty());

  EXPECT_EQ(c.camera_image(93, Camera::kBackLeft), dir / "camera" / "rgb_back_left" / "00093.jpg");
  EXPECT_EQ(c.expert_assessment_file(0), dir / "expert_assessment" / "-0001.npz");
  EXPECT_EQ(c.expert_assessment_file(93), dir / "expert_assessment" / "00092.npz");
  EXPECT_EQ(c.lidar_file(7), dir / "lidar" / "00007.laz");
  EXPECT_EQ(c.radar_file(7), dir / "radar" / "00007.h5");

  const Json s = json_summary(c);
  EXPECT_EQ(s["kind"], "clip");
  EXPECT_EQ(s["name_parts"]["scenario"], "Accident");
  EXPECT_EQ(s["name_parts"]["town"], "Town03");
  EXPECT_EQ(s["name_parts"]["weather_id"], 25);
  EXPECT_EQ(s["scenario"]["type"], "Accident");
  EXPECT_EQ(s["scenario"]["abilities"], (Json{"Overtaking"}));
  EXPECT_EQ(s["frames"]["count"], 5);
  EXPECT_EQ(s["frames"]["first"], 0);
  EXPECT_EQ(s["frames"]["last"], 4);
  EXPECT_EQ(s["frames"]["contiguous"], true);
  EXPECT_EQ(s["cameras_complete"], 6);
  EXPECT_EQ(s["images_missing"], 0);
  EXPECT_EQ(s["cameras"]["rgb_front"]["present"], 5);
  EXPECT_EQ(s["expert_assessment"]["present"], 5);
  EXPECT_EQ(s["expert_assessment"]["frame_offset"], -1);
}

TEST(Clip, ClipNameAliasesInTheSummary) {
  test::TempDir tmp;
  const Clip c = open_clip(make_clip(tmp / "TJunction_Town06_Route306_Weather20", {.frames = 1}));
  const Json s = json_summary(c);
  EXPECT_EQ(s["scenario"]["name"], "TJunction");
  EXPECT_EQ(s["scenario"]["type"], "T_Junction");
  EXPECT_EQ(s["scenario"]["abilities"], (Json{"Traffic_Signs"}));
  const Clip d = open_clip(make_clip(tmp / "CrossingBicycleFlow_Town12_Route977_Weather15", {.frames = 1}));
  EXPECT_EQ(json_summary(d)["scenario"]["abilities"], (Json{"Merging", "Traffic_Signs"}));
}

TEST(Clip, UnparseableFolderNameIsRecordedNotFatal) {
  test::TempDir tmp;
  const Clip c = open_clip(make_clip(tmp / "my_clip", {.frames = 2}));
  EXPECT_FALSE(c.name.has_value());
  EXPECT_FALSE(c.name_error.empty());
  const Json s = json_summary(c);
  EXPECT_TRUE(s["name_parts"].is_null());
  EXPECT_FALSE(s["name_error"].get<std::string>().empty());
  EXPECT_EQ(s["frames"]["count"], 2);
}

TEST(Clip, UncompressedAnnoAndDuplicates) {
  test::TempDir tmp;
  const fs::path dir = make_clip(tmp / "A_Town01_Route1_Weather1", {.frames = 3, .gz = false});
  touch(dir / "anno" / "00001.json.gz");  // both forms for frame 1
  touch(dir / "anno" / "notes.txt");
  touch(dir / "anno" / "7.json");  // not zero-padded: not a frame
  const Clip c = open_clip(dir);
  EXPECT_EQ(c.frame_count(), 3u);
  EXPECT_EQ(c.gz_frames, 1u);
  EXPECT_EQ(c.anno_files[1], dir / "anno" / "00001.json.gz");
  EXPECT_EQ(c.anno_files[2], dir / "anno" / "00002.json");
  ASSERT_EQ(c.notes.size(), 2u);
  EXPECT_NE(c.notes[0].find("2 file(s) ignored"), std::string::npos) << c.notes[0];
  EXPECT_NE(c.notes[1].find("both"), std::string::npos) << c.notes[1];
  EXPECT_EQ(json_summary(c)["frames"]["json"], 2);
}

TEST(Clip, GapsAreRecordedOrStrictErrors) {
  test::TempDir tmp;
  const fs::path dir = make_clip(tmp / "A_Town01_Route1_Weather1", {.frames = 6});
  fs::remove(dir / "anno" / "00002.json.gz");
  fs::remove(dir / "anno" / "00000.json.gz");
  const Clip c = open_clip(dir);
  EXPECT_EQ(c.frames, (std::vector<long long>{1, 3, 4, 5}));
  EXPECT_FALSE(c.contiguous());
  EXPECT_EQ(c.missing_frame_count, 2u);
  EXPECT_EQ(c.missing_frames, (std::vector<long long>{0, 2}));
  ASSERT_EQ(c.notes.size(), 1u);
  EXPECT_NE(c.notes[0].find("00000, 00002"), std::string::npos) << c.notes[0];
  const Json s = json_summary(c);
  EXPECT_EQ(s["frames"]["missing"], 2);
  EXPECT_EQ(s["frames"]["missing_first"], (Json{"00000", "00002"}));
  EXPECT_EQ(s["frames"]["first"], 1);

  const Error e = catch_error([&] { open_clip(dir, {.strict = true}); });
  EXPECT_EQ(e.code(), ExitCode::kDataErr);
  EXPECT_EQ(e.field(), "frames");
  EXPECT_NE(e.file().find("anno"), std::string::npos);
  EXPECT_NE(e.message().find("00002"), std::string::npos);
}

TEST(Clip, HugeFrameNumberDoesNotExplode) {
  test::TempDir tmp;
  const fs::path dir = make_clip(tmp / "A_Town01_Route1_Weather1", {.frames = 1, .images = false});
  touch(dir / "anno" / "999999999999.json.gz");
  const Clip c = open_clip(dir);
  EXPECT_EQ(c.missing_frame_count, 999999999998u);
  EXPECT_EQ(c.missing_frames.size(), Clip::kMaxRecordedGaps);
}

TEST(Clip, MissingImagesAreCountedOrRequired) {
  test::TempDir tmp;
  const fs::path dir = make_clip(tmp / "A_Town01_Route1_Weather1", {.frames = 4});
  fs::remove(dir / "camera" / "rgb_back" / "00002.jpg");
  fs::remove_all(dir / "camera" / "rgb_front_left");
  const Clip c = open_clip(dir);
  EXPECT_EQ(c.missing_images[static_cast<int>(Camera::kBack)], (std::vector<long long>{2}));
  EXPECT_FALSE(c.camera_folder_present[static_cast<int>(Camera::kFrontLeft)]);
  EXPECT_EQ(c.missing_images[static_cast<int>(Camera::kFrontLeft)].size(), 4u);
  const Json s = json_summary(c);
  EXPECT_EQ(s["cameras_complete"], 4);
  EXPECT_EQ(s["images_missing"], 5);
  EXPECT_EQ(s["cameras"]["rgb_back"]["missing"], 1);
  EXPECT_EQ(s["cameras"]["rgb_back"]["present"], 3);
  EXPECT_EQ(s["cameras"]["rgb_front_left"]["folder"], false);

  const Error e = catch_error([&] { open_clip(dir, {.require_images = true}); });
  EXPECT_EQ(e.code(), ExitCode::kNoInput);
  EXPECT_EQ(e.field(), "camera");
  EXPECT_EQ(e.file(), dir.string());
  EXPECT_NE(e.message().find("5 rgb image(s) missing"), std::string::npos) << e.message();
  EXPECT_NE(e.message().find("camera/rgb_front_left/00000.jpg"), std::string::npos) << e.message();
  EXPECT_NE(e.message().find("camera/rgb_back/00002.jpg"), std::string::npos) << e.message();
}

TEST(Clip, ExpertAssessmentUsesTheMinusOneOffset) {
  test::TempDir tmp;
  // npz files named like anno frames (no offset): -0001 absent, so frame 0 lacks its file,
  // and 00003.npz pairs with no frame of a 3-frame clip.
  const fs::path dir = make_clip(tmp / "A_Town01_Route1_Weather1",
                                 {.frames = 3, .expert = false, .lidar = false, .radar = false});
  for (int k = 0; k <= 3; ++k) touch(dir / "expert_assessment" / (frame_stem(k) + ".npz"));
  const Clip c = open_clip(dir);
  EXPECT_EQ(c.expert_assessment.present, 2u);  // frames 1, 2 -> 00000, 00001
  EXPECT_EQ(c.expert_assessment.missing, 1u);  // frame 0 -> -0001
  EXPECT_FALSE(c.lidar.folder);
  EXPECT_EQ(c.lidar.missing, 3u);
  EXPECT_FALSE(c.radar.folder);
  EXPECT_EQ(json_summary(c)["lidar"]["folder"], false);
}

TEST(Clip, MissingOrEmptyAnnoAndMissingClip) {
  test::TempDir tmp;
  fs::create_directories(tmp / "noanno" / "camera");
  Error e = catch_error([&] { open_clip(tmp / "noanno"); });
  EXPECT_EQ(e.code(), ExitCode::kNoInput);  // 66: no anno/ folder
  EXPECT_EQ(e.field(), "anno");
  EXPECT_EQ(e.file(), (tmp / "noanno").string());

  fs::create_directories(tmp / "empty" / "anno");
  touch(tmp / "empty" / "anno" / "readme.txt");
  e = catch_error([&] { open_clip(tmp / "empty"); });
  EXPECT_EQ(e.code(), ExitCode::kDataErr);  // 65: anno/ without frames
  EXPECT_EQ(e.field(), "anno");

  e = catch_error([&] { open_clip(tmp / "absent"); });
  EXPECT_EQ(e.code(), ExitCode::kNoInput);
  EXPECT_NE(std::string(e.what()).find("absent"), std::string::npos);

  touch(tmp / "file");
  EXPECT_EQ(catch_error([&] { open_clip(tmp / "file"); }).code(), ExitCode::kNoInput);
}

TEST(DiscoverClips, DirectAndNestedSortedDeterministically) {
  test::TempDir tmp;
  const fs::path root = tmp.path();
  make_clip(root / "v1" / "B_Town01_Route2_Weather1", {.frames = 1, .images = false});
  make_clip(root / "v1" / "A_Town01_Route1_Weather1", {.frames = 1, .images = false});
  make_clip(root / "Z_Town01_Route9_Weather1", {.frames = 1, .images = false});
  make_clip(root / "C_Town01_Route3_Weather1", {.frames = 1, .images = false});
  make_clip(root / ".hidden" / "H_Town01_Route1_Weather1", {.frames = 1, .images = false});
  make_clip(root / "a" / "b" / "TooDeep_Town01_Route1_Weather1", {.frames = 1, .images = false});
  fs::create_directories(root / "maps");
  touch(root / "maps" / "Town01_HD_map.npz");
  touch(root / "README.md");

  const auto clips = discover_clips(root);
  const std::vector<fs::path> want = {root / "C_Town01_Route3_Weather1", root / "Z_Town01_Route9_Weather1",
                                      root / "v1" / "A_Town01_Route1_Weather1",
                                      root / "v1" / "B_Town01_Route2_Weather1"};
  EXPECT_EQ(clips, want);
  EXPECT_EQ(discover_clips(root / "v1").size(), 2u);
  // A clip folder given as the root is itself the one clip.
  EXPECT_EQ(discover_clips(root / "C_Town01_Route3_Weather1"),
            (std::vector<fs::path>{root / "C_Town01_Route3_Weather1"}));
  EXPECT_TRUE(discover_clips(root / "maps").empty());
}

TEST(DiscoverClips, MissingRootIsNoInput) {
  test::TempDir tmp;
  const Error e = catch_error([&] { discover_clips(tmp / "nope"); });
  EXPECT_EQ(e.code(), ExitCode::kNoInput);
  EXPECT_NE(e.file().find("nope"), std::string::npos);
}

}  // namespace
}  // namespace dmoe::dataset
