// tools/merge_route_json.py reimplemented (bench2drive-format.md §6.2): a
// folder of per-split checkpoint files -> one merged result, in the official
// record order and schema.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/eval/driving_score.h"
#include "dmoe/eval/result_file.h"

namespace dmoe::eval {

enum class InputKind : std::uint8_t { kFolder, kCheckpointFile, kMergedFile };
const char* input_kind_name(InputKind k);  // "folder", "checkpoint", "merged"

// The loaded records of a folder or a file. Move-only: `records` points
// into `files`.
struct ResultSet {
  ResultSet() = default;
  ResultSet(ResultSet&&) noexcept = default;
  ResultSet& operator=(ResultSet&&) noexcept = default;
  ResultSet(const ResultSet&) = delete;
  ResultSet& operator=(const ResultSet&) = delete;

  std::string path;
  InputKind kind = InputKind::kFolder;
  std::vector<ResultFile> files;
  std::vector<std::string> skipped_files;  // *.json in the folder that are not checkpoints
  // Merged order: route_id string descending (stable) for folders and
  // checkpoint files, as the merge writes it; file order for a merged file.
  std::vector<const RouteRecord*> records;
  Warnings warnings;
};

// §6.2 glob: every "*.json" directly in `folder` whose path does not contain
// "merged.json". The official script takes them in glob order, i.e. directory
// listing order, which the file system decides (hash order on ext4); we sort
// by file name so that the result is reproducible. Only the last bits of DS
// depend on the order (see compute_driving_score).
std::vector<std::filesystem::path> checkpoint_files(const std::filesystem::path& folder);

// Loads a folder of checkpoints, one checkpoint file, or a merged file.
// Folder: files that are valid JSON without `_checkpoint` (a leftover
// merged_ability.json, on which the official script crashes) are skipped with
// a warning. Errors: Error(kNoInput) for a missing path or a folder without
// checkpoint files; Error(kDataErr) for bad data (see ResultFile) and for a
// route_id present twice (the official merge would count it twice in DS/SR).
ResultSet load_results(const std::filesystem::path& path);

// merged.json exactly as merge_route_json.py writes it (json.dump(indent=4)):
// {"_checkpoint": {"records": [... without "index" ...]}, "driving score": DS,
//  "success rate": SR, "eval num": N}.
std::string merged_json(const ResultSet& set, const DrivingScore& ds);

}  // namespace dmoe::eval
