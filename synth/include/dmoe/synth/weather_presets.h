// The 23 Bench2Drive weather presets (leaderboard/data/weather.xml, ids 0-3,
// 5-15, 18-23, 25, 26; bench2drive-format.md §1.2). The anno weather dict also
// has fog_distance and fog_falloff, which the presets do not set: 0.0 as in
// the real frame (preset 25).
#pragma once

#include <vector>

#include "dmoe/dataset/anno_frame.h"

namespace dmoe::synth {

const std::vector<int>& weather_ids();
// Throws Error(kUsage) for an id that is not a preset.
const dataset::Weather& weather_preset(int id);

}  // namespace dmoe::synth
