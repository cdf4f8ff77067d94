// Internals of `dmoe dataset build` (dataset_builder.h), shared by its stages:
//
//   build_plan.cpp      make_plan(): splits, the survey of every clip, shards
//                       cut from the kept clips, the plan (.build/plan.json)
//   shard_writer.cpp    write_shard() / complete_shard(): one shard's samples
//                       into its tar, then its file and record in place;
//                       shard_done(): whether a shard needs no rewrite
//   build_finalize.cpp  finalize(): manifest.json and stats.json from the
//                       plan and the shard records
//   dataset_builder.cpp build_dataset() / merge_dataset(): the stages in order
//
// The build folder: OUT/.build/plan.json, .build/done/<shard>.json (records),
// .build/values/<shard>.f32 (train values for the stats), .build/tmp/<shard>.partial.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/core/file_io.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/dataset/clip_name.h"
#include "dmoe/shards/dataset_builder.h"
#include "dmoe/shards/label_store.h"
#include "dmoe/shards/tar_writer.h"

namespace dmoe::shards::builder {

// ---------------------------------------------------------------- build folder

std::filesystem::path build_dir(const std::filesystem::path& out);
std::filesystem::path plan_file(const std::filesystem::path& out);
std::filesystem::path done_file(const std::filesystem::path& out, const std::string& shard);
std::filesystem::path values_file(const std::filesystem::path& out, const std::string& shard);
std::filesystem::path partial_file(const std::filesystem::path& out, const std::string& shard);

// A JSON file (at most 1 GiB); Error(kDataErr, path) when it does not parse.
Json parse_json_file(const std::filesystem::path& p);
// The build's JSON files as written: indent 1, UTF-8 checked, newline at the end.
std::string dump(const Json& j);

// How the build's small files reach the disk: fsync, or (--no-fsync) not.
Durability durability(const BuildConfig& c);
double seconds_since(std::chrono::steady_clock::time_point t);

// ---------------------------------------------------------------- plan

struct ClipEntry {
  std::string name;
  std::filesystem::path dir;
  std::string split;
  long long frames = 0;
  long long samples = 0;
  double sample_bytes = 0;  // estimated tar bytes per sample
  std::optional<dataset::ClipName> parsed;
};

struct Skip {
  std::string clip, reason;
};

// Samples first … first + count - 1 of plan.clips[clip].
struct Piece {
  std::size_t clip;
  long long first, count;
};

struct ShardSpec {
  std::string name, split;
  std::vector<Piece> pieces;
  long long samples = 0;
};

struct Plan {
  Json config;
  std::string config_hash;       // sha256 of config.dump()
  std::vector<ClipEntry> clips;  // kept clips, by name
  std::vector<ShardSpec> shards;
  std::vector<Skip> skipped;  // by (clip, reason)
  Json json;                  // what .build/plan.json holds
};

// The whole plan, computed before anything is written (dataset_builder.h:
// determinism). `threads` survey the clips; the plan does not depend on them.
// --strict: Error(kDataErr) for the first bad clip in discovery order.
Plan make_plan(const BuildConfig& c, const LabelStore& labels, int threads);

// ---------------------------------------------------------------- one shard

struct ShardContext {
  const BuildConfig* config;
  const Plan* plan;
  const LabelStore* labels;
};

// A shard whose samples are all handed to its TarWriter, which is finishing
// (draining, fsync) in its own threads; complete_shard() waits for it,
// renames the file to its final name and writes the records.
struct ShardDraft {
  std::unique_ptr<TarWriter> tar;
  std::filesystem::path tmp, out;
  std::string name, split, values;
  Json rec;
  double prepare_s = 0, tar_s = 0;
};

// Writes one shard's samples (the finisher completes it with complete_shard):
// every piece is read first, a piece that fails (labels, anno) is skipped
// (--strict: the error of the first such piece), the samples of the others
// are written in their shuffled order.
ShardDraft write_shard(const ShardContext& ctx, const ShardSpec& spec);
// Waits for the shard's writer (drained, fsynced, closed), gives the file its
// final name and writes the records; returns the record.
Json complete_shard(const BuildConfig& c, ShardDraft& d);
// A shard whose record exists and whose file has the recorded size.
bool shard_done(const std::filesystem::path& out, const std::string& name);

// ---------------------------------------------------------------- finalize

// Writes stats.json and manifest.json when every shard of the stored plan is
// done. Returns the list of shards still missing (nothing written then).
// `dur`: kDeferred for a --no-fsync build (an fsync here would flush
// all its shards).
std::vector<std::string> finalize(const std::filesystem::path& out, Durability dur = Durability::kFsync);

}  // namespace dmoe::shards::builder
