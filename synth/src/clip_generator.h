// Simulates one clip and writes its folder (anno, cameras, truth sidecar).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "camera_renderer.h"
#include "dmoe/synth/synth_runner.h"
#include "dmoe/synth/town.h"

namespace dmoe::synth {

struct StageTimes {
  double simulate = 0, render = 0, encode = 0, write = 0;
  StageTimes& operator+=(const StageTimes& o) {
    simulate += o.simulate;
    render += o.render;
    encode += o.encode;
    write += o.write;
    return *this;
  }
};

struct ClipResult {
  ClipSpec spec;
  int frames = 0;
  std::vector<std::string> intended;
  std::map<std::string, int> maneuver_frames;  // maneuver -> frames labelled with it
  bool intended_ok = false;
  int collision_frames = 0;  // frames where the ego's box overlaps another actor's (should be 0)
  StageTimes times;
};

// Writes DIR/<clip name>/ (via DIR/.<clip name>.partial/).
ClipResult generate_clip(const Town& town, const CameraRenderer& renderer, const ClipSpec& spec,
                         const std::filesystem::path& out_dir, int width, int height);

}  // namespace dmoe::synth
