#include "dmoe/annotate/cli.h"

#include <cstdlib>
#include <memory>
#include <string>

#include "dmoe/annotate/annotate.h"
#include "dmoe/core/cli.h"
#include "dmoe/core/error.h"

namespace dmoe::annotate {
namespace {

// SLURM job arrays: the shard defaults (index relative to SLURM_ARRAY_TASK_MIN).
bool env_int(const char* name, int& out) {
  const char* v = std::getenv(name);
  if (!v || !*v) return false;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end != '\0' || x < 0 || x > 1000000) return false;
  out = static_cast<int>(x);
  return true;
}

}  // namespace

void register_cli(CLI::App& root) {
  auto* app = root.add_subcommand("annotate",
                                  "Label Bench2Drive clips for the DriveMoE routers (camera view + skill)");
  auto opt = std::make_shared<AnnotateOptions>();
  auto data_root = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto maps = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  auto profile = std::make_shared<std::string>();
  auto schemes = std::make_shared<std::vector<std::string>>();
  auto num_shards = std::make_shared<int>(-1);
  auto shard_index = std::make_shared<int>(-1);
  auto no_progress = std::make_shared<bool>(false);
  auto progress = std::make_shared<bool>(false);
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
  app->add_option("--workers,-j", opt->workers, "parallel clips (default: all cores)");
  app->add_flag("--strict", opt->strict, "stop at the first bad clip or unknown scenario (exit 65)");
  app->add_option("--num-shards", *num_shards,
                  "split the clips into N shards (default: $SLURM_ARRAY_TASK_COUNT or 1)");
  app->add_option("--shard-index", *shard_index,
                  "label shard I of N (default: $SLURM_ARRAY_TASK_ID - $SLURM_ARRAY_TASK_MIN, or 0)");
  app->add_flag("--force", opt->force, "relabel clips whose outputs already exist with the same config hash");
  app->add_option("--profile", *profile,
                  "write the timing split (read/inflate/parse/map/rules/write) as JSON here");
  app->add_flag("--progress", *progress, "progress lines on stderr even when it is not a terminal");
  app->add_flag("--no-progress", *no_progress, "no progress output");
  app->add_flag("--no-provenance", *no_provenance, "write only the header line of provenance/<clip>.jsonl");
  app->add_option("--max-maps", opt->max_maps, "HD maps kept in memory at once (default 4)");
  app->add_flag("--compact", *compact, "print the summary as one line of JSON");
  auto sync = std::make_shared<std::string>("run");
  app->add_option("--sync", *sync,
                  "durability: 'run' (default) = atomic renames, one file-system sync before the manifest; "
                  "'file' = fsync every file")
      ->check(CLI::IsMember({"run", "file"}));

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
    if (data_root->empty()) throw Error(ExitCode::kUsage, "", "DATA_ROOT", "a data root is required");
    if (out->empty()) throw Error(ExitCode::kUsage, "", "--out", "an output folder is required");
    AnnotateOptions o = *opt;
    o.data_root = *data_root;
    o.out = *out;
    o.maps = *maps;
    o.config = *config;
    o.profile = *profile;
    o.provenance = !*no_provenance;
    o.sync_each_file = *sync == "file";
    o.progress = *no_progress ? 0 : (*progress ? 1 : -1);
    if (!schemes->empty()) {
      o.schemes.clear();
      for (const std::string& s : *schemes) {
        if (s == "none") continue;
        const auto k = rules::scheme_from_name(s);
        if (!k)
          throw Error(
              ExitCode::kUsage, "", "--schemes",
              "unknown scheme '" + s + "' (b2d5, drivemoe6, drivemoe7, scenario13, scenario44, none)");
        o.schemes.push_back(*k);
      }
    }
    int n = *num_shards, i = *shard_index;
    if (n < 0 && !env_int("SLURM_ARRAY_TASK_COUNT", n)) n = 1;
    if (i < 0) {
      int id = 0, lo = 0;
      if (env_int("SLURM_ARRAY_TASK_ID", id)) {
        if (env_int("SLURM_ARRAY_TASK_MIN", lo) && lo <= id) id -= lo;
        i = id;
      } else {
        i = 0;
      }
    }
    o.num_shards = n;
    o.shard_index = i;
    cli::print_json(run_annotate(o), !*compact);
  });
}

}  // namespace dmoe::annotate
