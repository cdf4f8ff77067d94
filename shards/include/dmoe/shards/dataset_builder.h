// `dmoe dataset build`: clips + labels -> WebDataset shards, manifest.json,
// stats.json (README.md has the full description).
//
// Determinism. The build is a pure function of (inputs, config): the plan —
// which clips are kept, which split they go to, which samples land in which
// shard and in which order — is computed up front from the clip list, the
// label files, image file sizes and the seed, before anything is written.
// Each shard is then written independently (by any thread, any job), so the
// output is byte-identical whatever --workers or --num-shards.
//
// Resumability. Every shard is streamed to OUT/.build/tmp/<name>.partial,
// fsynced and renamed into place; then its record (hash, counts) is written
// atomically to OUT/.build/done/<name>.json. A rerun reuses every shard whose
// record exists and whose file has the recorded size, and rewrites the rest;
// a kill -9 at any point leaves at most partial files in .build/tmp, which the
// rerun overwrites. The plan is stored in OUT/.build/plan.json; a rerun with a
// different config or different inputs is refused (Error kConfig) instead of
// mixing two builds. manifest.json and stats.json are written last, when
// every shard of the plan is done.
//
// Parts. --num-shards K --shard-index I (default: SLURM_ARRAY_TASK_COUNT /
// SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) makes this process write only
// the output shards g with g % K == I (g = position in the plan's shard list).
// All parts may share OUT; whichever finishes last writes the manifest, or
// run `dmoe dataset merge OUT [PART_DIR ...]` to join parts written to
// separate folders.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::shards {

struct BuildConfig {
  std::filesystem::path data_root;
  std::filesystem::path labels;
  std::filesystem::path out;
  int horizon = 10;
  std::uint64_t seed = 0;
  double shard_size_mb = 1024.0;  // target shard size (MiB); ecosystem.md §1.6 item 10: 0.5-1 GB
  // Validation split: a --val-list file (official JSON split format, or one
  // clip name per line), else the split file (default: the embedded official
  // Bench2DriveZoo base split, 50 val clips). Every other clip is train.
  std::optional<std::filesystem::path> val_list;
  std::optional<std::filesystem::path> split_file;
  int threads = 0;  // 0: hardware concurrency
  int num_parts = 1, part_index = 0;
  int progress = -1;  // ProgressMode: -1 on a terminal, 0 never, 1 always
  // Optional resize + re-encode (0 = pass the JPEG bytes through untouched).
  int resize_width = 0, resize_height = 0;
  int jpeg_quality = 90;
  double box_radius = 50.0;
  int max_boxes = 32;
  bool strict = false;  // a bad clip is an error instead of a recorded skip
  // fsync each shard before it gets its final name (the default: nothing
  // half-written under a final name, even after a power loss). false is for
  // scratch storage: the same temp-file + rename (safe against a crashed or
  // killed process) without waiting for the disk; after a power loss
  // `dmoe dataset verify` finds a damaged shard by its sha256.
  bool fsync = true;
  // Shards go to the disk with O_DIRECT (no copy into the page cache, which
  // keeps the dataset's images cached and leaves an fsync little to do);
  // false writes through the page cache, for file systems where direct I/O
  // is slow. Either way the bytes are the same.
  bool direct_io = true;

  // Error(kUsage = 64) naming the option (its CLI spelling) for a value out of
  // bounds: horizon 10 or 20, shard size in (0, 1 TiB] MiB, a part index in
  // [0, num_parts), --resize both or neither in 1..16384, JPEG quality 1..100,
  // box radius finite in [0, 1e6] m, max boxes >= 0, threads >= 0.
  // build_dataset() calls it first.
  void validate() const;
};

// Runs (or resumes) a build. Returns a summary: shards written / reused,
// samples, whether the dataset is complete (manifest written).
// Throws what config.validate() throws.
Json build_dataset(const BuildConfig& config);

// Joins parts: moves the shards of each PART folder (built with the same
// plan) into `out`, then writes manifest.json and stats.json. Error(kNoInput)
// listing the shards still missing when the plan is not complete.
Json merge_dataset(const std::filesystem::path& out, const std::vector<std::filesystem::path>& parts);

// The official Bench2DriveZoo data/splits/bench2drive_base_train_val_split.json
// (bench2drive-format.md §1.1; identical to DM data_split.py VAL_LIST), embedded.
std::string_view official_base_split_json();

// Test hook: DMOE_TEST_ABORT_AFTER_SHARDS=N makes the builder _exit(137)
// right after its N-th shard record is written (simulates kill -9).
inline constexpr const char* kAbortEnv = "DMOE_TEST_ABORT_AFTER_SHARDS";

}  // namespace dmoe::shards
