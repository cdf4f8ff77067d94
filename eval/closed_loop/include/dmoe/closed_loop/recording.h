// Per-route recordings:
//  - replays/<RouteScenario_id>.jsonl.gz: line 1 a header (route, agent,
//    town, scenario, seed, every actor's id / class / type / extent), then
//    one line per tick {"tick", "ego": [x, y, yaw_deg, speed], "control":
//    [steer, throttle, brake], "actors": [[id, x, y, yaw_deg, speed], ...]}
//    (alive actors that have an agent; static ones are in the header), then
//    one line per infraction {"infraction": key, "tick", "message"};
//  - sheets/<RouteScenario_id>.png: a grid of the front camera every k-th
//    tick (k = --record-every), each tile labelled with its tick and the
//    agent's predicted trajectory drawn on the ground when it gives one.
// Only the front camera of the sheet ticks is rendered for the sheet.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "dmoe/closed_loop/config.h"
#include "dmoe/closed_loop/infractions.h"
#include "dmoe/closed_loop/pid.h"
#include "dmoe/closed_loop/route.h"
#include "dmoe/dataset/anno_frame.h"
#include "dmoe/synth/world.h"

namespace dmoe::closed_loop {

class ReplayWriter {
 public:
  ReplayWriter(const RouteSpec& r, const std::string& agent, const synth::World& w);
  void tick(int tick, const synth::World& w, const Control& c);
  // The gzip'ed JSONL with the infraction lines appended.
  std::string finish(const RouteOutcome& o) const;

 private:
  std::string text_;
};

class ContactSheet {
 public:
  explicit ContactSheet(const RenderConfig& c) : c_(c) {}
  // A front image (BGR, as rendered), its camera, and the agent's trajectory
  // (DriveMoE ego frame of this tick: origin `gps`, heading from `compass`).
  void add(int tick, const cv::Mat& front, const dataset::Sensor& camera,
           const std::optional<std::vector<Vec2>>& trajectory, const Vec2& gps, double compass,
           double ground_z);
  bool empty() const { return tiles_.empty(); }
  // The PNG; at most sheet_max_frames tiles, evenly spaced over the route.
  std::string png() const;

 private:
  RenderConfig c_;
  std::vector<cv::Mat> tiles_;
};

}  // namespace dmoe::closed_loop
