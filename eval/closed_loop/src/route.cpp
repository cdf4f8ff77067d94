#include "dmoe/closed_loop/route.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <map>

#include "dmoe/core/error.h"
#include "dmoe/core/stable_hash.h"
#include "dmoe/dataset/route_file.h"
#include "dmoe/synth/scenario.h"
#include "dmoe/synth/town.h"
#include "dmoe/synth/weather_presets.h"

namespace dmoe::closed_loop {
namespace {

// "<Type>_<k>" with k counting the routes of each type, in order.
void name_scenarios(std::vector<RouteSpec>& routes) {
  std::map<std::string, int> seen;
  for (RouteSpec& r : routes)
    r.scenario_name = r.clip.scenario + "_" + std::to_string(seen[r.clip.scenario]++);
}

template <class T>
bool parse_number(const std::string& s, T& out) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

}  // namespace

std::vector<RouteSpec> routes_from_preset(const std::string& preset, std::uint64_t seed) {
  synth::SynthOptions o;
  o.preset = preset;
  o.seed = seed;
  std::vector<RouteSpec> out;
  for (const synth::ClipSpec& c : synth::plan_clips(o)) {
    RouteSpec r;
    r.id = std::to_string(c.route_id);
    r.clip = c;
    out.push_back(std::move(r));
  }
  name_scenarios(out);
  return out;
}

std::vector<RouteSpec> routes_from_file(const std::filesystem::path& path) {
  const dataset::RouteFile f = dataset::RouteFile::load(path);
  const std::string src = path.string();
  const auto& towns = synth::town_names();
  const auto& weathers = synth::weather_ids();
  std::vector<RouteSpec> out;
  int index = 0;
  for (const dataset::Route& route : f.routes()) {
    const std::string where = "route[id=" + route.id + "]";
    if (route.scenarios.empty())
      throw Error(ExitCode::kDataErr, src, where + ".scenarios", "a closed-loop route needs its scenario");
    const dataset::RouteScenario& sc = route.scenarios.front();
    if (!synth::is_known_scenario(sc.type))
      throw Error(ExitCode::kDataErr, src, where + ".scenario.type",
                  "scenario type '" + sc.type + "' is not one the synthetic world builds");
    if (std::find(towns.begin(), towns.end(), route.town) == towns.end())
      throw Error(ExitCode::kDataErr, src, where + ".town", "'" + route.town + "' is not a synthetic town");
    RouteSpec r;
    r.id = route.id;
    r.scenario_name = sc.name;
    r.clip.index = index++;
    r.clip.scenario = sc.type;
    r.clip.town = route.town;
    if (!parse_number(route.id, r.clip.route_id))
      r.clip.route_id = static_cast<int>(fnv1a(route.id) % 100000);
    r.clip.seed = fnv1a("route:" + route.id);
    r.clip.weather_id = 1;
    if (auto it = sc.parameters.find("seed"); it != sc.parameters.end()) {
      auto v = it->second.find("value");
      if (v == it->second.end() || !parse_number(v->second, r.clip.seed))
        throw Error(ExitCode::kDataErr, src, where + ".scenario.seed.value", "must be an unsigned integer");
    }
    if (auto it = sc.parameters.find("weather_id"); it != sc.parameters.end()) {
      auto v = it->second.find("value");
      if (v == it->second.end() || !parse_number(v->second, r.clip.weather_id) ||
          std::find(weathers.begin(), weathers.end(), r.clip.weather_id) == weathers.end())
        throw Error(ExitCode::kDataErr, src, where + ".scenario.weather_id.value",
                    "must be a known weather id");
    }
    out.push_back(std::move(r));
  }
  if (out.empty()) throw Error(ExitCode::kDataErr, src, "routes", "no route in the file");
  return out;
}

std::string routes_xml(const std::vector<RouteXmlEntry>& routes) {
  std::string x = "<?xml version='1.0' encoding='utf-8'?>\n<routes>\n";
  for (const RouteXmlEntry& e : routes) {
    x += fmt::format("   <route id=\"{}\" town=\"{}\">\n      <waypoints>\n", e.spec.id, e.spec.clip.town);
    for (const auto& p : e.waypoints)
      x += fmt::format("         <position x=\"{:.1f}\" y=\"{:.1f}\" z=\"{:.1f}\"/>\n", p[0], p[1], p[2]);
    x += "      </waypoints>\n      <scenarios>\n";
    x += fmt::format("         <scenario name=\"{}\" type=\"{}\">\n", e.spec.scenario_name,
                     e.spec.clip.scenario);
    x += fmt::format("            <trigger_point x=\"{:.1f}\" y=\"{:.1f}\" z=\"{:.1f}\" yaw=\"{:.1f}\"/>\n",
                     e.trigger_x, e.trigger_y, e.trigger_z, e.trigger_yaw_deg);
    x += fmt::format("            <seed value=\"{}\"/>\n            <weather_id value=\"{}\"/>\n",
                     e.spec.clip.seed, e.spec.clip.weather_id);
    x += "         </scenario>\n      </scenarios>\n   </route>\n";
  }
  x += "</routes>\n";
  return x;
}

}  // namespace dmoe::closed_loop
