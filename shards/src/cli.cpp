#include "dmoe/shards/cli.h"

#include <memory>
#include <tuple>

#include "dmoe/core/cli.h"
#include "dmoe/core/error.h"
#include "dmoe/shards/dataset_builder.h"
#include "dmoe/shards/manifest.h"

namespace dmoe::shards {
void register_cli(CLI::App& root) {
  auto* ds = root.add_subcommand("dataset", "Build, verify and merge WebDataset training shards");
  ds->require_subcommand(1);

  // ---- build (defaults: BuildConfig's; bounds: BuildConfig::validate(), called by build_dataset)
  auto cfg = std::make_shared<BuildConfig>();
  auto resize = std::make_shared<std::string>();
  auto val_list = std::make_shared<std::string>();
  auto split_file = std::make_shared<std::string>();
  auto* b = ds->add_subcommand("build",
                               "Turn clips + labels into shards, manifest.json and stats.json (resumable)");
  b->add_option("DATA_ROOT", cfg->data_root, "folder of clips (root/<Clip>/anno or root/v1/<Clip>/anno)")
      ->required();
  b->add_option("--labels", cfg->labels,
                "labels folder: camera_labels/, scenario_labels/, skill_labels/<scheme>/")
      ->required();
  b->add_option("--out", cfg->out, "output folder")->required();
  b->add_option("--horizon", cfg->horizon,
                "future waypoints per sample (DriveMoE: 10 closed loop, 20 open loop)")
      ->capture_default_str();
  b->add_option(
      "--val-list", *val_list,
      "validation clips: the official split JSON format or one clip name per line (default: the official "
      "Bench2Drive-Base split)");
  b->add_option("--split-file", *split_file,
                "split JSON ({\"val\": [\"v1/<Clip>\", …]}) instead of the official one");
  b->add_option("--shard-size", cfg->shard_size_mb, "target shard size in MiB")->capture_default_str();
  b->add_option("--seed", cfg->seed, "shuffle seed (clips across shards, samples within a shard)")
      ->capture_default_str();
  auto common = std::make_shared<cli::CommonOptions>();
  cli::add_workers_option(*b, *common, "worker threads");
  cli::add_job_shard_options(*b, *common, "shards");
  cli::add_progress_options(*b, *common);
  b->add_option("--resize", *resize,
                "re-encode images at WIDTHxHEIGHT (default: JPEG bytes passed through untouched)");
  b->add_option("--jpeg-quality", cfg->jpeg_quality, "JPEG quality when re-encoding")->capture_default_str();
  b->add_option("--box-radius", cfg->box_radius, "metres: actors nearer than this get future boxes")
      ->capture_default_str();
  b->add_option("--max-boxes", cfg->max_boxes, "at most this many actors per sample")->capture_default_str();
  b->add_flag("--strict", cfg->strict,
              "a bad clip (labels, gaps, missing images, bad anno) is an error, not a skip");
  b->add_flag(
      "!--no-fsync", cfg->fsync,
      "scratch storage: do not wait for the disk (shards are still written to a temp name and renamed, "
      "so a killed build resumes; after a power loss `dmoe dataset verify` finds damaged shards)");
  b->add_flag("!--no-direct-io", cfg->direct_io,
              "write shards through the page cache instead of with O_DIRECT (for file systems where direct "
              "I/O is slow; the bytes are the same)");
  cli::add_examples(
      *b, {"dmoe dataset build data/bench2drive --labels labels --out shards",
           "dmoe dataset build data/bench2drive --labels labels --out shards --horizon 20 --shard-size 512",
           "sbatch --array=0-15 --wrap 'dmoe dataset build data --labels labels --out shards'"});
  b->callback([cfg, resize, val_list, split_file, common] {
    BuildConfig c = *cfg;
    const cli::CommonOptions o = cli::resolve_job_shard(*common);
    c.threads = o.workers;
    c.num_parts = o.num_shards;
    c.part_index = o.shard_index;
    c.progress = o.progress;
    if (!val_list->empty()) c.val_list = *val_list;
    if (!split_file->empty()) c.split_file = *split_file;
    if (!resize->empty())
      std::tie(c.resize_width, c.resize_height) = cli::parse_resolution(*resize, "--resize");
    cli::print_json(build_dataset(c));
  });

  // ---- verify
  auto vdir = std::make_shared<std::string>();
  auto vcommon = std::make_shared<cli::CommonOptions>();
  auto vdecode = std::make_shared<bool>(false);
  auto* v = ds->add_subcommand(
      "verify", "Check shard hashes, sizes, sample schema and label counts against manifest.json");
  v->add_option("DIR", *vdir, "shard folder")->required();
  cli::add_workers_option(*v, *vcommon, "worker threads");
  v->add_flag("--decode", *vdecode, "also decode every JPEG");
  cli::add_examples(*v, {"dmoe dataset verify shards"});
  v->callback([vdir, vcommon, vdecode] {
    const Json r = verify_dataset(*vdir, vcommon->workers, *vdecode);
    cli::print_json(r);
    if (!r["ok"].get<bool>())
      throw Error(ExitCode::kDataErr, *vdir, "",
                  std::to_string(r["problems"].size()) +
                      " problem(s), first: " + r["problems"][0].get<std::string>());
  });

  // ---- merge
  auto mout = std::make_shared<std::string>();
  auto mparts = std::make_shared<std::vector<std::string>>();
  auto* m = ds->add_subcommand(
      "merge", "Join the parts of a build (--num-shards) and write manifest.json + stats.json");
  m->add_option("DIR", *mout, "output folder (may already hold some parts)")->required();
  m->add_option("PARTS", *mparts,
                "other folders holding parts of the same build (their shards are moved into DIR)");
  cli::add_examples(*m,
                    {"dmoe dataset merge shards", "dmoe dataset merge shards /scratch/part0 /scratch/part1"});
  m->callback([mout, mparts] {
    std::vector<std::filesystem::path> parts(mparts->begin(), mparts->end());
    cli::print_json(merge_dataset(*mout, parts));
  });
}

}  // namespace dmoe::shards
