// provenance/<clip>.jsonl (annotate/README.md "Provenance"): a header line
// (the run's identity, the clip's manifest record, the sizes of the clip's
// outputs: the "done" marker of a resumable run) and one compact JSON line
// per anno frame: which rule decided the camera label, why, what else was
// considered, and the evidence. Written by `dmoe annotate`, read by its
// resume check and by `dmoe audit`.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dmoe/dataset/hd_map.h"
#include "dmoe/labels/manifest.h"

namespace dmoe::labels {

inline constexpr std::string_view kProvenanceFormat = "dmoe-annotate-provenance";
inline constexpr int kProvenanceVersion = 1;

struct ProvenanceHeader {
  std::string clip, tool_version, config_hash;
  std::vector<std::string> schemes;  // skill_labels/ schemes of the run
  ClipRecord record;
  // The clip's label files (relative to LABELS) -> bytes, in write order.
  std::vector<std::pair<std::string, std::uint64_t>> sizes;
  std::uint64_t body_bytes = 0;  // the frame lines after the header line
};

// One line, no '\n'.
std::string format_provenance_header(const ProvenanceHeader& h);
// Error(kDataErr, source, field) for a line that is no header of this format.
ProvenanceHeader parse_provenance_header(std::string_view line, const std::string& source);

// A rule the engine considered on the frame: fired, or why not.
struct RuleConsidered {
  std::string_view rule;
  bool fired = false;
  std::string_view reason;  // written "fired:<reason>" when fired
};

struct ProvenanceEvidence {
  std::string_view actor;  // "" none
  std::optional<double> distance;
  std::optional<std::array<double, 2>> ego_xy;
  std::optional<double> bearing;
  std::optional<dataset::LaneKey> target_lane;
  std::optional<std::array<double, 2>> merge_point;
  int side = 0;                        // -1 left, +1 right, 0 none
  std::string_view direction, camera;  // "" none
};

// A frame line. Strings are views: into the writer's data, or into the line
// being read (valid during the callback of parse_provenance).
struct ProvenanceFrame {
  std::size_t i = 0;            // position in the clip
  long long frame = 0;          // anno frame index
  std::string_view label, raw;  // camera labels after / before smoothing
  std::string_view rule = "none", reason;
  std::string_view smoothing;  // "" none
  std::string_view skill;      // the frame's drivemoe7 class
  bool map = false;
  std::optional<dataset::LaneKey> lane;
  bool junction = false, opposing = false, rig_fallback = false;
  std::vector<std::string_view> triggers;
  std::vector<RuleConsidered> considered;
  std::optional<ProvenanceEvidence> evidence;  // present when a rule decided the frame
};

// Appends the frame's line, '\n' included (fixed number formats: byte-stable).
void append_provenance_frame(std::string& out, const ProvenanceFrame& f);

// Reads a provenance file: `header` once for line 1, then `frame` for every
// frame line in order, with its line number (either may be empty). Error(kDataErr, source,
// "line <n>[: <field>]") for a line that is no JSON object, a header of
// another format, a field of the wrong type; "line 1" for an empty file.
void parse_provenance(std::string text, const std::string& source,
                      const std::function<void(const ProvenanceHeader&)>& header,
                      const std::function<void(const ProvenanceFrame&, std::size_t line)>& frame);

}  // namespace dmoe::labels
