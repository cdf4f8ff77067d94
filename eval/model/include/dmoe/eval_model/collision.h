// Collision of a planned trajectory with the future boxes of the nearby actors
// (shards/README.md `boxes.npy`: per actor i and step h, (x, y, half length,
// half width, yaw, valid) at frame t + h in the ego frame of t). The ego's box
// (meta.json `ego_extent` half sizes) is placed at each predicted point, its
// heading from consecutive points: step h >= 1 looks from point h - 1 to h,
// step 0 from point 0 to point 1; a step shorter than kMinHeadingStep keeps the
// previous heading (0 at the start: the ego's own frame). Boxes overlap when the
// separating axis test finds no axis with disjoint projections (touching edges
// do not count). Torch-free.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace dmoe::eval_model {

inline constexpr std::size_t kBoxFields = 6;     // x, y, half length, half width, yaw, valid
inline constexpr double kMinHeadingStep = 1e-3;  // metres

struct OrientedBox {
  double x = 0, y = 0;
  double half_length = 0, half_width = 0;  // along the heading / across it
  double yaw = 0;                          // radians
};

// Separating axis test of two oriented rectangles (strict overlap).
bool boxes_overlap(const OrientedBox& a, const OrientedBox& b);

// The ego heading at each of the H points of a [H][2] trajectory (rule above).
std::vector<double> trajectory_headings(std::span<const float> traj);

// Per step h: does the ego box on `traj` [H][2] overlap any valid actor box at
// step h? `boxes` is [count][H][6] (rows past `count` ignored).
std::vector<bool> collisions_along(std::span<const float> traj, double ego_half_length, double ego_half_width,
                                   std::span<const float> boxes, std::size_t count);

}  // namespace dmoe::eval_model
