// finalize(): once every shard of the stored plan has its record, the
// per-split totals, stats.json (from the train shards' values) and
// manifest.json (build_internal.h).
#include <spdlog/spdlog.h>

#include <map>
#include <set>
#include <utility>

#include "build_internal.h"
#include "dmoe/core/version.h"
#include "dmoe/shards/clip_samples.h"
#include "dmoe/shards/manifest.h"
#include "dmoe/shards/sample.h"
#include "dmoe/shards/stats.h"

namespace dmoe::shards::builder {
namespace fs = std::filesystem;

namespace {

// Count objects added up: numbers, arrays element by element, objects key by
// key (null: nothing yet).
Json add_counts(Json a, const Json& b) {
  if (a.is_null()) return b;
  if (a.is_number()) return a.get<std::uint64_t>() + b.get<std::uint64_t>();
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = add_counts(a[i], b[i]);
    return a;
  }
  for (auto it = b.begin(); it != b.end(); ++it)
    a[it.key()] = add_counts(a.contains(it.key()) ? a[it.key()] : Json(), it.value());
  return a;
}

// The shard records of a complete plan, gathered for the manifest.
struct Records {
  Json shards = Json::array();   // the records, plan order, without their skipped_clips
  Json splits = Json::object();  // per split: shards, samples, clips, label counts, shard files
  std::vector<fs::path> train_values;
  std::map<std::pair<std::string, std::string>, bool> skipped;  // (clip, reason): the plan's and the shards'
  std::uint64_t train_samples = 0, nonfinite = 0;
};

// Adds one shard record to its split's totals.
void add_to_split(Json& sp, const Json& rec, const std::string& name) {
  if (sp.is_null()) {
    sp = {{"shards", 0},
          {"samples", 0},
          {"clips", 0},
          {"camera_labels", nullptr},
          {"camera_ids", nullptr},
          {"skills", nullptr},
          {"shard_files", Json::array()}};
  }
  sp["shards"] = sp["shards"].get<std::uint64_t>() + 1;
  sp["samples"] = sp["samples"].get<std::uint64_t>() + rec["samples"].get<std::uint64_t>();
  sp["camera_labels"] = add_counts(sp["camera_labels"], rec["camera_labels"]);
  sp["camera_ids"] = add_counts(sp["camera_ids"], rec["camera_ids"]);
  sp["skills"] = add_counts(sp["skills"], rec["skills"]);
  sp["shard_files"].push_back(name);
}

Records gather_records(const fs::path& out, const Json& plan) {
  Records r;
  for (const Json& s : plan["skipped_clips"])
    r.skipped[{s["clip"].get<std::string>(), s["reason"].get<std::string>()}] = true;
  for (const Json& s : plan["shards"]) {
    const std::string name = s["name"].get<std::string>();
    Json rec = parse_json_file(done_file(out, name));
    for (const Json& k : rec["skipped_clips"])
      r.skipped[{k["clip"].get<std::string>(), k["reason"].get<std::string>()}] = true;
    rec.erase("skipped_clips");
    const std::string split = rec["split"].get<std::string>();
    add_to_split(r.splits[split], rec, name);
    r.nonfinite += rec["nonfinite_values"].get<std::uint64_t>();
    if (split == "train") {
      r.train_values.push_back(values_file(out, name));
      r.train_samples += rec["samples"].get<std::uint64_t>();
    }
    r.shards.push_back(rec);
  }
  // Clips per split: those with at least one written sample.
  std::map<std::string, std::set<std::string>> clips_by_split;
  for (const Json& rec : r.shards)
    for (const Json& c : rec["clips"])
      clips_by_split[rec["split"].get<std::string>()].insert(c.get<std::string>());
  for (auto it = r.splits.begin(); it != r.splits.end(); ++it)
    it.value()["clips"] = clips_by_split[it.key()].size();
  return r;
}

// manifest.json's "schema": key, members, arrays, field names, views, ids, schemes.
Json schema_json(const Json& config) {
  Json schemes = Json::array();
  for (const Json& s : config["schemes"]) schemes.push_back({{"name", s["name"]}, {"classes", s["classes"]}});
  Json arrays = {{"state.npy", {{"dtype", "<f4"}, {"shape", {kHistoryFrames, kStateDim}}}},
                 {"nav.npy", {{"dtype", "<f4"}, {"shape", {2}}}},
                 {"traj.npy", {{"dtype", "<f4"}, {"shape", {config["horizon"], 2}}}},
                 {"boxes.npy", {{"dtype", "<f4"}, {"shape", {"K", config["horizon"], kBoxFields}}}}};
  return {{"key", "<clip>/<frame:05d>"},
          {"members", kMemberExtensions},
          {"arrays", arrays},
          {"state_fields",
           {"speed", "acc_x", "acc_y", "acc_z", "angvel_x", "angvel_y", "angvel_z", "rel_heading",
            "target_far_x", "target_far_y"}},
          {"box_fields", {"x", "y", "half_length", "half_width", "yaw", "valid"}},
          {"views",
           {"rgb_front.jpg", "rgb_front_prev.jpg", "rgb_front_left.jpg", "rgb_front_right.jpg",
            "rgb_back.jpg", "rgb_back_left.jpg", "rgb_back_right.jpg"}},
          {"camera_ids", labels::candidate_view_names()},
          {"schemes", schemes}};
}

Json manifest_json(const Json& plan, Records& r) {
  const Json& config = plan["config"];
  Json m;
  m["format"] = kManifestFormat;
  m["tool"] = {{"name", "dmoe"}, {"version", dmoe::version()}};
  m["config"] = config;
  m["config_hash"] = plan["config_hash"];
  m["schema"] = schema_json(config);
  m["splits"] = std::move(r.splits);
  m["shards"] = std::move(r.shards);
  Json sk = Json::array();
  for (const auto& [k, v] : r.skipped) sk.push_back({{"clip", k.first}, {"reason", k.second}});
  m["skipped_clips"] = sk;
  m["nonfinite_values"] = r.nonfinite;
  m["notes"] = plan["notes"];
  m["stats"] = {{"file", kStatsFile}, {"split", "train"}, {"samples", r.train_samples}};
  return m;
}

}  // namespace

std::vector<std::string> finalize(const fs::path& out, Durability dur) {
  const Json plan = parse_json_file(plan_file(out));
  std::vector<std::string> missing;
  for (const Json& s : plan["shards"])
    if (!shard_done(out, s["name"].get<std::string>())) missing.push_back(s["name"].get<std::string>());
  if (!missing.empty()) return missing;

  Records r = gather_records(out, plan);
  const auto summary = summarize_values(r.train_values);
  const Json stats = stats_json(summary, plan["config"]["horizon"].get<int>(), r.train_samples);
  if (r.train_samples == 0)
    spdlog::warn("{}: the train split is empty; stats.json has null ranges", out.string());
  const Json m = manifest_json(plan, r);
  write_file_atomic(out / kStatsFile, dump(stats), dur);
  write_file_atomic(out / kManifestFile, dump(m), dur);
  std::error_code ec;
  fs::remove_all(build_dir(out) / "tmp", ec);  // partial files of killed runs
  return {};
}

}  // namespace dmoe::shards::builder
