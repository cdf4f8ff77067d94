// `dmoe annotate`: runs the rule engines over the clips of a data root and
// writes router labels (layout and formats in annotate/README.md):
//
//   LABELS/camera_labels/<clip>.json           upstream DriveMoE format, one entry per anno frame
//   LABELS/scenario_labels/<clip>.json         upstream format, drivemoe7 strings per frame
//   LABELS/skill_labels/<scheme>/<clip>.json   the other schemes (b2d5: lists of abilities)
//   LABELS/provenance/<clip>.jsonl             header line + one line per frame (rule, evidence, considered)
//   LABELS/manifest.json                       tool version, config hash, counts, skipped clips, maps
//
// Clips are labelled in parallel (one clip per task); every output is a pure
// function of (clip data, map, config, schemes), so it does not depend on the
// worker count, the order of work or the sharding. Each file is written
// atomically; a clip's provenance file is written last and carries the clip's
// manifest record, so a rerun skips a clip whose outputs exist with the same
// config hash, tool version and schemes (resumable). A sharded run
// (--num-shards N --shard-index I; clip k of the sorted list goes to shard
// k mod N) writes manifest.shard-IIIII-of-NNNNN.json; `dmoe annotate merge`
// joins them into the manifest.json an unsharded run would have written.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/rules/rules_config.h"
#include "dmoe/rules/skill_schemes.h"

namespace dmoe::annotate {

struct AnnotateOptions {
  std::filesystem::path data_root;
  std::filesystem::path out;
  std::filesystem::path maps;    // empty: DATA_ROOT/maps when it exists
  std::filesystem::path config;  // empty: the built-in rules_v1
  // Schemes written under skill_labels/ (drivemoe7 always goes to scenario_labels/).
  std::vector<rules::SkillScheme> schemes = {rules::SkillScheme::kB2d5, rules::SkillScheme::kDriveMoE6,
                                             rules::SkillScheme::kScenario13,
                                             rules::SkillScheme::kScenario44};
  int workers = 0;  // 0: hardware concurrency
  bool strict = false;
  int num_shards = 1;
  int shard_index = 0;
  bool force = false;  // relabel even when outputs with the same hash exist
  bool provenance = true;
  std::filesystem::path profile;  // write the timing split here (JSON)
  int progress = -1;              // -1: when stderr is a TTY, 0: never, 1: always
  int max_maps = 4;               // HD maps kept in memory at once
  // false (--sync run, default): label files are written atomically (temp +
  // rename) without per-file fsync and the output file system is synced once
  // before the manifest is written; true (--sync file): every file is fsynced.
  bool sync_each_file = false;

  // Error(kUsage = 64) naming the option (its CLI spelling): DATA_ROOT and
  // --out given, 0 <= shard_index < num_shards, workers >= 0, max_maps >= 1.
  // run_annotate() calls it first.
  void validate() const;
};

// Runs it; returns the summary printed on stdout (counts, timing, profile).
// Throws Error(kUsage) for bad options (validate()), Error(kDataErr = 65) in strict mode
// on the first bad clip (nothing is written for it), Error(kNoInput) when
// DATA_ROOT is missing, Error(kConfig) for a bad config.
Json run_annotate(const AnnotateOptions& options);

// Joins LABELS/manifest.shard-*.json into LABELS/manifest.json (checks that
// they agree on tool version, config hash, schemes and shard count, and that
// every shard is there). Returns a short summary.
Json merge_manifests(const std::filesystem::path& labels_dir);

// The shard of clip k of the sorted clip list.
inline int shard_of(std::size_t k, int num_shards) {
  return static_cast<int>(k % static_cast<std::size_t>(num_shards));
}

}  // namespace dmoe::annotate
