// The audit's in-memory inputs (private to audit/src).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dmoe/audit/audit_config.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/split_file.h"

namespace dmoe::audit {

struct TruthFrame {
  bool present = false;
  std::uint8_t camera = 0xFF;  // rules::CameraLabel of critical_camera (CAM_FRONT -> front_view_label)
  std::string camera_name;     // as written
  std::string maneuver;
};

// synth_truth.json (synth/README.md), by frame position.
struct ClipTruth {
  std::string error;
  std::string sha;
  std::vector<TruthFrame> frames;
  std::size_t frames_outside = 0;  // entries whose frame is no anno frame of the clip
};

struct ClipInfo {
  std::string name;
  bool in_data = false;
  std::filesystem::path path;
  std::size_t frames = 0;  // anno frames
  std::vector<long long> frame_numbers;
  std::size_t missing_frames = 0;
  std::array<std::size_t, dataset::kCameraCount> missing_images{};
  std::string open_error;
  std::string scenario_type = "?", town = "?", weather = "?";
  std::string split;  // empty without --splits
  std::optional<ClipTruth> truth;
};

// A frame worth a picture.
struct Candidate {
  std::string kind;  // "disagree_against" | "disagree_truth" | "isolated_segment"
  std::string clip;
  std::size_t pos = 0;
  std::string what;
};

struct AuditInputs {
  AuditConfig config;
  LabelSet labels;
  std::optional<LabelSet> against;
  std::optional<dataset::SplitFile> splits;
  std::string splits_sha256;
  bool truth_requested = false;
  std::set<std::string> compare_set;  // truth.compare_maneuvers
  std::vector<ClipInfo> clips;        // data clips and labelled clips, sorted by name
  std::map<std::string, std::size_t> index;
  std::vector<std::string> data_notes;

  const ClipInfo* find(const std::string& name) const;
  ClipInfo* find_mut(const std::string& name);
  void add_clip(ClipInfo c);
  bool labelled(const std::string& clip) const;        // some head of LABELS has a file for it
  bool comparable(const std::string& maneuver) const;  // listed in truth.compare_maneuvers
  bool compared(const TruthFrame& t) const;            // counts for the truth thresholds
};

}  // namespace dmoe::audit
