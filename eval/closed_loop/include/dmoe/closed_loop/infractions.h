// Bench2Drive's leaderboard criteria on the synthetic world
// (../shared/reference/bench2drive-format.md §6.1), checked after every
// 0.05 s world step:
//  - collisions (CollisionTest): the ego's footprint overlaps another actor's:
//    walkers -> collisions_pedestrian, vehicles (moving or parked "dynamic"
//    ones) -> collisions_vehicle, static vehicles and props ->
//    collisions_layout; the same actor counts again only after
//    collision_repeat_s;
//  - red lights (RunningRedLightTest): the ego leaves an approach lane whose
//    light is red into its junction;
//  - stop signs (RunningStopTest): the ego leaves a stop-sign lane into the
//    junction without having been below stop_speed within stop_zone m of the line;
//  - outside route lanes (OutsideRouteLanesTest): distance driven farther than
//    half a lane width + lane_margin from every driving lane's centre, or on a
//    lane against the route's direction (outside junctions); one message with
//    the share of the driven distance, penalty x(1 - pct/100);
//  - route deviation (InRouteTest): farther than offroad_max from the route ends it;
//  - agent blocked (ActorBlockedTest): slower than blocked_speed for blocked_time ends it;
//  - route timeout (RouteTimeoutBehavior): max(min_timeout, length /
//    timeout_speed) simulated seconds; B2D's TickRuntime: more than max_ticks ticks;
//  - minimum speed (MinimumSpeedRouteTest): one message per checkpoint (the
//    route cut in min_speed_checkpoints), "Average speed is v% of the
//    surrounding traffic's one" with the vehicles within traffic_radius, 100
//    without any; an extra one at the end when > 95 % was passed (never penalised);
//  - route completion (RouteCompletionTest): the farthest route point passed
//    within completion_distance; done at > completion_ratio and within
//    completion_distance of the end (score 100).
// yield_emergency_vehicle_infractions and scenario_timeouts stay empty (no
// such criterion is simulated). Time limits are multiplied by timeout_scale.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "dmoe/closed_loop/config.h"
#include "dmoe/eval/result_file.h"
#include "dmoe/synth/anno_builder.h"
#include "dmoe/synth/route_path.h"
#include "dmoe/synth/world.h"

namespace dmoe::closed_loop {

struct InfractionEvent {
  eval::Infraction kind;
  int tick = 0;
  std::string message;
};

// The part of the ego's path the route covers.
struct RouteGeometry {
  synth::RoutePath path;
  double s_start = 0.0, s_end = 0.0;
  double length() const { return s_end - s_start; }
};

// How a route ended.
struct RouteOutcome {
  std::vector<InfractionEvent> events;  // in order of occurrence
  std::string status;                   // "Completed", "Perfect", "Failed - ..."
  bool completed = false;
  double score_route = 0.0, score_penalty = 1.0, score_composed = 0.0;  // rounded to 6 dp
  double route_length = 0.0;                                            // m
  double duration_game = 0.0;                                           // s
  double driven = 0.0;                                                  // m driven
  double outside_lanes = 0.0;                                           // m driven outside the route lanes
  int ticks = 0;
  std::array<std::vector<std::string>, eval::kInfractionCount> lists() const;
};

class InfractionMonitor {
 public:
  InfractionMonitor(const synth::World& w, RouteGeometry route, const CriteriaConfig& c, double timeout_scale,
                    const synth::AnnoBuilder& ids);
  // After the world stepped to `tick` (1-based count of steps) at time t.
  void update(const synth::World& w, int tick, double t);
  bool done() const { return done_; }
  // The outcome so far (final once done()).
  RouteOutcome outcome() const;
  double progress() const { return s_max_ - route_.s_start; }
  const RouteGeometry& route() const { return route_; }

 private:
  void add(eval::Infraction k, int tick, std::string msg);
  void finish(const std::string& status, int tick, double t);
  void check_collisions(const synth::World& w, int tick, double t);
  void check_lanes(const synth::World& w, int tick, double step_distance);
  void check_min_speed(const synth::World& w, int tick, bool final);

  RouteGeometry route_;
  CriteriaConfig c_;
  double scale_;
  const synth::AnnoBuilder& ids_;
  std::vector<InfractionEvent> events_;
  bool done_ = false, completed_ = false;
  std::string status_;
  int ticks_ = 0;
  double time_ = 0.0;
  double s_hint_ = 0.0, s_max_ = 0.0;
  synth::Vec2 last_pos_;
  double driven_ = 0.0, outside_ = 0.0;
  double blocked_for_ = 0.0;
  std::map<int, double> last_collision_;  // actor id -> time
  // Lanes (red lights, stop signs).
  bool on_lane_ = false;
  synth::LaneKey lane_{};
  double min_speed_near_stop_ = 1e9;
  // Minimum-speed checkpoints.
  int next_checkpoint_ = 1;
  double ego_speed_sum_ = 0.0;
  int ego_samples_ = 0;
  double traffic_speed_sum_ = 0.0;
  int traffic_samples_ = 0;
  std::string last_min_speed_;
};

// round(x, 6) as the leaderboard rounds its scores.
double round6(double x);
// "(x=1.234, y=5.678, z=0.000)" as the leaderboard's messages write locations.
std::string location_text(const synth::Vec2& p, double z);

}  // namespace dmoe::closed_loop
