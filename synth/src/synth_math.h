// Small math helpers shared by the synth sources.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dmoe::synth {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// Angle wrapped to (-pi, pi].
inline double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}
// Degrees wrapped to (-180, 180].
inline double wrap_deg(double a) {
  a = std::remainder(a, 360.0);
  if (a <= -180.0) a += 360.0;
  return a;
}
// Smooth 0->1 ramp with zero slope at both ends.
inline double smooth01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace dmoe::synth
