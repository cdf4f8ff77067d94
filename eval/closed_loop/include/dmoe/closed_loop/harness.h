// The closed-loop runner: for every route, the synthetic world of its clip
// (synth/clip_world.h: the scenario, the NPC behaviours, the signals) steps at
// 0.05 s with the agent's controls driving the ego through the kinematic
// vehicle (vehicle.h; the `expert` keeps the world's ExpertDriver), the six
// cameras rendered only on the ticks the agent needs them (and the front one
// on the contact sheet's ticks), the criteria of infractions.h checked after
// every step. Routes run in parallel (--workers), one job-array part each
// (--num-shards/--shard-index), resumably (a route whose state file holds the
// same input hash is skipped); outputs do not depend on the worker count and
// are written atomically:
//   OUT/results/<RouteScenario_id>.json   one leaderboard checkpoint per route
//   OUT/results/merged.json               merge_route_json.py's merge of them
//   OUT/routes.xml                        the routes (route XML, route.h)
//   OUT/metric_info/<save_name>/metric_info.json
//   OUT/replays/<RouteScenario_id>.jsonl.gz, OUT/sheets/<RouteScenario_id>.png
//   OUT/state/<RouteScenario_id>.json     the resume hash and routes.xml entry
// The summary (stdout) adds the eval library's DS / SR (over 220, as the
// official merge) and the means over the routes run, and the ticks/s with the
// share of time in rendering, agent and world.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "dmoe/closed_loop/agent.h"
#include "dmoe/closed_loop/config.h"
#include "dmoe/closed_loop/infractions.h"
#include "dmoe/closed_loop/leaderboard.h"
#include "dmoe/closed_loop/route.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/synth/clip_world.h"
#include "dmoe/synth/scene_renderer.h"

namespace dmoe::closed_loop {

struct ClosedLoopOptions {
  std::string agent;  // AGENT: a registered name or what a predicate accepts
  std::filesystem::path out;
  std::filesystem::path routes;  // a routes XML; empty: --preset / --seed
  std::string preset = "mini";
  std::uint64_t seed = 0;
  int routes_limit = 0;  // 0: all
  int workers = 0;
  int num_shards = 1, shard_index = 0;
  int record_every = 20;  // contact-sheet tile every k ticks; 0: no sheet
  double timeout_scale = 1.0;
  std::filesystem::path config;  // empty: the built-in closed_loop_v1 defaults
  int progress = -1;
  // Error(kUsage) naming the option: AGENT and --out given, --routes-limit /
  // --workers / --record-every >= 0, a valid job part, timeout scale in (0, 100].
  void validate() const;
};

// Per-stage seconds of one route.
struct StageSeconds {
  double world = 0, render = 0, agent = 0, record = 0;
};

struct RouteRun {
  RouteOutcome outcome;
  RouteXmlEntry xml;
  std::vector<MetricTick> metrics;
  std::string replay_gz;
  std::string sheet_png;  // empty without sheet ticks
  StageSeconds seconds;
};

struct RouteSettings {
  int record_every = 20;
  double timeout_scale = 1.0;
  bool record = true;  // replay + sheet
  // Runs once the clip world is built, before the ego is handed to the agent
  // (tests script their worlds here).
  std::function<void(synth::ClipWorld&)> edit_world;
};

// One route on a prepared town (and its renderer, needed when the agent asks
// for cameras or a sheet is recorded).
RouteRun run_route(const synth::Town& town, const synth::SceneRenderer* renderer, const RouteSpec& spec,
                   DrivingAgent& agent, const ClosedLoopConfig& cfg, const RouteSettings& settings);

// The whole command; returns the summary. Throws dmoe::Error.
Json run_closed_loop(const ClosedLoopOptions& options, const AgentFactory& agents = agent_registry());

}  // namespace dmoe::closed_loop
