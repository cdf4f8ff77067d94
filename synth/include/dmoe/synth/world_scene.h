// The renderer's view of the world at one instant (scene.h): every actor but
// the ego as a box with its render kind and colour, the light heads with their
// states, the sky from the weather.
#pragma once

#include "dmoe/synth/scene.h"
#include "dmoe/synth/world.h"

namespace dmoe::synth {

DynamicScene snapshot_scene(const World& w, const dataset::Weather& weather);

}  // namespace dmoe::synth
