// Leaderboard result files (bench2drive-format.md §6.1, §6.2): a per-split
// checkpoint file written by the leaderboard (`_checkpoint.records`, plus
// global_record / progress / entry_status ...) or a merged.json written by
// tools/merge_route_json.py (`_checkpoint.records` without "index", plus
// "driving score", "success rate", "eval num").
//
// Records are typed views into the parsed document: every string_view points
// into the ResultFile's own JSON document and stays valid while the ResultFile
// lives (moves included).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/json.h"

namespace dmoe::eval {

// Warnings recorded while evaluating: printed on stderr and listed in the JSON
// report ("warnings"), never dropped.
using Warnings = std::vector<std::string>;

// The 12 infraction lists of a RouteRecord, in the order the leaderboard writes
// them (§6.1).
enum class Infraction : std::uint8_t {
  kCollisionsLayout,
  kCollisionsPedestrian,
  kCollisionsVehicle,
  kRedLight,
  kStopInfraction,
  kOutsideRouteLanes,
  kMinSpeedInfractions,
  kYieldEmergencyVehicleInfractions,
  kScenarioTimeouts,
  kRouteDev,
  kVehicleBlocked,
  kRouteTimeout,
};
inline constexpr std::size_t kInfractionCount = 12;
const char* infraction_key(Infraction i);  // "collisions_layout", ...
std::optional<Infraction> infraction_from_key(std::string_view key);

struct InfractionList {
  std::string_view key;
  std::vector<std::string_view> messages;
};

struct RouteRecord {
  std::string_view route_id;       // "RouteScenario_1711_rep0"
  std::string_view route_number;   // "1711" = route_id.split('_')[1], the key abilities match on (§6.3)
  std::string_view scenario_name;  // XML scenario name, e.g. "ParkingCutIn_1"
  std::optional<std::string_view> weather_id;  // null in some runs
  std::string_view save_name;                  // folder name of metric_info.json (§6.5); may be empty
  std::string_view status;                     // "Completed", "Perfect", "Failed", "Failed - <msg>"
  std::string_view town_name;
  std::int64_t num_infractions = 0;
  bool has_num_infractions = false;
  // Every list of "infractions" in document order (unknown keys included:
  // the official success test looks at all of them, §6.2).
  std::vector<InfractionList> infractions;
  std::array<int, kInfractionCount> known{};  // index into `infractions`, -1 when the key is absent
  double score_route = 0;                     // 0-100
  double score_penalty = 0;                   // 0-1
  double score_composed = 0;                  // 0-100
  std::optional<std::int64_t> index;          // checkpoint files only (dropped by the merge)

  std::string_view source;   // file the record came from
  std::size_t position = 0;  // index in that file's records array
  json::Value raw;           // the record object (for byte-exact re-serialization)

  // Messages of a known list; empty when absent.
  std::span<const std::string_view> list(Infraction i) const;
  // Total number of messages over all lists.
  std::size_t infraction_total() const;
};

enum class ResultKind : std::uint8_t { kCheckpoint, kMerged };
const char* result_kind_name(ResultKind k);  // "checkpoint", "merged"

class ResultFile {
 public:
  // Throws Error(kNoInput) for a missing file, Error(kDataErr, file, field) for
  // malformed JSON (truncated, ...), a missing `_checkpoint.records`, a record
  // without route_id/status/scores, a malformed route_id, or a non-finite
  // (NaN/Infinity) score. Suspicious-but-usable content becomes a warning.
  static ResultFile load(const std::filesystem::path& path);
  static ResultFile parse(std::string text, std::string source);
  // As parse(), but nullopt when the text is valid JSON that is not a result
  // file (no `_checkpoint` object), e.g. a leftover merged_ability.json.
  static std::optional<ResultFile> parse_if_result(std::string text, std::string source);

  // True when `root` looks like a result file (an object with `_checkpoint`).
  static bool looks_like_result(json::Value root);

  ResultFile(ResultFile&&) noexcept = default;
  ResultFile& operator=(ResultFile&&) noexcept = default;

  const std::string& source() const { return doc_.source(); }
  ResultKind kind() const { return kind_; }
  const std::vector<RouteRecord>& records() const { return records_; }
  const Warnings& warnings() const { return warnings_; }

  // Checkpoint files.
  const std::optional<std::string>& entry_status() const { return entry_status_; }
  const std::optional<std::array<std::int64_t, 2>>& progress() const { return progress_; }
  // Merged files: what the file states (compared with the recomputation).
  std::optional<double> stated_driving_score() const { return stated_ds_; }
  std::optional<double> stated_success_rate() const { return stated_sr_; }
  std::optional<std::int64_t> stated_eval_num() const { return stated_num_; }

 private:
  ResultFile() = default;
  void read();

  json::Document doc_;
  ResultKind kind_ = ResultKind::kCheckpoint;
  std::vector<RouteRecord> records_;
  Warnings warnings_;
  std::optional<std::string> entry_status_;
  std::optional<std::array<std::int64_t, 2>> progress_;
  std::optional<double> stated_ds_, stated_sr_;
  std::optional<std::int64_t> stated_num_;
};

}  // namespace dmoe::eval
