#include "dmoe/train/cli.h"

#include <memory>
#include <string>
#include <vector>

#include "dmoe/core/cli.h"
#include "dmoe/train/trainer.h"

namespace dmoe::train {

void register_cli(CLI::App& root) {
  auto* app = root.add_subcommand(
      "train", "Train DriveMoE / Drive-pi0 on shards: the recipe's stages end to end (stage 1 teacher-forced, "
               "stage 2 router-driven), with checkpoints, exact resume and a curves page");
  auto job = std::make_shared<TrainJob>();
  auto recipe = std::make_shared<std::string>();
  auto shards = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto common = std::make_shared<cli::CommonOptions>();
  auto compact = std::make_shared<bool>(false);
  app->add_option("CONFIG", *recipe, "recipe YAML (train/configs/drivemoe.yaml, drivepi0.yaml, ablations/*.yaml)")
      ->required();
  app->add_option("--shards", *shards, "shard folder written by `dmoe dataset build` (train and val splits)")
      ->required();
  app->add_option("--out,-o", *out, "run folder: config.json, metrics.jsonl, checkpoints/, stages/, report.html")
      ->required();
  app->add_option("--set", job->sets,
                  "override a recipe key (repeatable): preset=small, stages.stage1.steps=50, "
                  "data.micro_batch=4, model.action_moe.routing=token");
  app->add_flag("--resume", job->resume, "continue the run in --out from its latest checkpoint");
  cli::add_progress_options(*app, *common);
  app->add_flag("--compact", *compact, "print the summary as one line of JSON");
  cli::add_examples(*app, {
                              "dmoe train train/configs/drivemoe.yaml --shards out/run/shards --out runs/moe",
                              "dmoe train train/configs/drivemoe.yaml --shards S --out R --set preset=small",
                              "dmoe train train/configs/drivepi0.yaml --shards S --out runs/pi0",
                              "dmoe train train/configs/ablations/routing_token.yaml --shards S --out runs/tok",
                              "dmoe train train/configs/drivemoe.yaml --shards S --out runs/moe --resume",
                              "scripts/train_ddp.sh 2 train/configs/drivemoe.yaml --shards S --out R   (2 processes)",
                              "torchrun --no-python --nproc-per-node 4 dmoe-train CONFIG --shards S --out R",
                              "exit codes: 0 done, 64 usage, 65 bad data, 66 missing input, 69 process group, "
                              "73 --out holds something else, 78 bad config",
                          });
  app->callback([=] {
    TrainJob j = *job;
    j.recipe = *recipe;
    j.shards = *shards;
    j.out = *out;
    j.progress = static_cast<ProgressMode>(common->progress);
    cli::print_json(run_training(j), !*compact);
  });
}

}  // namespace dmoe::train
