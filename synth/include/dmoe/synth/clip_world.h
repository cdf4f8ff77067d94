// The world of one clip, as `dmoe synth` builds it before simulating: the
// World seeded from the clip spec, its scenario set up (actors, NPC agents,
// signals), the ego's ExpertDriver, the global route plan (dense 1 m + sparse,
// route_planner.h) and the AnnoBuilder. generate_clip() writes a clip from it;
// the closed-loop harness (eval/closed_loop) drives it with another agent.
// Building it consumes the seeds exactly as the clip writer always did, so a
// clip is the same whoever builds its world.
#pragma once

#include <memory>
#include <vector>

#include "dmoe/core/random.h"
#include "dmoe/synth/anno_builder.h"
#include "dmoe/synth/route_planner.h"
#include "dmoe/synth/scenario.h"
#include "dmoe/synth/synth_runner.h"
#include "dmoe/synth/world.h"

namespace dmoe::synth {

struct ClipWorld {
  ClipWorld(const Town& town, const ClipSpec& spec, int width, int height);
  ClipWorld(const ClipWorld&) = delete;
  ClipWorld& operator=(const ClipWorld&) = delete;

  ClipSpec spec;
  dataset::Weather weather;
  World world;
  Xoshiro256ss rng;  // the scenario builder's stream
  std::unique_ptr<Scenario> scenario;
  ScenarioBuilder builder;
  ExpertDriver* ego = nullptr;    // the world's agent of actor 0 (owned by `world`)
  std::vector<RouteNode> dense;   // 1 m global plan from the ego's start
  std::vector<RouteNode> sparse;  // downsample_plan(dense, 50 m)
  AnnoBuilder anno;
};

}  // namespace dmoe::synth
