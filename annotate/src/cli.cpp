#include "dmoe/annotate/cli.h"

#include <memory>
#include <string>

#include "dmoe/annotate/annotate.h"
#include "dmoe/core/cli.h"
#include "dmoe/core/error.h"

namespace dmoe::annotate {
void register_cli(CLI::App& root) {
  auto* app = root.add_subcommand("annotate",
                                  "Label Bench2Drive clips for the DriveMoE routers (camera view + skill)");
  // Defaults: AnnotateOptions'; bounds: AnnotateOptions::validate(), called by run_annotate.
  auto opt = std::make_shared<AnnotateOptions>();
  auto data_root = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto maps = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  auto profile = std::make_shared<std::string>();
  auto schemes = std::make_shared<std::vector<std::string>>();
  auto common = std::make_shared<cli::CommonOptions>();
  auto no_provenance = std::make_shared<bool>(false);
  auto compact = std::make_shared<bool>(false);

  app->add_option("DATA_ROOT", *data_root, "data root (clips directly or one level down, e.g. v1/<Clip>)");
  app->add_option("--out,-o", *out, "output folder LABELS");
  app->add_option("--maps", *maps, "folder of TownXX_HD_map.npz (default: DATA_ROOT/maps when present)");
  app->add_option("--config", *config, "rules config YAML (default: the built-in rules_v1)");
  app->add_option(
         "--schemes", *schemes,
         "skill schemes written under skill_labels/ (b2d5 drivemoe6 drivemoe7 scenario13 scenario44; "
         "default: b2d5 drivemoe6 scenario13 scenario44; 'none' for none; drivemoe7 is always in "
         "scenario_labels/)")
      ->delimiter(',');
  cli::add_workers_option(*app, *common, "clips labelled in parallel");
  app->add_flag("--strict", opt->strict, "stop at the first bad clip or unknown scenario (exit 65)");
  cli::add_job_shard_options(*app, *common, "clips");
  app->add_flag("--force", opt->force, "relabel clips whose outputs already exist with the same config hash");
  app->add_option("--profile", *profile,
                  "write the timing split (read/inflate/parse/map/rules/write) as JSON here");
  cli::add_progress_options(*app, *common);
  app->add_flag("--no-provenance", *no_provenance, "write only the header line of provenance/<clip>.jsonl");
  app->add_option("--max-maps", opt->max_maps, "HD maps kept in memory at once")->capture_default_str();
  app->add_flag("--compact", *compact, "print the summary as one line of JSON");
  auto sync = std::make_shared<std::string>(opt->sync_each_file ? "file" : "run");
  app->add_option("--sync", *sync,
                  "durability: 'run' = atomic renames, one file-system sync before the manifest; "
                  "'file' = fsync every file")
      ->check(CLI::IsMember({"run", "file"}))
      ->capture_default_str();

  auto* merge = app->add_subcommand("merge", "Join the shard manifests of LABELS into LABELS/manifest.json");
  auto merge_dir = std::make_shared<std::string>();
  merge->add_option("LABELS", *merge_dir, "the output folder of the sharded runs")->required();
  merge->add_flag("--compact", *compact, "print the summary as one line of JSON");
  merge->callback([merge_dir, compact] { cli::print_json(merge_manifests(*merge_dir), !*compact); });

  cli::add_examples(
      *app, {
                "dmoe annotate DATA --out LABELS",
                "dmoe annotate DATA --out LABELS --maps DATA/maps --config rules/config/rules_v1.yaml",
                "dmoe annotate DATA --out LABELS --num-shards 8 --shard-index 3 --workers 16",
                "dmoe annotate merge LABELS",
            });

  app->callback([=] {
    if (merge->parsed()) return;
    AnnotateOptions o = *opt;
    o.data_root = *data_root;
    o.out = *out;
    o.maps = *maps;
    o.config = *config;
    o.profile = *profile;
    o.provenance = !*no_provenance;
    o.sync_each_file = *sync == "file";
    const cli::CommonOptions c = cli::resolve_job_shard(*common);
    o.progress = c.progress;
    o.workers = c.workers;
    o.num_shards = c.num_shards;
    o.shard_index = c.shard_index;
    if (!schemes->empty()) {
      o.schemes.clear();
      for (const std::string& s : *schemes) {
        if (s == "none") continue;
        const auto k = labels::scheme_from_name(s);
        if (!k)
          throw Error(
              ExitCode::kUsage, "", "--schemes",
              "unknown scheme '" + s + "' (b2d5, drivemoe6, drivemoe7, scenario13, scenario44, none)");
        o.schemes.push_back(*k);
      }
    }
    cli::print_json(run_annotate(o), !*compact);
  });
}

}  // namespace dmoe::annotate
