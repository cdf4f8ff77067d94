#include "footprint.h"

#include <algorithm>

namespace dmoe::closed_loop {

Footprint footprint_of(const synth::Actor& a) {
  const synth::Vec2 f = synth::heading_vec(a.yaw), r = synth::right_vec(a.yaw);
  const synth::Vec2 c = a.pos + a.bbx_loc.x() * f + a.bbx_loc.y() * r;
  const double ex = a.extent.x(), ey = a.extent.y();
  return {{c + ex * f + ey * r, c + ex * f - ey * r, c - ex * f - ey * r, c - ex * f + ey * r}};
}

bool footprints_overlap(const Footprint& a, const Footprint& b) {
  for (const Footprint* poly : {&a, &b}) {
    for (std::size_t i = 0; i < 4; ++i) {
      const synth::Vec2 e = poly->corners[(i + 1) % 4] - poly->corners[i];
      const synth::Vec2 n(-e.y(), e.x());
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const auto& p : a.corners) amin = std::min(amin, n.dot(p)), amax = std::max(amax, n.dot(p));
      for (const auto& p : b.corners) bmin = std::min(bmin, n.dot(p)), bmax = std::max(bmax, n.dot(p));
      if (amax < bmin || bmax < amin) return false;
    }
  }
  return true;
}

}  // namespace dmoe::closed_loop
