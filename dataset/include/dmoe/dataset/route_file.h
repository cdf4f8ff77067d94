// Leaderboard route XML files (../shared/reference/bench2drive-format.md §5.1,
// §5.3): bench2drive220.xml, drivetransformer_bench2drive_dev10.xml,
// bench2drive_0.0.4_val.xml. Structure:
//   <routes>
//     <route id="…" town="TownXX" [road_id="…"]>
//       <waypoints><position x y z/>…</waypoints>
//       <scenarios><scenario name="<Type>_<n>" type="<Type>">
//           <trigger_point x y z yaw/>  <param-name attr="…"/>…
//       </scenario></scenarios>
//       [<weathers><weather route_percentage="0|100" cloudiness="…" …/>…</weathers>]
//     </route>…
//   </routes>
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::dataset {

// XML attributes exactly as written (string values), keyed by name.
using XmlAttributes = std::map<std::string, std::string, std::less<>>;

struct TriggerPoint {
  double x = 0, y = 0, z = 0, yaw = 0;  // world m, yaw in degrees
};

struct RouteScenario {
  std::string name;  // e.g. "Accident_1" (what records call scenario_name)
  std::string type;  // XML type, e.g. "Accident" (what abilities are keyed by)
  TriggerPoint trigger_point;
  // Every other child element: tag -> its attributes, e.g. "distance" ->
  // {value: "44"}, "source_dist_interval" -> {from, to}. A repeated tag keeps
  // the last one, as the leaderboard's route parser does.
  std::map<std::string, XmlAttributes, std::less<>> parameters;
};

struct RouteWeather {
  double route_percentage = 0;
  XmlAttributes attributes;  // all attributes except route_percentage (numeric, checked)
};

struct Route {
  std::string id;                                // kept as a string (records use "RouteScenario_<id>")
  std::string town;                              // "Town12", "Town10HD"
  std::optional<std::string> road_id;            // present on some routes (§5.3)
  std::vector<std::array<double, 3>> waypoints;  // sparse keypoints, world m
  std::vector<RouteScenario> scenarios;          // exactly one in the official files
  std::vector<RouteWeather> weathers;            // empty when <weathers> is absent
  bool has_weathers = false;                     // whether <weathers> was present
};

class RouteFile {
 public:
  // Throws Error(kNoInput) for a missing file, Error(kDataErr, file, field)
  // for malformed XML or a missing/invalid attribute.
  static RouteFile load(const std::filesystem::path& path);
  static RouteFile parse(std::string_view xml, std::string source);

  const std::string& source() const { return source_; }
  const std::vector<Route>& routes() const { return routes_; }
  std::size_t size() const { return routes_.size(); }

  const Route* find(std::string_view id) const;  // nullptr when absent
  // Scenario type of a route's first scenario (the one abilities use, §5.2);
  // nullopt for an unknown id or a route without scenarios.
  std::optional<std::string> scenario_type(std::string_view id) const;

 private:
  std::string source_;
  std::vector<Route> routes_;
  std::map<std::string, std::size_t, std::less<>> by_id_;
};

// {kind, path, routes, scenarios, waypoints, routes_with_road_id,
//  routes_without_weathers, types{type: n}, towns{town: n}, abilities{name: n},
//  unknown_types[]} with histograms sorted by key.
Json json_summary(const RouteFile& file);

}  // namespace dmoe::dataset
