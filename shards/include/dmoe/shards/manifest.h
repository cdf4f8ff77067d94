// manifest.json of a shard folder (written by the builder; README.md lists
// every field) and the per-shard records it is assembled from.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::shards {

inline constexpr const char* kManifestFormat = "dmoe-shards-v1";
inline constexpr const char* kManifestFile = "manifest.json";
inline constexpr const char* kStatsFile = "stats.json";

struct ShardInfo {
  std::string name;   // "train-000000.tar"
  std::string split;  // "train"
  std::uint64_t samples = 0;
  std::uint64_t bytes = 0;
  std::string sha256;
  Json record;  // the full per-shard record (label counts, clips, ...)
};

struct SchemeInfo {
  std::string name;
  std::vector<std::string> classes;
};

class Manifest {
 public:
  // Reads DIR/manifest.json. Error(kNoInput) when missing (an unfinished
  // build), Error(kDataErr, file, field) when malformed or of another format.
  static Manifest load(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const Json& json() const { return json_; }
  int horizon() const { return horizon_; }
  const std::vector<ShardInfo>& shards() const { return shards_; }
  const std::vector<SchemeInfo>& schemes() const { return schemes_; }
  // Paths of a split's shards in manifest (= name) order; all when split is empty.
  std::vector<std::filesystem::path> shard_paths(std::string_view split = {}) const;
  std::uint64_t samples(std::string_view split = {}) const;

 private:
  std::filesystem::path dir_;
  Json json_;
  int horizon_ = 0;
  std::vector<ShardInfo> shards_;
  std::vector<SchemeInfo> schemes_;
};

// `dmoe dataset verify DIR`: recomputes every shard's SHA-256 and size, reads
// every sample and checks the schema (member set and order, key format,
// dtypes and shapes, meta.json fields, label ids), the per-shard sample and
// label counts, key uniqueness, and that stats.json loads. Returns a report;
// report["ok"] is false when any problem was found (report["problems"] lists
// them, "<file>: <field>: <message>").
Json verify_dataset(const std::filesystem::path& dir, int threads = 0, bool decode_images = false);

}  // namespace dmoe::shards
