// The LABELS folder: what `dmoe annotate` writes and every later stage reads
// (annotate/README.md "Outputs"):
//
//   camera_labels/<clip>.json            camera label per anno frame (label_file.h)
//   scenario_labels/<clip>.json          drivemoe7 class per anno frame
//   skill_labels/<scheme>/<clip>.json    one folder per scheme (b2d5: lists of abilities)
//   skill_labels/<scheme>/classes.json   optional: the scheme's class names, id = position
//   provenance/<clip>.jsonl              header line + one line per frame (provenance.h)
//   manifest.json                        the run (manifest.h); manifest.shard-IIIII-of-NNNNN.json per
//   job-array part
//
// Paths are relative to LABELS, '/'-separated. labels_folder.h reads a folder.
#pragma once

#include <string>
#include <string_view>

namespace dmoe::labels {

inline constexpr std::string_view kCameraLabelsDir = "camera_labels";
inline constexpr std::string_view kScenarioLabelsDir = "scenario_labels";
inline constexpr std::string_view kSkillLabelsDir = "skill_labels";
inline constexpr std::string_view kProvenanceDir = "provenance";
inline constexpr std::string_view kClassesFile = "classes.json";
inline constexpr std::string_view kManifestFile = "manifest.json";
inline constexpr std::string_view kLabelFileSuffix = ".json";
inline constexpr std::string_view kProvenanceSuffix = ".jsonl";

std::string camera_label_path(std::string_view clip);    // camera_labels/<clip>.json
std::string scenario_label_path(std::string_view clip);  // scenario_labels/<clip>.json
std::string skill_label_dir(std::string_view scheme);    // skill_labels/<scheme>
std::string skill_label_path(std::string_view scheme, std::string_view clip);
std::string provenance_path(std::string_view clip);  // provenance/<clip>.jsonl

// manifest.shard-00001-of-00003.json; whether a file name is one.
std::string shard_manifest_name(int index, int count);
bool is_shard_manifest_name(std::string_view file_name);

// Scheme folder names use [A-Za-z0-9_-] only.
bool valid_scheme_name(std::string_view name);

}  // namespace dmoe::labels
