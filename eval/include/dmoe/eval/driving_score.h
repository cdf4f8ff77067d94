// Driving Score, Success Rate, the success definition and the per-route
// penalty (bench2drive-format.md §6.1, §6.2; tools/merge_route_json.py and
// statistics_manager.py, identical in B2D 0.0.3 and 0.0.4).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "dmoe/eval/result_file.h"

namespace dmoe::eval {

// §6.2: DS and SR divide by 220 whatever the number of records (missing routes
// count as 0, extra routes still divide by 220) -- merge_route_json.py hard-codes it.
inline constexpr int kBenchmarkRoutes = 220;

// §6.2: success iff status is "Completed" or "Perfect" and every infraction list
// except min_speed_infractions is empty (route_dev, outside_route_lanes,
// route_timeout, vehicle_blocked, scenario_timeouts all count; unknown lists too).
bool is_success(const RouteRecord& r);

// "Agent got blocked" for "Failed - Agent got blocked", "" for "Failed",
// nullopt for a status that is not a failure.
std::optional<std::string_view> failure_reason(std::string_view status);

struct DrivingScore {
  double driving_score = 0;  // Σ score_composed / 220, 0-100
  double success_rate = 0;   // #success / 220, 0-1 (as merged.json writes it)
  double score_sum = 0;
  std::size_t success_count = 0;
  std::size_t eval_num = 0;  // number of records ("eval num")
};
// Sums in the given order. The official script sums in glob x record order
// before sorting (§6.2), and glob order is the file system's listing order, so
// the official value itself varies in its last bits between machines (the 24
// orders of the PDM-Lite shards give 97.015796422727{26,28,29}). The evaluator
// passes the merged order (route_id descending): the same bits for a folder
// and for its merged.json, and the published PDM-Lite value.
DrivingScore compute_driving_score(std::span<const RouteRecord* const> records);

// §6.1 infraction penalty recomputed from the lists: ×0.5 per pedestrian
// collision, ×0.6 vehicle, ×0.65 layout, ×0.7 red light, ×0.8 stop sign,
// ×0.7 scenario timeout, ×0.7 failure to yield; ×(1 − pct/100) for every
// outside_route_lanes message (pct read from "(4.1% of the completed route)");
// min-speed events do not penalise (since B2D 087f74f).
struct PenaltyCheck {
  double expected = 1;      // recomputed penalty
  double tolerance = 0;     // the messages round pct to 0.1 %, scores are rounded to 6 dp
  bool penalty_ok = true;   // |expected − score_penalty| <= tolerance
  bool composed_ok = true;  // score_composed == max(score_route × score_penalty, 0) up to rounding
  std::string problem;      // empty when both are ok
};
PenaltyCheck check_penalty(const RouteRecord& r);

// Consistency checks of one record against the leaderboard's rules (§6.1):
// penalty and composed score, num_infractions == number of messages, status
// "Perfect" only without infractions. Appends warnings; returns false on any.
bool check_record(const RouteRecord& r, Warnings& warnings);

}  // namespace dmoe::eval
