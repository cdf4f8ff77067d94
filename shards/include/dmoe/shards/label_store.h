// Per-frame labels of the clips, in the upstream DriveMoE layout written by
// `dmoe annotate` (../shared/reference/drivemoe-implementation.md §2.1, §3.1):
//
//   LABELS/camera_labels/<clip>.json           {"0": "NULL", "1": "CAM_BACK_LEFT", …}
//   LABELS/scenario_labels/<clip>.json         {"0": "NORMAL", …}  -> scheme "drivemoe7"
//   LABELS/skill_labels/<scheme>/<clip>.json   {"0": "<class>", …} -> scheme "<scheme>"
//
// Each file maps every anno frame index (decimal string, 0..N-1, each once)
// to one label string; its length must equal the clip's anno frame count
// (DriveMoE's preprocessing raises otherwise).
//
// Schemes. Every folder under skill_labels/ is picked up as a scheme named
// after the folder. Its class ids come from skill_labels/<scheme>/classes.json
// (a JSON array of class names: id = position) when present, else from the
// sorted set of label strings found in the scheme's files (deterministic).
// A scheme named "drivemoe7" uses the §3.1 table (aliases included); when
// scenario_labels/ exists, skill_labels/drivemoe7/ is ignored (noted).
//
// Which files a clip must have: camera_labels/<clip>.json always, and
// scenario_labels/<clip>.json when that folder exists (DriveMoE skips such
// routes; so does the builder, recording why). A missing file of another
// scheme gives that clip id -1 / label null for that scheme.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dmoe::shards {

// Camera label strings in the files (§2.1); index = camera label code.
inline constexpr std::array<std::string_view, 6> kCameraLabels = {
    "NULL", "CAM_FRONT_LEFT", "CAM_FRONT_RIGHT", "CAM_BACK", "CAM_BACK_LEFT", "CAM_BACK_RIGHT"};
// Camera id = index into the 5 candidate views (FL, FR, B, BL, BR); NULL -> 2
// (CAM_BACK), as DM get_cam_id does (§2.1 table).
inline constexpr std::array<std::string_view, 5> kCandidateViews = {
    "CAM_FRONT_LEFT", "CAM_FRONT_RIGHT", "CAM_BACK", "CAM_BACK_LEFT", "CAM_BACK_RIGHT"};
inline constexpr int kNullCameraId = 2;
std::optional<int> camera_label_code(std::string_view label);  // index in kCameraLabels
int camera_id_of_code(int code);                               // 0..4

// The released 7-class skill scheme (§3.1), id = position.
inline constexpr std::string_view kDriveMoe7 = "drivemoe7";
inline constexpr std::array<std::string_view, 7> kDriveMoe7Classes = {
    "MERGING", "PARKING_EXIT", "OVERTAKING", "EMERGENCY_BRAKE", "GIVEWAY", "TRAFFIC_SIGN", "NORMAL"};
// §3.1 table including MERGING_HIGHWAY, MERGING_JUNCTION, GIVEWAY_HIGHWAY, TRAFFIC_LIGHT.
std::optional<int> drivemoe7_id(std::string_view label);

struct SkillScheme {
  std::string name;                  // "drivemoe7" or the skill_labels folder name
  std::filesystem::path folder;      // where its <clip>.json files live
  std::vector<std::string> classes;  // id = position
  bool required = false;             // a clip without a file is skipped
  std::string class_source;          // "drivemoe-implementation.md §3.1", "classes.json", "sorted labels"
  bool drivemoe7_table = false;      // map strings (aliases included) with drivemoe7_id()
  std::optional<int> id_of(std::string_view label) const;
};

struct ClipLabels {
  std::vector<std::uint8_t> camera_code;      // per frame, index into kCameraLabels
  std::vector<std::vector<int>> skill;        // [scheme][frame]: class id, -1 when the scheme has no file
  std::vector<std::vector<std::string>> raw;  // [scheme][frame]: the label string as written ("" when none)
};

class LabelStore {
 public:
  // Error(kNoInput) when LABELS or LABELS/camera_labels is missing;
  // Error(kDataErr, file, field) for a bad classes.json or, while collecting a
  // scheme's classes, a bad label file.
  static LabelStore open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  const std::vector<SkillScheme>& schemes() const { return schemes_; }
  const std::vector<std::string>& notes() const { return notes_; }
  std::filesystem::path camera_file(std::string_view clip) const;

  // One clip's labels for `frame_count` anno frames. Error(kNoInput) for a
  // missing required file, Error(kDataErr, file, "\"<frame>\"" / "frames", …)
  // for bad contents (unknown label, bad key, wrong length).
  ClipLabels load(std::string_view clip, std::size_t frame_count) const;

 private:
  std::filesystem::path root_;
  std::vector<SkillScheme> schemes_;
  std::vector<std::string> notes_;
};

// Reads one label file into per-frame strings (index = frame). A frame whose
// value is a list of labels (multi-label schemes such as b2d5) reads as the
// labels joined with "+" in file order ("NONE" for an empty list).
// `frame_count` < 0 skips the length check.
std::vector<std::string> read_label_file(const std::filesystem::path& file, long long frame_count);

}  // namespace dmoe::shards
