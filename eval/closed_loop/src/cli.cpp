#include "dmoe/closed_loop/cli.h"

#include <memory>

#include "dmoe/closed_loop/harness.h"
#include "dmoe/core/cli.h"

namespace dmoe::closed_loop {

void register_cli(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "eval-closed-loop", "Drive an agent through synthetic Bench2Drive routes; leaderboard results + DS/SR");
  // Defaults: ClosedLoopOptions'; bounds: ClosedLoopOptions::validate(), called by run_closed_loop.
  auto opt = std::make_shared<ClosedLoopOptions>();
  auto out = std::make_shared<std::string>();
  auto routes = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  auto common = std::make_shared<cli::CommonOptions>();
  std::string agents;
  for (const std::string& n : agent_registry().names()) agents += (agents.empty() ? "" : ", ") + n;
  cmd->add_option("AGENT", opt->agent, "the agent: " + agents)->required();
  cmd->add_option("--out", *out, "output folder: results/, routes.xml, metric_info/, replays/, sheets/")
      ->required();
  auto* r = cmd->add_option("--routes", *routes, "a routes XML (as OUT/routes.xml writes it)");
  auto* p =
      cmd->add_option("--preset", opt->preset, "the routes of `dmoe synth --preset P` (mini, small, base)")
          ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "seed of the preset's plan")->capture_default_str();
  r->excludes(p);
  cmd->add_option("--routes-limit", opt->routes_limit, "only the first N routes (0: all)")
      ->capture_default_str();
  cmd->add_option("--record-every", opt->record_every, "contact-sheet tile every K ticks (0: no sheet)")
      ->capture_default_str();
  cmd->add_option("--timeout-scale", opt->timeout_scale,
                  "multiply the route timeout, tick limit and blocked time")
      ->capture_default_str();
  cmd->add_option("--config", *config,
                  "settings YAML (default: eval/closed_loop/configs/closed_loop_v1.yaml's values)");
  cli::add_workers_option(*cmd, *common, "routes run in parallel");
  cli::add_job_shard_options(*cmd, *common, "routes");
  cli::add_progress_options(*cmd, *common);
  cli::add_examples(
      *cmd, {"dmoe eval-closed-loop expert --out out/cl-expert --preset mini --seed 1",
             "dmoe eval-closed-loop do-nothing --out out/cl-dn --preset mini --seed 1 --routes-limit 3",
             "dmoe eval-closed-loop constant-velocity --out out/cl-cv --routes out/cl-expert/routes.xml",
             "dmoe eval-closed-loop expert --out out/cl --preset small --num-shards 4 --shard-index 0",
             "dmoe eval bench2drive out/cl-expert/results --routes out/cl-expert/routes.xml "
             "--metric-info out/cl-expert/metric_info"});
  cmd->callback([opt, out, routes, config, common] {
    ClosedLoopOptions o = *opt;
    o.out = *out;
    o.routes = *routes;
    o.config = *config;
    const cli::CommonOptions c = cli::resolve_job_shard(*common);
    o.workers = c.workers;
    o.progress = c.progress;
    o.num_shards = c.num_shards;
    o.shard_index = c.shard_index;
    cli::print_json(run_closed_loop(o));
  });
}

}  // namespace dmoe::closed_loop
