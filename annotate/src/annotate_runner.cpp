#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "clip_labeller.h"
#include "dmoe/annotate/annotate.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/option_check.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/progress.h"
#include "dmoe/core/version.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/clip_name.h"
#include "dmoe/labels/layout.h"
#include "dmoe/labels/manifest.h"
#include "map_cache.h"
#include "town_scheduler.h"

namespace dmoe::annotate {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<std::string> scheme_list(const std::vector<labels::SkillScheme>& v) {
  std::vector<std::string> a;
  for (auto s : v) a.emplace_back(labels::scheme_name(s));
  return a;
}

}  // namespace

void AnnotateOptions::validate() const {
  options::require(!data_root.empty(), "DATA_ROOT", "a data root is required");
  options::require(!out.empty(), "--out", "an output folder is required");
  options::part("--num-shards", num_shards, "--shard-index", shard_index);
  options::at_least("--workers", workers, 0);
  options::at_least("--max-maps", max_maps, 1);
}

Json run_annotate(const AnnotateOptions& opt) {
  const auto t_start = Clock::now();
  opt.validate();
  std::error_code ec;
  if (!fs::is_directory(opt.data_root, ec))
    throw_no_input(opt.data_root.string(), "no such data root folder");

  const rules::RulesConfig cfg =
      opt.config.empty() ? rules::RulesConfig::defaults() : rules::load_rules_config(opt.config);
  RunContext ctx;
  ctx.config = &cfg;
  ctx.config_hash = rules::config_hash(cfg);
  {
    std::set<rules::SkillScheme> seen;
    for (auto s : opt.schemes)
      if (seen.insert(s).second) ctx.schemes.push_back(s);
  }
  ctx.data_root = opt.data_root;
  ctx.out = opt.out;
  ctx.strict = opt.strict;
  ctx.force = opt.force;
  ctx.provenance = opt.provenance;
  ctx.durability = opt.sync_each_file ? Durability::kFsync : Durability::kDeferred;

  fs::path maps_dir = opt.maps;
  if (maps_dir.empty() && fs::is_directory(opt.data_root / "maps", ec)) maps_dir = opt.data_root / "maps";
  if (!opt.maps.empty() && !fs::is_directory(opt.maps, ec))
    throw_no_input(opt.maps.string(), "no such maps folder");
  MapCache maps(maps_dir, opt.max_maps);
  ctx.maps = &maps;

  // Clips, sorted by path; a repeated folder name is skipped (outputs are keyed by it).
  const std::vector<fs::path> all = dataset::discover_clips(opt.data_root);
  std::vector<fs::path> mine;
  std::vector<labels::SkippedClip> skipped;
  {
    std::set<std::string> names;
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (shard_of(k, opt.num_shards) != opt.shard_index) continue;
      const std::string name = all[k].filename().string();
      if (!names.insert(name).second) {
        skipped.push_back(
            {name, "duplicate clip folder name: " + relative_message(all[k].string(), opt.data_root)});
        continue;
      }
      mine.push_back(all[k]);
    }
  }

  for (std::string_view d : {labels::kCameraLabelsDir, labels::kScenarioLabelsDir, labels::kProvenanceDir})
    fs::create_directories(opt.out / d, ec);
  for (auto s : ctx.schemes)
    fs::create_directories(opt.out / labels::skill_label_dir(labels::scheme_name(s)), ec);
  if (!fs::is_directory(opt.out / labels::kProvenanceDir, ec))
    throw Error(ExitCode::kCantCreate, opt.out.string(), "", "cannot create the output folders");

  // Work order: by town (maps stay hot, workers load different towns at
  // once, see TownScheduler); results go back to sorted order.
  std::vector<std::string> towns(mine.size());
  for (std::size_t i = 0; i < mine.size(); ++i)
    if (const auto n =
            dataset::try_parse_clip_name(mine[i].filename().string(), dataset::ParseMode::kTolerant))
      towns[i] = n->town;

  const int workers = resolve_workers(opt.workers, mine.size());
  Progress progress("annotate", mine.size(), 0, "frames", static_cast<ProgressMode>(opt.progress));

  std::vector<ClipOutcome> outcomes(mine.size());
  TownScheduler schedule(towns, workers);
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::size_t reused = 0, fresh_frames = 0;
  StageTimes total;

  auto worker = [&](int w) {
    ClipLabeller lab(ctx);
    for (;;) {
      if (stop.load()) return;
      const std::optional<std::size_t> next = schedule.next(w);
      if (!next) return;
      const std::size_t i = *next;
      ClipOutcome o = lab.run(mine[i]);
      std::lock_guard<std::mutex> lock(mu);
      reused += o.reused ? 1 : 0;
      fresh_frames += o.reused ? 0 : o.frames;
      total.add(o.times);
      if (!o.ok && opt.strict) stop.store(true);
      progress.item_done(o.frames);
      outcomes[i] = std::move(o);
    }
  };
  run_workers(workers, worker);
  const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();

  if (opt.strict)
    for (const ClipOutcome& o : outcomes)
      if (!o.ok && !o.name.empty()) {
        // A bad clip is bad input (65); a failed write keeps its own code.
        const bool io = o.exit_code == static_cast<int>(ExitCode::kCantCreate) ||
                        o.exit_code == static_cast<int>(ExitCode::kIoErr);
        const int code = io ? o.exit_code : static_cast<int>(ExitCode::kDataErr);
        throw Error(static_cast<ExitCode>(code), o.name, "",
                    "clip not labelled (--strict): " + o.skip_reason);
      }

  labels::Manifest manifest;
  std::size_t frames = 0;
  for (ClipOutcome& o : outcomes) {
    if (o.name.empty()) continue;
    if (o.ok) {
      frames += o.frames;
      manifest.clips.push_back(std::move(o.record));
    } else {
      skipped.push_back({o.name, o.skip_reason});
    }
  }
  const std::size_t labelled = manifest.clips.size();
  manifest.tool_version = version();
  manifest.config = {cfg.name, cfg.schema_version, ctx.config_hash, rules::to_json(cfg)};
  manifest.schemes = scheme_list(ctx.schemes);
  manifest.skipped = skipped;
  std::string manifest_name(labels::kManifestFile);
  if (opt.num_shards > 1) {
    manifest.shard = labels::ShardRef{opt.shard_index, opt.num_shards, all.size()};
    manifest_name = labels::shard_manifest_name(opt.shard_index, opt.num_shards);
  }
  const std::string manifest_text = labels::format_manifest(std::move(manifest));
  const auto t_sync = Clock::now();
  if (!opt.sync_each_file) sync_filesystem(opt.out);  // the label files are durable before the manifest
  const double sync_s = std::chrono::duration<double>(Clock::now() - t_sync).count();
  write_file_atomic(opt.out / manifest_name, manifest_text);

  Json prof = Json::object();
  const double t_sum = total.total();
  prof["workers"] = workers;
  prof["clips"] = mine.size();
  prof["clips_reused"] = reused;
  prof["frames"] = frames;
  prof["frames_labelled_now"] = fresh_frames;
  prof["wall_s"] = wall;
  prof["frames_per_s"] = wall > 0 ? static_cast<double>(frames) / wall : 0.0;
  prof["cpu_s"] = total.cpu;
  // Throughput of `workers` cores without contention from other processes.
  prof["frames_per_cpu_s"] = total.cpu > 0 ? static_cast<double>(fresh_frames) / total.cpu : 0.0;
  prof["sync_s"] = sync_s;
  prof["map_load_s"] = total.map_load;  // thread seconds loading HD maps (once per town), not in split_s
  Json split = {{"read_s", total.read}, {"inflate_s", total.inflate}, {"parse_s", total.parse},
                {"map_s", total.map},   {"rules_s", total.rules},     {"write_s", total.write}};
  prof["split_s"] = split;
  Json share = Json::object();
  for (auto it = split.begin(); it != split.end(); ++it)
    share[it.key().substr(0, it.key().size() - 2)] = t_sum > 0 ? it.value().get<double>() / t_sum : 0.0;
  prof["split_share"] = share;
  const double ingest = total.read + total.inflate + total.parse;
  prof["rules_and_write_over_ingest"] = ingest > 0 ? (total.map + total.rules + total.write) / ingest : 0.0;
  if (!opt.profile.empty()) write_file_atomic(opt.profile, prof.dump(2) + "\n");

  Json s = Json::object();
  s["command"] = "annotate";
  s["data_root"] = opt.data_root.string();
  s["out"] = opt.out.string();
  s["maps"] = maps_dir.string();
  s["manifest"] = (opt.out / manifest_name).string();
  s["config_hash"] = ctx.config_hash;
  s["clips_found"] = all.size();
  s["clips_in_shard"] = mine.size();
  s["clips_labelled"] = labelled;
  s["clips_reused"] = reused;
  s["clips_skipped"] = skipped.size();
  s["frames"] = frames;
  s["profile"] = prof;
  return s;
}

Json merge_manifests(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw_no_input(dir.string(), "no such labels folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (labels::is_shard_manifest_name(e.path().filename().string())) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw_no_input(dir.string(), "no manifest.shard-*.json files to merge");
  std::optional<labels::Manifest> merged;
  std::set<int> seen;
  for (const fs::path& f : files) {
    labels::Manifest m = labels::read_manifest(f);
    if (!m.shard) throw_data_error(f.string(), "shard", "not a dmoe annotate shard manifest");
    const int i = m.shard->index;
    if (!merged) {
      merged = labels::Manifest{m.tool_version, m.config, m.schemes, m.shard, {}, {}};
    } else {
      if (m.tool_version != merged->tool_version)
        throw_data_error(f.string(), "tool_version", "differs from the other shards");
      if (m.config.hash != merged->config.hash)
        throw_data_error(f.string(), "config.hash", "differs from the other shards (different rules config)");
      if (m.schemes != merged->schemes)
        throw_data_error(f.string(), "schemes", "differs from the other shards");
      if (m.shard->count != merged->shard->count)
        throw_data_error(f.string(), "shard.count", "differs from the other shards");
    }
    if (i < 0 || i >= merged->shard->count || !seen.insert(i).second)
      throw_data_error(f.string(), "shard.index", "invalid or repeated shard index");
    for (labels::ClipRecord& r : m.clips) merged->clips.push_back(std::move(r));
    for (labels::SkippedClip& r : m.skipped) merged->skipped.push_back(std::move(r));
  }
  const int count = merged->shard->count;
  if (static_cast<int>(seen.size()) != count) {
    std::string missing;
    for (int i = 0; i < count; ++i)
      if (!seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    throw_data_error(dir.string(), "shards",
                     fmt::format("{} of {} shards present; missing: {}", seen.size(), count, missing));
  }
  merged->shard.reset();
  std::uint64_t frames = 0;
  for (const labels::ClipRecord& r : merged->clips) frames += r.frames;
  const std::size_t labelled = merged->clips.size(), skipped = merged->skipped.size();
  const fs::path out = dir / labels::kManifestFile;
  write_file_atomic(out, labels::format_manifest(std::move(*merged)));
  Json s = Json::object();
  s["command"] = "annotate merge";
  s["manifest"] = out.string();
  s["shards"] = count;
  s["clips_labelled"] = labelled;
  s["clips_skipped"] = skipped;
  s["frames"] = frames;
  return s;
}

}  // namespace dmoe::annotate
