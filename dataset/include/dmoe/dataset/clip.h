// Clip folders on disk (../shared/reference/bench2drive-format.md §1.1):
//   <ClipName>/anno/NNNNN.json.gz          one per frame, NNNNN = f'{frame:05}' from 00000
//   <ClipName>/camera/rgb_{front,front_left,front_right,back,back_left,back_right}/NNNNN.jpg
//   <ClipName>/expert_assessment/NNNNN.npz  written under frame-1: anno k <-> f'{k-1:05}.npz'
//   <ClipName>/lidar/NNNNN.laz, radar/NNNNN.h5
// A data root holds clips directly (root/<Clip>/anno) or one level deeper
// (root/v1/<Clip>/anno, the Zoo layout data/bench2drive/v1/).
//
// Exit codes: a missing clip folder or a missing anno/ folder is
// Error(kNoInput = 66) — there is no input to read; an anno/ folder without
// any frame file is Error(kDataErr = 65) — the input is there but wrong.
// Frame gaps are recorded (strict: Error 65). Missing RGB images are recorded
// (require_images: Error 66 listing the first missing files).
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/dataset/camera.h"
#include "dmoe/dataset/clip_name.h"

namespace dmoe::dataset {

// f'{frame:05}' as Python writes it: 00093, 123456, and -0001 for -1.
std::string frame_stem(long long frame);

struct ClipOpenOptions {
  bool strict = false;          // frame gaps / a first frame other than 00000 -> Error 65
  bool require_images = false;  // a missing rgb image of an anno frame -> Error 66
};

struct FileCoverage {
  std::size_t present = 0;  // anno frames whose file exists
  std::size_t missing = 0;  // anno frames whose file does not
  bool folder = false;      // whether the folder exists at all
};

struct Clip {
  std::filesystem::path path;    // the clip folder
  std::string folder_name;       // last path component
  std::optional<ClipName> name;  // parsed tolerantly from folder_name; nullopt if it is no clip name
  std::string name_error;        // why it did not parse

  std::vector<long long> frames;                  // anno frame indices, ascending
  std::vector<std::filesystem::path> anno_files;  // parallel to frames
  // Indices in [0, last] with no anno file: the count, and the first
  // kMaxRecordedGaps of them (a stray huge frame number cannot blow memory).
  std::size_t missing_frame_count = 0;
  std::vector<long long> missing_frames;
  static constexpr std::size_t kMaxRecordedGaps = 10000;
  std::size_t gz_frames = 0;  // how many anno files are .json.gz (the rest .json)

  // Per camera (kAllCameras order): frames whose NNNNN.jpg is absent.
  std::array<std::vector<long long>, kCameraCount> missing_images;
  std::array<bool, kCameraCount> camera_folder_present{};
  FileCoverage expert_assessment, lidar, radar;

  std::vector<std::string> notes;  // duplicates, stray files, gaps, name notes

  std::size_t frame_count() const { return frames.size(); }
  bool contiguous() const { return missing_frame_count == 0; }

  std::filesystem::path camera_image(long long frame, Camera c) const;
  // anno frame k -> expert_assessment/f'{k-1:05}'.npz (k = 0 -> -0001.npz), §1.4.
  std::filesystem::path expert_assessment_file(long long frame) const;
  std::filesystem::path lidar_file(long long frame) const;
  std::filesystem::path radar_file(long long frame) const;
};

// Clip folders under `root` (root itself if it is a clip; else its children
// with anno/; else its grandchildren with anno/ — e.g. root/v1/<Clip>),
// hidden folders skipped, sorted by path. Error(kNoInput) when root is not a
// directory.
std::vector<std::filesystem::path> discover_clips(const std::filesystem::path& root);

Clip open_clip(const std::filesystem::path& path, const ClipOpenOptions& options = {});

// Summary for `dmoe inspect`: name parts, scenario (canonical type +
// abilities), frame count/range/gaps, per-camera present/missing counts,
// expert_assessment/lidar/radar coverage, notes.
Json json_summary(const Clip& clip);

}  // namespace dmoe::dataset
