// The records of a LABELS run (annotate/README.md "Manifest"): the clip
// record (written into the clip's provenance header and gathered into the
// manifest) and manifest.json itself, with its writer (`dmoe annotate`,
// `dmoe annotate merge`) and reader (the merge, `dmoe audit`).
//
// JSON: key order as listed here; the manifest is json.dump(2) + "\n" with
// the clips and skipped clips sorted by name and the totals (frames, counts,
// maps, scenarios) computed from the clip records when it is written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dmoe::labels {

inline constexpr std::string_view kManifestFormat = "dmoe-annotate-manifest";
inline constexpr int kManifestVersion = 1;

// name -> count, in the writer's order.
using Counts = std::vector<std::pair<std::string, std::uint64_t>>;

struct ClipMapRecord {
  std::string town;
  std::optional<std::string> file;  // the HD map file; null without one
  std::string status;               // "loaded", "missing", "error", "no_town", …
  std::optional<std::string> error;
  std::uint64_t frames_on_lane = 0;
};

struct ActivePartRecord {
  std::string cls;  // "class": the drivemoe7 class of the active frames
  std::string how;  // "triggers" | "whole_clip" | "none" | "fallback"
  std::optional<std::uint64_t> first, last, trigger_frames;
};

struct ClipRecord {
  std::string clip, scenario;
  std::optional<std::string> scenario_type;  // the canonical XML type; null when unknown
  std::string scenario_status;               // "known" | "unknown" | "no_scenario"
  std::string town;
  std::uint64_t frames = 0;
  std::int64_t first_frame = 0;
  std::uint64_t frame_gaps = 0;
  ClipMapRecord map;
  Counts camera;     // camera label -> frames
  Counts rules;      // "none", each rule -> frames, "smoothed"
  Counts drivemoe7;  // class -> frames
  ActivePartRecord active_part;
  std::uint64_t rig_fallback_frames = 0;
  std::vector<std::string> notes;
};

struct RulesConfigRef {
  std::string name;
  std::int64_t schema_version = 0;
  std::string hash;
  nlohmann::ordered_json values;  // the whole rules config (rules::to_json)
};

struct ShardRef {
  int index = 0, count = 1;
  std::uint64_t clips_total = 0;
};

struct SkippedClip {
  std::string clip, reason;
};

struct Manifest {
  std::string tool_version;
  RulesConfigRef config;
  std::vector<std::string> schemes;  // skill_labels/ schemes, in the run's order
  std::optional<ShardRef> shard;     // a part of a job array
  std::vector<SkippedClip> skipped;
  std::vector<ClipRecord> clips;
};

std::string format_manifest(Manifest m);
// Error(kDataErr, source, field) for text that is no manifest of this format.
Manifest parse_manifest(std::string_view text, const std::string& source);
Manifest read_manifest(const std::filesystem::path& file);  // Error(kNoInput) when missing

}  // namespace dmoe::labels
