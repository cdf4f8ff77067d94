// Oriented 2D boxes of actors and their overlap (separating axes).
#pragma once

#include <array>

#include "dmoe/synth/world.h"

namespace dmoe::closed_loop {

struct Footprint {
  std::array<synth::Vec2, 4> corners;
};

Footprint footprint_of(const synth::Actor& a);
bool footprints_overlap(const Footprint& a, const Footprint& b);

}  // namespace dmoe::closed_loop
