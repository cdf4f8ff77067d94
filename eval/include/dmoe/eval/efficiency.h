// Driving Efficiency, tools/efficiency_smoothness_benchmark.py::read_from_json
// (bench2drive-format.md §6.4): for every record with a non-empty
// min_speed_infractions list, take the first match of the regex \b\d+\.?\d*%
// in each message ("Average speed is 346.09% of the surrounding traffic's
// one"), drop values > 1000, average the rest; Efficiency = mean of those
// per-route means (percent). Records with an empty list (simulation crashes)
// are skipped, not counted as zero.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/eval/result_file.h"

namespace dmoe::eval {

// First match of \b\d+\.?\d*% (Python re semantics, ASCII digits; a byte >= 0x80
// counts as a word character), the '%' excluded, as a double. nullopt when
// nothing matches.
std::optional<double> first_percent(std::string_view message);

// Values above this are dropped (§6.4: "drop values > 1000").
inline constexpr double kEfficiencyMaxPercent = 1000.0;

struct EfficiencyResult {
  std::optional<double> value;     // nullopt when not computable (see error)
  std::size_t routes = 0;          // records averaged
  std::size_t skipped_routes = 0;  // records without min-speed messages
  std::size_t values = 0;          // percentages averaged
  std::size_t dropped_values = 0;  // percentages > 1000
  std::string error;               // why value is missing
};

// `records` in merged order (the official script reads merged.json). A message
// without a percentage, or a route whose every value is > 1000 (the official
// script fails on both), makes the value missing with an error naming the
// record; no partial number is reported.
EfficiencyResult compute_efficiency(const std::vector<const RouteRecord*>& records);

}  // namespace dmoe::eval
