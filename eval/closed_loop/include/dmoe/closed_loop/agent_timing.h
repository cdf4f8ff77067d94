// The DriveMoE agent's clock (../shared/reference/drivemoe-implementation.md
// §6.2 "Timing"), with ticks counted from 0 at the route's start:
//  - the world runs at 20 Hz and every tick's measurement enters a queue of
//    the last 11 ticks (queue[-1] = this tick, queue[0] = 10 ticks ago);
//  - ticks 0..10 (warmup_ticks) answer a full brake;
//  - inference runs on ticks 11, 13, 15, ... (every 2nd tick from the first
//    after the warm-up, 10 Hz); the other ticks reuse the last control;
//  - the proprio of an inference step comes from queue indices 1, 3, 5, 7, 9
//    (ticks t-9, t-7, t-5, t-3, t-1: 5 frames 0.1 s apart, excluding the
//    current tick), each transformed into the CURRENT ego frame;
//  - the front history image is queue[-3] = tick t-2 (0.1 s earlier);
//  - each camera is re-encoded as JPEG quality 20 before it is used.
// So cameras are needed on inference ticks and on the ticks whose front image
// will be a history image (t + 2 an inference tick): every odd tick from 9.
#pragma once

#include <deque>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "dmoe/closed_loop/config.h"
#include "dmoe/closed_loop/pid.h"

namespace dmoe::closed_loop {

// What the agent stores per tick.
struct TickRecord {
  int tick = 0;
  Vec2 position = Vec2::Zero();  // the GNSS position (world x, y)
  double compass = 0.0;          // theta (rad); heading psi = theta - pi/2
  double speed = 0.0;
  cv::Mat front;  // the re-encoded front image when cameras were rendered this tick (else empty)
};

// A past state in the current ego frame (x forward, y right).
struct ProprioFrame {
  int tick = 0;
  Vec2 position = Vec2::Zero();
  double heading = 0.0;  // relative heading, rad (> 0 turned right of the current heading)
  double speed = 0.0;
};

class AgentTiming {
 public:
  explicit AgentTiming(TimingConfig c);

  bool in_warmup(int tick) const { return tick < c_.warmup_ticks; }
  bool is_inference_tick(int tick) const;
  bool needs_cameras(int tick) const;
  // Ticks whose records feed the step at `tick` (empty outside inference ticks):
  // the proprio ticks, and the history image's tick.
  std::vector<int> proprio_ticks(int tick) const;
  int history_tick(int tick) const { return tick + 1 + c_.history_index; }

  // Appends this tick's record (ticks must come in order, one by one).
  void push(TickRecord r);
  const std::deque<TickRecord>& queue() const { return queue_; }
  // The proprio frames of the current tick (queue[proprio_indices]) in its ego
  // frame; fewer when the queue is not full yet.
  std::vector<ProprioFrame> proprio() const;
  // queue[history_index]'s front image (empty when absent).
  cv::Mat history_front() const;

  const TimingConfig& config() const { return c_; }

 private:
  TimingConfig c_;
  std::deque<TickRecord> queue_;
};

// JPEG round trip at `quality` (the dataset's q20, bench2drive-format.md §1.3),
// as the agent does to every camera frame.
cv::Mat reencode_jpeg(const cv::Mat& bgr, int quality);

}  // namespace dmoe::closed_loop
