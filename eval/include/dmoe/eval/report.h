// The whole Bench2Drive closed-loop evaluation (bench2drive-format.md §6) and
// its outputs: a table for people, a JSON report, the official JSON files
// (merged.json, merged_ability.json) and an SVG bar chart of the abilities.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "dmoe/core/ordered_json.h"
#include "dmoe/dataset/route_file.h"
#include "dmoe/eval/ability.h"
#include "dmoe/eval/driving_score.h"
#include "dmoe/eval/efficiency.h"
#include "dmoe/eval/junction_table.h"
#include "dmoe/eval/merge.h"
#include "dmoe/eval/smoothness.h"

namespace dmoe::eval {

struct EvalOptions {
  std::filesystem::path input;                  // merged file, checkpoint file or folder
  std::optional<std::filesystem::path> routes;  // route XML (abilities need it)
  AbilityVersion ability_version = AbilityVersion::kV003;
  std::optional<std::filesystem::path> junctions;    // junction table (Traffic_Signs)
  std::optional<std::filesystem::path> metric_info;  // folder of <save_name>/metric_info.json
};

struct RouteOutcome {
  const RouteRecord* record = nullptr;
  bool success = false;
  PenaltyCheck penalty;
};

struct EvalReport {
  EvalOptions options;
  ResultSet results;
  DrivingScore driving;
  std::vector<RouteOutcome> routes;  // merged order
  std::optional<dataset::RouteFile> route_file;
  std::optional<JunctionTable> junction_table;
  std::optional<AbilityResult> abilities;  // with --routes
  EfficiencyResult efficiency;
  std::optional<SmoothnessResult> smoothness;  // with --metric-info
  Warnings warnings;                           // everything, in order found
};

// Runs merge, DS/SR, consistency checks, abilities, efficiency and
// smoothness. Throws dmoe::Error for unusable input (see load_results);
// everything else becomes warnings or "not computed" entries.
EvalReport evaluate(const EvalOptions& options);

// Human-readable table (stdout without --json).
std::string report_table(const EvalReport& r);
// Full JSON report (--json); schema in eval/README.md.
Json report_json(const EvalReport& r);
// The official <stem>_ability.json shape (Python json.dump(indent=4) text):
// Overtaking, Merging, Emergency_Brake, Give_Way, Traffic_Signs, mean,
// [Driving Efficiency, Driving Smoothness,] crashed -- the order of the
// published merged_ability.json; Traffic_Signs and mean read
// "needs junction table" when not computable. Requires abilities.
std::string ability_json(const EvalReport& r);
// Horizontal bar chart of the five abilities and their mean (percent), with
// DS / SR / Efficiency / Comfort in the header; hand-written SVG.
std::string ability_chart_svg(const EvalReport& r);

}  // namespace dmoe::eval
