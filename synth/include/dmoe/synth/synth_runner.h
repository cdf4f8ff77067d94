// `dmoe synth`: plans the clips of a preset from the seed, builds the towns,
// writes their HD maps under DIR/maps/ and every clip under DIR/<clip>/ with a
// pool of workers (one clip per task; the output does not depend on the
// worker count), and returns the JSON summary (with timings, printed on
// stdout; nothing time-dependent is written under DIR).
//
// Clip folder (bench2drive-format.md §1.1): anno/NNNNN.json.gz,
// camera/rgb_{front,front_left,front_right,back,back_left,back_right}/NNNNN.jpg,
// and synth_truth.json. LiDAR, radar, depth, semantic/instance images,
// rgb_top_down and expert_assessment are not written. A clip is written into
// DIR/.<clip>.partial/ and renamed into place once complete; maps and
// DIR/synth_manifest.json go through write_file_atomic.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::synth {

struct SynthOptions {
  std::filesystem::path out;
  std::string preset = "mini";  // mini | small | base
  std::uint64_t seed = 0;
  int width = 400, height = 225;
  std::vector<std::string> scenarios;  // empty: all of the preset
  int workers = 0;                     // 0: hardware concurrency
  int frames = 0;                      // 0: the preset's frames per clip
  int clips = 0;                       // 0: the preset's clip count
  double map_step = 0.05;              // HD-map centre-line sampling (§4: 0.05 m)
  bool write_maps = true;
  int jpeg_quality = 20;  // as Bench2Drive (§1.3)
  int progress = -1;      // -1: when stderr is a TTY, 0 never, 1 always

  // Error(kUsage = 64) naming the option (its CLI spelling): --out given, a
  // known preset, resolution 16..4096 each side, workers / frames / clips
  // >= 0, map step in (0, 1] m, JPEG quality 1..100. run_synth() calls it first.
  void validate() const;
};

struct ClipSpec {
  int index = 0;
  std::string scenario, town;
  int route_id = 0, weather_id = 0;
  std::uint64_t seed = 0;
  int frames = 150;
  std::string name() const;  // <Scenario>_<Town>_Route<id>_Weather<id>
};

struct PresetInfo {
  int clips;
  int frames;
  std::vector<std::string> towns;
};
// Throws Error(kUsage) for an unknown preset.
const PresetInfo& preset_info(const std::string& name);

// The clips of a run, derived from the options and the seed only.
std::vector<ClipSpec> plan_clips(const SynthOptions& opt);

// Runs everything; returns the summary. Throws dmoe::Error on bad options
// (validate()) or I/O errors.
Json run_synth(const SynthOptions& opt);

}  // namespace dmoe::synth
