// <Clip>/synth_truth.json, the truth sidecar of a synthetic clip
// (synth/README.md "Truth sidecar"): what the world knows per frame (the
// maneuver the expert executes, the actors involved, the critical view by
// DriveMoE's camera rules), written by `dmoe synth`, compared with the
// labels by `dmoe audit --truth` and the annotate agreement test.
// JSON: key order as listed here, json.dump(1).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dmoe::labels {

inline constexpr std::string_view kTruthFile = "synth_truth.json";
inline constexpr std::string_view kTruthFormat = "dmoe-synth-truth";
inline constexpr int kTruthVersion = 1;

struct TruthFrame {
  long long frame = 0;  // the anno frame index
  std::string maneuver;
  std::vector<std::string> actors;  // anno box ids
  std::string critical_camera;      // a camera label name ("NULL", "CAM_BACK_LEFT", …)
  bool opposite_lane = false;
};

struct SynthTruth {
  std::string clip, scenario, town;
  std::int64_t route_id = 0, weather_id = 0;
  std::uint64_t seed = 0;
  std::int64_t fps = 10;
  std::int64_t frames = 0;
  std::string ego_id;
  std::vector<std::string> intended_maneuvers;
  std::vector<std::pair<std::string, std::vector<std::string>>> roles;  // role -> actor ids
  std::vector<std::pair<std::string, std::uint64_t>> maneuver_frames;   // maneuver -> frames
  std::int64_t collision_frames = 0;
  std::vector<TruthFrame> labels;  // one per frame, in frame order
};

std::string format_truth(const SynthTruth& t);
// Error(kDataErr, source, field) for text that is no sidecar of this format.
SynthTruth parse_truth(std::string_view text, const std::string& source);
SynthTruth read_truth(const std::filesystem::path& file);  // Error(kNoInput) when missing

}  // namespace dmoe::labels
