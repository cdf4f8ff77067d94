// Labels one clip: reads its anno frames, runs the camera rules and the skill
// schemes, writes the clip's label files and its provenance (last: it is the
// "done" marker that carries the manifest record), or reuses outputs from an
// earlier run with the same config hash.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/dataset/anno_frame.h"
#include "dmoe/labels/manifest.h"
#include "dmoe/labels/provenance.h"
#include "dmoe/rules/rules_config.h"
#include "dmoe/rules/skill_schemes.h"
#include "map_cache.h"

namespace dmoe::annotate {

struct StageTimes {
  double read = 0, inflate = 0, parse = 0, map = 0, rules = 0, write = 0;
  double cpu = 0;       // thread CPU time of the clip
  double map_load = 0;  // waiting for / loading the town's HD map (one-off per town)
  void add(const StageTimes& o) {
    read += o.read, inflate += o.inflate, parse += o.parse, map += o.map, rules += o.rules, write += o.write;
    cpu += o.cpu, map_load += o.map_load;
  }
  double total() const { return read + inflate + parse + map + rules + write; }
};

struct RunContext {
  const rules::RulesConfig* config = nullptr;
  std::string config_hash;
  std::vector<labels::SkillScheme> schemes;  // skill_labels/ schemes
  std::filesystem::path data_root, out;
  MapCache* maps = nullptr;
  bool strict = false;
  bool force = false;
  bool provenance = true;
  bool measure = true;
  // kDeferred: temp + rename without fsync; the runner syncs the file system
  // once before writing the manifest (--sync run). kFsync: every file (--sync file).
  Durability durability = Durability::kDeferred;
};

struct ClipOutcome {
  bool ok = false;
  bool reused = false;
  std::string name;
  labels::ClipRecord record;  // the manifest record (ok)
  std::string skip_reason;    // (not ok)
  int exit_code = 0;          // the Error's code when not ok
  std::size_t frames = 0;
  StageTimes times;
};

class ClipLabeller {
 public:
  explicit ClipLabeller(const RunContext& ctx);
  // Never throws for bad clip data: the outcome says why it was skipped.
  ClipOutcome run(const std::filesystem::path& clip_dir);

 private:
  void read_frame(const std::filesystem::path& p, StageTimes& t);
  bool try_reuse(const std::string& name, ClipOutcome& out) const;

  const RunContext& ctx_;
  std::string file_, text_;
  json::Document doc_;
  dataset::AnnoFrame frame_;
  std::string buf_, body_, scratch_;
  labels::ProvenanceFrame frame_record_;
};

// Messages with DATA_ROOT stripped from paths (outputs must not depend on where the data is mounted).
std::string relative_message(const std::string& message, const std::filesystem::path& data_root);

}  // namespace dmoe::annotate
