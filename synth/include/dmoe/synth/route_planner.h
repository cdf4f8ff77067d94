// The route commands of the anno files. Bench2Drive's collection planner is not
// public (bench2drive-format.md §2.2); this follows the TCP-style scheme the
// official agents use:
//  - a dense global plan: route points every 1 m with a RoadOption each
//    (LANEFOLLOW 4 on roads; LEFT 1 / RIGHT 2 / STRAIGHT 3 on junction
//    connectors by the connector's turn; CHANGELANELEFT 5 / CHANGELANERIGHT 6
//    along the lane changes the route itself requires);
//  - a sparse plan: the dense one downsampled like the leaderboard's
//    downsample_route(50): points where the option changes and at most 50 m apart;
//  - near node = TCP RoutePlanner(min 4 m, max 50 m) over the dense plan
//    (the next route point about 4-5 m ahead), far node = RoutePlanner(7.5 m,
//    25 m) over the sparse plan (the next node up to ~50 m ahead);
//    x/y_target = the far node (as in the real frame), next_command = the far
//    node's command.
// The planners consume the anno x/y (the GNSS position).
#pragma once

#include <deque>
#include <vector>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/synth/route_path.h"

namespace dmoe::synth {

struct RouteNode {
  Vec2 p = Vec2::Zero();
  dataset::Command cmd = dataset::Command::kLaneFollow;
};

struct RouteLaneChange {
  double s0, s1;  // along the path
  int direction;  // -1 left, +1 right
};

// Dense 1 m plan of a path from s_from, offset by `prof` (route lane changes).
std::vector<RouteNode> dense_plan(const RoutePath& path, const LateralProfile& prof,
                                  const std::vector<RouteLaneChange>& changes, double s_from, double spacing = 1.0);
std::vector<RouteNode> downsample_plan(const std::vector<RouteNode>& dense, double max_spacing = 50.0);

class TcpRoutePlanner {
 public:
  TcpRoutePlanner(double min_distance, double max_distance) : min_(min_distance), max_(max_distance) {}
  void set_route(const std::vector<RouteNode>& nodes) { route_.assign(nodes.begin(), nodes.end()); }
  // Pops the nodes already reached and returns the next one.
  const RouteNode& run_step(const Vec2& gps);
  // The node after the returned one (or the last).
  const RouteNode& after_next() const;
  bool empty() const { return route_.empty(); }

 private:
  double min_, max_;
  std::deque<RouteNode> route_;
};

}  // namespace dmoe::synth
