#include "dmoe/eval/driving_score.h"

#include <fmt/format.h>
#include <charconv>
#include <cmath>

namespace dmoe::eval {

bool is_success(const RouteRecord& r) {
  if (r.status != "Completed" && r.status != "Perfect") return false;
  for (const auto& l : r.infractions)
    if (!l.messages.empty() && l.key != "min_speed_infractions") return false;
  return true;
}

std::optional<std::string_view> failure_reason(std::string_view status) {
  if (status == "Failed") return std::string_view{};
  constexpr std::string_view prefix = "Failed - ";
  if (status.substr(0, prefix.size()) == prefix) return status.substr(prefix.size());
  return std::nullopt;
}

DrivingScore compute_driving_score(std::span<const RouteRecord* const> records) {
  DrivingScore d;
  for (const RouteRecord* r : records) {
    d.score_sum += r->score_composed;
    if (is_success(*r)) ++d.success_count;
  }
  d.eval_num = records.size();
  d.driving_score = d.score_sum / kBenchmarkRoutes;
  d.success_rate = static_cast<double>(d.success_count) / kBenchmarkRoutes;
  return d;
}

namespace {

// "... for about 6.0 meters (4.1% of the completed route)" -> 4.1
std::optional<double> outside_lanes_percent(std::string_view msg) {
  const std::size_t pct = msg.rfind("% of the completed route");
  if (pct == std::string_view::npos) return std::nullopt;
  const std::size_t open = msg.rfind('(', pct);
  if (open == std::string_view::npos) return std::nullopt;
  double v = 0;
  const auto res = std::from_chars(msg.data() + open + 1, msg.data() + pct, v);
  if (res.ec != std::errc() || res.ptr != msg.data() + pct) return std::nullopt;
  return v;
}

}  // namespace

PenaltyCheck check_penalty(const RouteRecord& r) {
  PenaltyCheck c;
  struct Factor {
    Infraction list;
    double factor;
  };
  // §6.1 (statistics_manager.py PENALTY_* values of the B2D leaderboard).
  static constexpr Factor kFactors[] = {
      {Infraction::kCollisionsPedestrian, 0.5},
      {Infraction::kCollisionsVehicle, 0.6},
      {Infraction::kCollisionsLayout, 0.65},
      {Infraction::kRedLight, 0.7},
      {Infraction::kStopInfraction, 0.8},
      {Infraction::kScenarioTimeouts, 0.7},
      {Infraction::kYieldEmergencyVehicleInfractions, 0.7},
  };
  double p = 1;
  for (const Factor& f : kFactors)
    for (std::size_t k = 0; k < r.list(f.list).size(); ++k) p *= f.factor;
  double tol = 2e-6;  // both scores are rounded to 6 decimals
  for (std::string_view m : r.list(Infraction::kOutsideRouteLanes)) {
    if (const auto pct = outside_lanes_percent(m)) {
      p *= 1 - *pct / 100;
      tol += 0.0005;  // the message rounds pct to 0.1 %; the penalty used the unrounded value
    } else {
      c.problem = fmt::format("outside_route_lanes message without a percentage: '{}'", m);
      tol = 1;
    }
  }
  c.expected = p;
  c.tolerance = tol;
  // The leaderboard zeroes every score of a route that never got going (real
  // PDM-Lite record 11755: TickRuntime, score_route 0, score_penalty 0.0, no
  // infraction), so the penalty is not checked when nothing was driven.
  c.penalty_ok = std::fabs(p - r.score_penalty) <= tol || (r.score_route == 0 && r.score_composed == 0);
  const double composed = std::max(r.score_route * r.score_penalty, 0.0);
  c.composed_ok = std::fabs(composed - r.score_composed) <= 1e-4;
  if (!c.penalty_ok && c.problem.empty())
    c.problem = fmt::format("score_penalty {} but the infraction lists give {:.6f}", r.score_penalty, p);
  if (!c.composed_ok)
    c.problem += fmt::format("{}score_composed {} but score_route x score_penalty = {:.6f}",
                             c.problem.empty() ? "" : "; ", r.score_composed, composed);
  return c;
}

bool check_record(const RouteRecord& r, Warnings& warnings) {
  bool ok = true;
  const std::string where =
      fmt::format("{}: {} ({})", r.source, r.route_id, fmt::format("_checkpoint.records[{}]", r.position));
  const PenaltyCheck c = check_penalty(r);
  if (!c.problem.empty()) {
    warnings.push_back(where + ": " + c.problem);
    ok = false;
  }
  const std::size_t total = r.infraction_total();
  if (r.has_num_infractions && r.num_infractions != static_cast<std::int64_t>(total)) {
    warnings.push_back(fmt::format("{}: num_infractions {} but the lists hold {} messages", where,
                                   r.num_infractions, total));
    ok = false;
  }
  if (r.status == "Perfect" && total != 0) {
    warnings.push_back(fmt::format("{}: status Perfect with {} infractions", where, total));
    ok = false;
  }
  if (r.status != "Completed" && r.status != "Perfect" && !failure_reason(r.status)) {
    warnings.push_back(fmt::format("{}: unknown status '{}' (counted as not a success)", where, r.status));
    ok = false;
  }
  return ok;
}

}  // namespace dmoe::eval
