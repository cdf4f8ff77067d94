// Multi-ability success rates, tools/ability_benchmark.py of B2D 0.0.3 and
// 0.0.4 (bench2drive-format.md §6.3, abilities per scenario type §5.2).
//
// Common to both versions: iterate the XML routes sorted (stably) by town;
// take the record whose route_id.split('_')[1] equals the route id (first in
// merged order); a route without a record goes to `crashed` as [type, id] and
// out of every denominator; the ability of a route is looked up by the XML
// `type` of its first scenario (not by the record's scenario_name). For each
// ability containing the type: total += 1, succ += success (§6.2 definition).
// Traffic_Signs also needs the junction check (junction_table.h): pass iff
// score_route/100 > junction_completion and the stop_infraction and red_light
// lists are empty.
//   v0.0.3 (B2D c644989, what the published v0.0.3 tables use): every present
//     TS route is checked and adds ANOTHER total += 1, succ += pass, so each TS
//     route counts twice: TS = (N_success + N_pass) / (2 N_present).
//   v0.0.4: only TS routes that are not already a success are checked, and a
//     pass adds succ += 1 without touching the total:
//     TS = (N_success + N_pass_among_failed) / N_present.
// Result per ability = succ / total; mean = (sum of the five) / 5.
//
// The Ability dict (type -> abilities) is identical in 0.0.3 and 0.0.4
// (§5.2; only the pre-c644989 dict had typos that dropped four types), so one
// table serves both versions: dmoe/dataset/scenario_types.h.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dmoe/dataset/route_file.h"
#include "dmoe/dataset/scenario_types.h"
#include "dmoe/eval/junction_table.h"
#include "dmoe/eval/result_file.h"

namespace dmoe::eval {

enum class AbilityVersion : std::uint8_t { kV003, kV004 };
const char* ability_version_name(AbilityVersion v);  // "0.0.3", "0.0.4"
std::optional<AbilityVersion> parse_ability_version(std::string_view s);

// What the report prints instead of a Traffic_Signs number without a table.
inline constexpr const char* kNeedsJunctionTable = "needs junction table";

struct AbilityCount {
  int success = 0;  // succ, junction passes included for Traffic_Signs
  int total = 0;    // denominator (v0.0.3: TS routes twice)
  // succ / total; nullopt when not computable (see `reason`).
  std::optional<double> rate;
  std::string reason;  // why rate is missing: kNeedsJunctionTable, "no route present"
};

struct TrafficSignsDetail {
  int present = 0;          // TS routes with a record
  int full_success = 0;     // of those, successes (§6.2)
  int junction_checks = 0;  // checks the formula needs (v0.0.3: all present; v0.0.4: the failed ones)
  int junction_pass = 0;    // passes among the checks done (with a table)
  std::vector<std::string> missing_junction_routes;  // needed routes the table lacks (or all, without one)
};

struct AbilityResult {
  AbilityVersion version = AbilityVersion::kV003;
  std::array<AbilityCount, 5> abilities;  // dataset::kAllAbilities order
  std::optional<double> mean;             // nullopt when any ability is missing
  std::string mean_reason;
  std::vector<std::pair<std::string, std::string>> crashed;  // [type, id], in the official order
  TrafficSignsDetail traffic_signs;
  int routes = 0;          // XML routes
  int routes_present = 0;  // with a record
  Warnings warnings;       // unknown route ids, unknown types, table issues

  const AbilityCount& operator[](dataset::Ability a) const { return abilities[static_cast<std::size_t>(a)]; }
};

// `records` in merged order; `junctions` may be null (Traffic_Signs and mean
// then read kNeedsJunctionTable unless no check is needed, e.g. v0.0.4 with
// every TS route a success).
AbilityResult compute_abilities(const std::vector<const RouteRecord*>& records,
                                const dataset::RouteFile& routes, AbilityVersion version,
                                const JunctionTable* junctions);

}  // namespace dmoe::eval
