// The numeric content of DriveMoE samples, computed from a clip's anno frames
// (../shared/reference/drivemoe-implementation.md §4, DM window.py):
//
//  - one sample per current frame t = 0 … N-1-H of a clip with N anno frames
//    (the last frame is dropped, then t+H-1 must exist): N-H samples;
//  - history frames t-4 … t clamped at 0 (not padded, not masked);
//  - ego frame of t: psi = theta_t - pi/2 (NaN theta -> psi = 0, as DM does),
//    p -> R(psi)(p - p_t), x forward, y right (dataset/geometry.h
//    world_to_ego_2d), p = bounding_boxes[0].location[0:2];
//  - state token k = [speed, acc x y z, angvel x y z, rel heading,
//    far target x, y] of history frame k; the far target point (x/y_command_far)
//    of every history frame is expressed in the CURRENT ego frame;
//    rel heading = psi_k - psi_t, wrapped to [-pi, pi) (DM leaves it unwrapped,
//    which gives ±2pi jumps when the compass crosses north; see README);
//  - nav = far target point of frame t in its ego frame (= state[4][8:10]);
//  - traj[h] = ego position of frame t+h in the ego frame of t, h = 0 … H-1
//    (traj[0] = (0, 0)), 0.1 s apart (bench2drive-format.md §1.3: 10 Hz);
//  - boxes[i][h] = (x, y, half length, half width, yaw, valid) of actor i at
//    frame t+h in the ego frame of t; actors = vehicles and walkers whose box
//    centre is within `box_radius` of the ego at frame t, nearest first (ties
//    by id), at most `max_boxes`; valid = 0 (other fields 0) where the actor is
//    absent from frame t+h. yaw = CARLA yaw (rad) - psi_t, wrapped to [-pi, pi).
//
// Non-finite inputs (speed, acceleration, ... read as NaN from null) become 0
// and are counted.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dmoe/dataset/anno_frame.h"

namespace dmoe::shards {

inline constexpr int kHistoryFrames = 5;  // DM WINDOW_SIZE (§4)
inline constexpr int kStateDim = 10;      // §4 proprio token
inline constexpr int kBoxFields = 6;      // x, y, half_length, half_width, yaw, valid
inline constexpr double kFrameDt = 0.1;   // bench2drive-format.md §1.3

struct SampleConfig {
  int horizon = 10;          // H: 10 (closed loop) or 20 (open loop), §4
  double box_radius = 50.0;  // metres, for the evaluation boxes
  int max_boxes = 32;
};

// What a sample needs from one anno frame.
struct FrameState {
  long long index = -1;
  double x = 0, y = 0;  // ego bounding_boxes[0].location[0:2]
  double theta = 0, speed = 0;
  std::array<double, 3> acc{}, angvel{};
  double cmd_far_x = 0, cmd_far_y = 0;
  int command_far = 0, command_near = 0;
  std::array<double, 3> ego_extent{};  // half sizes
  struct Actor {
    std::string id;
    bool walker = false;
    double cx = 0, cy = 0, hx = 0, hy = 0, yaw_deg = 0;
  };
  std::vector<Actor> actors;  // vehicles and walkers, sorted by id
};

FrameState frame_state(const dataset::AnnoFrame& f);

// Samples of a clip with `frames` anno frames: max(0, frames - horizon).
long long samples_in_clip(long long frames, int horizon);
// Frames a sample at t reads: [max(0, t-4), t+H-1].
long long first_frame_needed(long long t);
long long last_frame_needed(long long t, int horizon);

struct SampleArrays {
  long long frame = 0;                                    // t
  std::array<float, kHistoryFrames * kStateDim> state{};  // [5][10]
  std::array<float, 2> nav{};
  std::vector<float> traj;   // [H][2]
  std::vector<float> boxes;  // [K][H][6]
  std::size_t box_count = 0;
  std::vector<std::string> box_ids;
  std::vector<std::uint8_t> box_walker;  // 1 walker, 0 vehicle
  std::array<long long, kHistoryFrames> history_frames{};
  long long prev_front_frame = 0;  // max(0, t-1)
  int nonfinite = 0;
};

// `frames` holds consecutive frames starting at frame index frames[0].index
// and covering first_frame_needed(t) … last_frame_needed(t, H).
SampleArrays make_sample(std::span<const FrameState> frames, long long t, const SampleConfig& cfg);

}  // namespace dmoe::shards
