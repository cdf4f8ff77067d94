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
#include "dmoe/core/parallel.h"
#include "dmoe/core/progress.h"
#include "dmoe/core/version.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/clip_name.h"
#include "map_cache.h"
#include "town_scheduler.h"

namespace dmoe::annotate {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kManifestFormat = "dmoe-annotate-manifest";

std::string shard_manifest_name(int index, int count) {
  return fmt::format("manifest.shard-{:05d}-of-{:05d}.json", index, count);
}

Json scheme_list(const std::vector<rules::SkillScheme>& v) {
  Json a = Json::array();
  for (auto s : v) a.push_back(rules::scheme_name(s));
  return a;
}

// The manifest from the header fields and the sorted clip records: the same
// function for a single run, a shard and a merge, so the bytes agree.
Json build_manifest(const Json& head, std::vector<Json> records, std::vector<Json> skipped,
                    const Json* shard) {
  auto by_clip = [](const Json& a, const Json& b) {
    return a["clip"].get<std::string>() < b["clip"].get<std::string>();
  };
  std::sort(records.begin(), records.end(), by_clip);
  std::sort(skipped.begin(), skipped.end(), by_clip);
  Json m = Json::object();
  m["format"] = kManifestFormat;
  m["version"] = 1;
  m["tool"] = "dmoe annotate";
  m["tool_version"] = head["tool_version"];
  m["config"] = head["config"];
  m["schemes"] = head["schemes"];
  m["outputs"] = {{"camera_labels", "camera_labels/<clip>.json"},
                  {"scenario_labels", "scenario_labels/<clip>.json (drivemoe7)"},
                  {"skill_labels", "skill_labels/<scheme>/<clip>.json"},
                  {"provenance", "provenance/<clip>.jsonl"}};
  if (shard) m["shard"] = *shard;

  std::size_t frames = 0, with_map = 0, without_map = 0;
  std::map<std::string, std::size_t> map_status;
  std::map<std::string, std::size_t> scenario_status;
  Json cam = Json::object(), skill = Json::object(), rule = Json::object();
  auto add_counts = [](Json& dst, const Json& src) {
    for (auto it = src.begin(); it != src.end(); ++it) {
      if (!dst.contains(it.key())) dst[it.key()] = 0;
      dst[it.key()] = dst[it.key()].get<std::size_t>() + it.value().get<std::size_t>();
    }
  };
  for (const Json& r : records) {
    frames += r["frames"].get<std::size_t>();
    const std::string st = r["map"]["status"].get<std::string>();
    ++map_status[st];
    (st == "loaded" ? with_map : without_map) += 1;
    ++scenario_status[r["scenario_status"].get<std::string>()];
    add_counts(cam, r["camera"]);
    add_counts(skill, r["drivemoe7"]);
    add_counts(rule, r["rules"]);
  }
  m["clips_labelled"] = records.size();
  m["clips_skipped"] = skipped.size();
  m["frames"] = frames;
  Json counts = Json::object();
  counts["camera"] = cam;
  counts["drivemoe7"] = skill;
  counts["rules"] = rule;
  m["counts"] = counts;
  Json maps = Json::object();
  maps["clips_with_map"] = with_map;
  maps["clips_without_map"] = without_map;
  Json ms = Json::object();
  for (const auto& [k, v] : map_status) ms[k] = v;
  maps["status"] = ms;
  m["maps"] = maps;
  Json ss = Json::object();
  for (const auto& [k, v] : scenario_status) ss[k] = v;
  m["scenarios"] = ss;
  m["skipped"] = skipped;
  m["clips"] = records;
  return m;
}

}  // namespace

Json run_annotate(const AnnotateOptions& opt) {
  const auto t_start = Clock::now();
  if (opt.out.empty()) throw Error(ExitCode::kUsage, "", "--out", "an output folder is required");
  if (opt.num_shards < 1) throw Error(ExitCode::kUsage, "", "--num-shards", "must be >= 1");
  if (opt.shard_index < 0 || opt.shard_index >= opt.num_shards)
    throw Error(ExitCode::kUsage, "", "--shard-index",
                fmt::format("must be in [0, {}), got {}", opt.num_shards, opt.shard_index));
  if (opt.workers < 0) throw Error(ExitCode::kUsage, "", "--workers", "must be >= 0");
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
  std::vector<Json> skipped;
  {
    std::set<std::string> names;
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (shard_of(k, opt.num_shards) != opt.shard_index) continue;
      const std::string name = all[k].filename().string();
      if (!names.insert(name).second) {
        skipped.push_back(
            {{"clip", name},
             {"reason", "duplicate clip folder name: " + relative_message(all[k].string(), opt.data_root)}});
        continue;
      }
      mine.push_back(all[k]);
    }
  }

  for (const char* d : {"camera_labels", "scenario_labels", "provenance"})
    fs::create_directories(opt.out / d, ec);
  for (auto s : ctx.schemes) fs::create_directories(opt.out / "skill_labels" / rules::scheme_name(s), ec);
  if (!fs::is_directory(opt.out / "provenance", ec))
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

  std::vector<Json> records;
  std::size_t frames = 0;
  for (ClipOutcome& o : outcomes) {
    if (o.name.empty()) continue;
    if (o.ok) {
      frames += o.frames;
      records.push_back(std::move(o.record));
    } else {
      skipped.push_back({{"clip", o.name}, {"reason", o.skip_reason}});
    }
  }
  Json head = Json::object();
  head["tool_version"] = version();
  head["config"] = {{"name", cfg.name},
                    {"schema_version", cfg.schema_version},
                    {"hash", ctx.config_hash},
                    {"values", rules::to_json(cfg)}};
  head["schemes"] = scheme_list(ctx.schemes);
  Json shard;
  const Json* shard_ptr = nullptr;
  std::string manifest_name = "manifest.json";
  if (opt.num_shards > 1) {
    shard = {{"index", opt.shard_index}, {"count", opt.num_shards}, {"clips_total", all.size()}};
    shard_ptr = &shard;
    manifest_name = shard_manifest_name(opt.shard_index, opt.num_shards);
  }
  const Json manifest = build_manifest(head, records, skipped, shard_ptr);
  const auto t_sync = Clock::now();
  if (!opt.sync_each_file) sync_filesystem(opt.out);  // the label files are durable before the manifest
  const double sync_s = std::chrono::duration<double>(Clock::now() - t_sync).count();
  write_file_atomic(opt.out / manifest_name, manifest.dump(2) + "\n");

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
  s["clips_labelled"] = records.size();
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
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("manifest.shard-", 0) == 0 && n.size() > 5 && n.substr(n.size() - 5) == ".json")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw_no_input(dir.string(), "no manifest.shard-*.json files to merge");
  Json head;
  int count = -1;
  std::set<int> seen;
  std::vector<Json> records, skipped;
  for (const fs::path& f : files) {
    Json m;
    try {
      m = Json::parse(read_file(f));
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw_data_error(f.string(), "", std::string("not valid JSON: ") + e.what());
    }
    if (!m.is_object() || m.value("format", "") != kManifestFormat || !m.contains("shard"))
      throw_data_error(f.string(), "format", "not a dmoe annotate shard manifest");
    Json h = Json::object();
    h["tool_version"] = m["tool_version"];
    h["config"] = m["config"];
    h["schemes"] = m["schemes"];
    const int c = m["shard"].value("count", -1), i = m["shard"].value("index", -1);
    if (head.is_null()) {
      head = h;
      count = c;
    } else {
      if (h["tool_version"] != head["tool_version"])
        throw_data_error(f.string(), "tool_version", "differs from the other shards");
      if (h["config"]["hash"] != head["config"]["hash"])
        throw_data_error(f.string(), "config.hash", "differs from the other shards (different rules config)");
      if (h["schemes"] != head["schemes"])
        throw_data_error(f.string(), "schemes", "differs from the other shards");
      if (c != count) throw_data_error(f.string(), "shard.count", "differs from the other shards");
    }
    if (i < 0 || i >= count || !seen.insert(i).second)
      throw_data_error(f.string(), "shard.index", "invalid or repeated shard index");
    for (const Json& r : m["clips"]) records.push_back(r);
    for (const Json& r : m["skipped"]) skipped.push_back(r);
  }
  if (static_cast<int>(seen.size()) != count) {
    std::string missing;
    for (int i = 0; i < count; ++i)
      if (!seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    throw_data_error(dir.string(), "shards",
                     fmt::format("{} of {} shards present; missing: {}", seen.size(), count, missing));
  }
  const Json manifest = build_manifest(head, records, skipped, nullptr);
  write_file_atomic(dir / "manifest.json", manifest.dump(2) + "\n");
  Json s = Json::object();
  s["command"] = "annotate merge";
  s["manifest"] = (dir / "manifest.json").string();
  s["shards"] = count;
  s["clips_labelled"] = manifest["clips_labelled"];
  s["clips_skipped"] = manifest["clips_skipped"];
  s["frames"] = manifest["frames"];
  return s;
}

}  // namespace dmoe::annotate
