// The labels of the clips as the dataset builder uses them: a LABELS folder
// (dmoe/labels/layout.h, read with labels::LabelsFolder) with class ids per
// scheme.
//
// Schemes. Every head but "camera" is a scheme: "drivemoe7" (scenario_labels/,
// or skill_labels/drivemoe7/ without it) uses the §3.1 table, aliases
// included (labels::skill_from_label); any other folder under skill_labels/
// takes its class ids from its classes.json when present, else from the
// sorted set of label strings found in its files (deterministic; a
// multi-label frame counts as its labels::multi_label_key, e.g.
// "Merging+Traffic_Signs", "NONE").
//
// Which files a clip must have: camera_labels/<clip>.json always, and
// scenario_labels/<clip>.json when that folder exists (DriveMoE skips such
// routes; so does the builder, recording why). A missing file of another
// scheme gives that clip id -1 / label null for that scheme. Each file must
// have one label per anno frame (DriveMoE's preprocessing raises otherwise).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/labels/camera_label.h"
#include "dmoe/labels/labels_folder.h"

namespace dmoe::shards {

struct SkillScheme {
  std::string name;                  // "drivemoe7" or the skill_labels folder name
  std::filesystem::path folder;      // where its <clip>.json files live
  std::vector<std::string> classes;  // id = position
  bool required = false;             // a clip without a file is skipped
  std::string class_source;          // "drivemoe-implementation.md §3.1", "classes.json", "sorted labels"
  bool drivemoe7_table = false;      // map strings (aliases included) with labels::skill_from_label()
  std::optional<int> id_of(std::string_view label) const;
};

struct ClipLabels {
  std::vector<labels::CameraLabel> camera;    // per frame
  std::vector<std::vector<int>> skill;        // [scheme][frame]: class id, -1 when the scheme has no file
  std::vector<std::vector<std::string>> raw;  // [scheme][frame]: the label string as written ("" when none)
};

class LabelStore {
 public:
  // Error(kNoInput) when LABELS or LABELS/camera_labels is missing;
  // Error(kDataErr, file, field) for a bad classes.json or, while collecting a
  // scheme's classes, a bad label file.
  static LabelStore open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return folder_.root(); }
  const std::vector<SkillScheme>& schemes() const { return schemes_; }
  const std::vector<std::string>& notes() const { return folder_.notes(); }
  std::filesystem::path camera_file(std::string_view clip) const;

  // One clip's labels for `frame_count` anno frames. Error(kNoInput) for a
  // missing required file, Error(kDataErr, file, "\"<frame>\"" / "frames", …)
  // for bad contents (unknown label, bad key, wrong length).
  ClipLabels load(std::string_view clip, std::size_t frame_count) const;

 private:
  labels::LabelsFolder folder_;
  std::vector<SkillScheme> schemes_;
};

}  // namespace dmoe::shards
