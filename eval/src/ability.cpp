#include "dmoe/eval/ability.h"

#include <fmt/format.h>
#include <algorithm>
#include <map>

#include "dmoe/eval/driving_score.h"

namespace dmoe::eval {

using dataset::Ability;

const char* ability_version_name(AbilityVersion v) { return v == AbilityVersion::kV004 ? "0.0.4" : "0.0.3"; }

std::optional<AbilityVersion> parse_ability_version(std::string_view s) {
  if (s == "0.0.3" || s == "v0.0.3") return AbilityVersion::kV003;
  if (s == "0.0.4" || s == "v0.0.4") return AbilityVersion::kV004;
  return std::nullopt;
}

namespace {

// Exact name match against the Ability dict, as `scenario_name in scenarios`
// does: no alias or typo canonicalization here (§5.2).
const dataset::ScenarioType* ability_dict_type(std::string_view xml_type) {
  for (const dataset::ScenarioType& t : dataset::scenario_types())
    if (t.name == xml_type) return &t;
  return nullptr;
}

}  // namespace

AbilityResult compute_abilities(const std::vector<const RouteRecord*>& records,
                                const dataset::RouteFile& routes, AbilityVersion version,
                                const JunctionTable* junctions) {
  AbilityResult res;
  res.version = version;
  // get_route_result(): the first record (merged order) whose id matches.
  std::map<std::string_view, const RouteRecord*, std::less<>> first;
  for (const RouteRecord* r : records) first.emplace(r->route_number, r);
  for (const auto& [number, r] : first)
    if (!routes.find(number))
      res.warnings.push_back(
          fmt::format("{}: {}: route id {} is not in {}: it counts in DS/SR (over 220) but in "
                      "no ability",
                      r->source, r->route_id, number, routes.source()));

  std::vector<const dataset::Route*> sorted;
  sorted.reserve(routes.size());
  for (const dataset::Route& r : routes.routes()) sorted.push_back(&r);
  // sorted(routes, key=lambda x: x.get('town')) -- stable
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const dataset::Route* a, const dataset::Route* b) { return a->town < b->town; });

  std::array<int, 5> succ{}, total{};
  const auto ts = static_cast<std::size_t>(Ability::kTrafficSigns);
  TrafficSignsDetail& tsd = res.traffic_signs;
  res.routes = static_cast<int>(sorted.size());
  for (const dataset::Route* route : sorted) {
    if (route->scenarios.empty()) {
      res.warnings.push_back(
          fmt::format("{}: route {} has no <scenario>: skipped (ability_benchmark.py would fail)",
                      routes.source(), route->id));
      continue;
    }
    const std::string& type = route->scenarios.front().type;
    const dataset::ScenarioType* st = ability_dict_type(type);
    if (!st)
      res.warnings.push_back(
          fmt::format("{}: route {}: scenario type '{}' is in no ability of the Ability dict",
                      routes.source(), route->id, type));
    const auto it = first.find(route->id);
    if (it == first.end()) {
      res.crashed.emplace_back(type, route->id);
      continue;
    }
    ++res.routes_present;
    const RouteRecord& rec = *it->second;
    const bool ok = is_success(rec);
    if (!st) continue;
    for (Ability a : dataset::kAllAbilities)
      if (st->has(a)) {
        ++total[static_cast<std::size_t>(a)];
        succ[static_cast<std::size_t>(a)] += ok ? 1 : 0;
      }
    if (!st->has(Ability::kTrafficSigns)) continue;
    ++tsd.present;
    tsd.full_success += ok ? 1 : 0;
    const bool needs_check = version == AbilityVersion::kV003 || !ok;
    if (!needs_check) continue;
    ++tsd.junction_checks;
    const JunctionEntry* e = junctions ? junctions->find(route->id) : nullptr;
    if (!e) {
      tsd.missing_junction_routes.push_back(route->id);
      continue;
    }
    const bool pass = rec.score_route / 100.0 > e->junction_completion &&
                      rec.list(Infraction::kStopInfraction).empty() &&
                      rec.list(Infraction::kRedLight).empty();
    tsd.junction_pass += pass ? 1 : 0;
    if (version == AbilityVersion::kV003) {
      ++total[ts];  // the double count of v0.0.3 (§6.3)
      succ[ts] += pass ? 1 : 0;
    } else if (pass) {
      ++succ[ts];
    }
  }

  if (junctions)
    for (const JunctionEntry& e : junctions->entries()) {
      const dataset::Route* r = routes.find(e.route_id);
      const dataset::ScenarioType* st =
          r && !r->scenarios.empty() ? ability_dict_type(r->scenarios.front().type) : nullptr;
      if (!r)
        res.warnings.push_back(fmt::format("{}: line {}: route {} is not in {} (ignored)",
                                           junctions->source(), e.line, e.route_id, routes.source()));
      else if (!st || !st->has(Ability::kTrafficSigns))
        res.warnings.push_back(fmt::format("{}: line {}: route {} is not a Traffic_Signs route (ignored)",
                                           junctions->source(), e.line, e.route_id));
    }

  bool all = true;
  double sum = 0;
  for (std::size_t a = 0; a < 5; ++a) {
    AbilityCount& c = res.abilities[a];
    c.success = succ[a];
    c.total = total[a];
    if (a == ts && !tsd.missing_junction_routes.empty()) {
      c.reason = kNeedsJunctionTable;
    } else if (total[a] == 0) {
      c.reason = "no route present";  // ability_benchmark.py: ZeroDivisionError
    } else {
      c.rate = static_cast<double>(succ[a]) / static_cast<double>(total[a]);
      sum += *c.rate;  // sum(list(Ability_Res.values())), key order = kAllAbilities
    }
    if (!c.rate) all = false;
  }
  if (all)
    res.mean = sum / 5;
  else
    res.mean_reason = res.abilities[ts].reason == kNeedsJunctionTable ? kNeedsJunctionTable
                                                                      : "an ability has no route present";
  if (!tsd.missing_junction_routes.empty() && junctions)
    res.warnings.push_back(
        fmt::format("{}: no entry for Traffic_Signs route(s) {}: Traffic_Signs not computed",
                    junctions->source(), fmt::join(tsd.missing_junction_routes, ", ")));
  return res;
}

}  // namespace dmoe::eval
