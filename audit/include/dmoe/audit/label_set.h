// A LABELS folder (dmoe/labels/layout.h), read for an audit with
// labels::LabelsFolder: the heads the audit knows ("camera"; "drivemoe7";
// "b2d5" (multi-label), "drivemoe6", "scenario13", "scenario44"), the
// provenance files and manifest.json; or a flat folder of camera label files
// (the upstream release, ../shared/fixtures/drivemoe-camera-labels/). A file
// that cannot be read is recorded with its error (an integrity finding), not
// thrown.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/labels/manifest.h"

namespace dmoe::audit {

// One label head: a folder of per-clip label files (labels::LabelHead).
struct HeadSpec {
  std::string name;                  // "camera", "drivemoe7", "b2d5", ...
  bool multi_label = false;          // b2d5: each frame maps to a list of classes
  bool per_frame = false;            // camera, drivemoe7 (the route-level schemes repeat one class)
  std::vector<std::string> classes;  // vocabulary in id order (rules' names)
};
// The six heads, in audit_head_names() order.
const std::vector<HeadSpec>& head_specs();
const HeadSpec* find_head(std::string_view name);

// A frame's value: the class id (single-label) or the bit mask of class ids
// (multi-label); kInvalidCode for a value outside the head's classes.
inline constexpr std::uint16_t kInvalidCode = 0xFFFF;
// "CAM_BACK_LEFT"; multi-label: labels::multi_label_key of the classes.
std::string code_name(const HeadSpec& head, std::uint16_t code);

struct HeadFile {
  std::vector<std::uint16_t> codes;            // one per frame
  std::map<std::string, std::size_t> invalid;  // values outside the classes -> frames
  std::string error;                           // non-empty: the file could not be read (codes empty)
};

// One provenance line, reduced to what the audit uses.
struct ProvFrame {
  std::uint8_t winner = 0;     // rules::RuleId of the label (0 = none: the NULL default)
  std::uint8_t fired = 0;      // bit k: rules::kAllRules[k] fired on this frame
  std::uint8_t smoothing = 0;  // 0 none, 1 hold, 2 fill_gap, 3 min_run, 4 other
  std::uint8_t label = 0xFF;   // labels::CameraLabel after smoothing, 0xFF unknown
  std::uint8_t raw = 0xFF;     // before smoothing
};
inline constexpr std::array<const char*, 5> kSmoothingNames = {"", "hold", "fill_gap", "min_run", "other"};

struct ClipProvenance {
  std::string error;  // non-empty: the file (or a line of it) could not be read
  std::string config_hash, tool_version;
  std::vector<ProvFrame> frames;
  // Reason codes of the rules that did not fire (rules::kAllRules order) -> frames.
  std::array<std::map<std::string, std::size_t>, 4> reasons;
};

struct LabelSet {
  std::filesystem::path root;
  bool flat = false;                         // a flat folder of camera label files
  std::optional<labels::Manifest> manifest;  // manifest.json when present
  std::string manifest_sha256;
  std::vector<std::string> heads;                                // heads with a folder, head_specs() order
  std::map<std::string, std::map<std::string, HeadFile>> files;  // head -> clip -> file
  std::map<std::string, ClipProvenance> provenance;              // clip -> provenance
  std::string labels_sha256;      // sha256 over "<relative path>\t<sha256 of the file>\n", sorted
  std::string provenance_sha256;  // the same over provenance/*.jsonl
  std::size_t label_files = 0;

  bool has_head(std::string_view head) const;
  const HeadFile* find(std::string_view head, std::string_view clip) const;
};

struct LabelSetOptions {
  int workers = 0;         // 0: hardware concurrency
  bool provenance = true;  // read provenance/*.jsonl
};

// Error(kNoInput) when `root` is no directory or holds no label folder and
// no *.json; Error(kDataErr, manifest.json, field) for a manifest of another
// shape (labels::parse_manifest).
LabelSet load_label_set(const std::filesystem::path& root, const LabelSetOptions& options = {});

}  // namespace dmoe::audit
