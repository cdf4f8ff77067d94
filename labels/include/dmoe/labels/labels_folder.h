// Reading a LABELS folder (layout.h): which heads it has and where their
// files are. The one reader of the layout; the dataset builder
// (shards/label_store.h) and the audit (audit/label_set.h) build on it.
//
// Heads, in this order:
//   "camera"       camera_labels/
//   "drivemoe7"    scenario_labels/ (skill_labels/drivemoe7/ is then ignored, noted)
//   "<scheme>"     skill_labels/<scheme>/, every folder, sorted by name
// A folder without any head folder but with *.json files other than
// manifest.json is the upstream release layout (flat: one head "camera",
// the folder itself; ../shared/fixtures/drivemoe-camera-labels/).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/labels/skill_classes.h"

namespace dmoe::labels {

struct LabelHead {
  std::string name;    // "camera", "drivemoe7", or the folder name under skill_labels/
  std::string folder;  // relative to LABELS: "camera_labels", "skill_labels/b2d5"; "" when flat
  bool camera = false;
  std::optional<SkillScheme> scheme;  // a known scheme (nullopt: camera, or a folder of another name)
};

class LabelsFolder {
 public:
  // Error(kNoInput) when `root` is no folder; Error(kDataErr, folder,
  // "scheme") for a scheme folder whose name is not valid_scheme_name().
  static LabelsFolder open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  bool flat() const { return flat_; }
  const std::vector<LabelHead>& heads() const { return heads_; }
  const LabelHead* find(std::string_view head) const;
  const std::vector<std::string>& notes() const { return notes_; }

  // A clip's label file of a head (it may not exist).
  std::filesystem::path file(const LabelHead& head, std::string_view clip) const;
  // The clips with a label file of the head (<clip>.json; no dot files, no
  // classes.json), sorted.
  std::vector<std::string> clips(const LabelHead& head) const;
  // skill_labels/<scheme>/classes.json when present: the class names, id =
  // position. Error(kDataErr, file, "[<i>]") for anything but a non-empty
  // array of distinct strings.
  std::optional<std::vector<std::string>> classes(const LabelHead& head) const;

  std::filesystem::path provenance_file(std::string_view clip) const;
  std::vector<std::string> provenance_clips() const;  // with a provenance/<clip>.jsonl, sorted
  std::filesystem::path manifest_file() const;        // manifest.json (it may not exist)

 private:
  std::filesystem::path root_;
  bool flat_ = false;
  std::vector<LabelHead> heads_;
  std::vector<std::string> notes_;
};

}  // namespace dmoe::labels
