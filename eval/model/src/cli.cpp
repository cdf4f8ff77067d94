#include "dmoe/eval_model/cli.h"

#include <iostream>
#include <memory>
#include <string>

#include "dmoe/core/cli.h"
#include "dmoe/eval_model/open_loop.h"

namespace dmoe::eval_model {

void register_cli(CLI::App& root) {
  auto* app = root.add_subcommand(
      "eval-open-loop",
      "Open-loop evaluation of a trained checkpoint on a shard split: ADE / FDE / L2 (UniAD and VAD), the "
      "upstream l1 / l2 / accuracies, collision rate against the future boxes, both routers' reports, "
      "breakdowns per skill and scenario, latency; open_loop.json + report.html");
  auto o = std::make_shared<OpenLoopOptions>();
  auto ckpt = std::make_shared<std::string>();
  auto shards = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto seed = std::make_shared<std::int64_t>(-1);
  auto table = std::make_shared<bool>(false);
  auto compact = std::make_shared<bool>(false);
  app->add_option(
         "CKPT", *ckpt,
         "RUN/checkpoints/step-N, RUN/stages/NAME, or a RUN folder (its best, else latest, checkpoint)")
      ->required();
  app->add_option("--shards", *shards, "shard folder of `dmoe dataset build` (same horizon and skill scheme)")
      ->required();
  app->add_option("--split", o->split, "split to evaluate")->capture_default_str();
  app->add_option("--out,-o", *out, "output folder: open_loop.json, report.html")->required();
  app->add_option("--batch", o->batch, "samples per forward (0: the run's data.micro_batch)")
      ->capture_default_str();
  app->add_option("--threads", o->threads, "torch intra-op threads (0: all cores)")->capture_default_str();
  app->add_option("--seed", *seed, "noise and picture seed (default: the run's recipe seed)");
  app->add_option("--euler-steps", o->euler_steps,
                  "Euler steps of the flow sampler (0: the model's flow.steps, 10)")
      ->capture_default_str();
  app->add_option("--pictures", o->pictures,
                  "seeded frames, and as many worst-FDE frames, drawn in report.html")
      ->capture_default_str();
  app->add_option("--limit", o->limit, "evaluate at most N samples (0: all)")->capture_default_str();
  app->add_flag("--table", *table, "print the markdown table on stdout instead of the JSON summary");
  app->add_flag("--compact", *compact, "print the summary as one line of JSON");
  cli::add_examples(
      *app, {
                "dmoe eval-open-loop runs/moe --shards out/run/shards --out runs/moe/open_loop",
                "dmoe eval-open-loop runs/moe/checkpoints/step-000000300 --shards S --out E --batch 1",
                "dmoe eval-open-loop runs/pi0 --shards S --split val --out E --pictures 8 --table",
                "stdout: a JSON summary (or the table with --table); the table also goes to stderr",
                "exit codes: 0 done, 64 usage, 65 bad data (hash or horizon mismatch), 66 missing input, "
                "73 cannot write --out",
            });
  app->callback([=] {
    OpenLoopOptions j = *o;
    j.checkpoint = *ckpt;
    j.shards = *shards;
    j.out = *out;
    if (*seed >= 0) j.seed = static_cast<std::uint64_t>(*seed);
    const OpenLoopResult r = run_open_loop(j);
    if (*table) {
      std::cout << r.table << std::flush;
    } else {
      std::cerr << r.table << std::flush;
      cli::print_json(r.summary, !*compact);
    }
  });
}

}  // namespace dmoe::eval_model
