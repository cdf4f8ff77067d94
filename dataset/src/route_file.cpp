#include "dmoe/dataset/route_file.h"

#include <cstring>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/dataset/scenario_types.h"
#include "xml_util.h"

namespace dmoe::dataset {
namespace {

using detail::XmlSource;

bool is(const pugi::xml_node& n, const char* name) {
  return n.type() == pugi::node_element && std::strcmp(n.name(), name) == 0;
}

XmlAttributes all_attributes(const pugi::xml_node& n) {
  XmlAttributes out;
  for (const pugi::xml_attribute a : n.attributes()) out[a.name()] = a.value();
  return out;
}

RouteScenario parse_scenario(const XmlSource& src, const pugi::xml_node& s, const std::string& path) {
  RouteScenario sc;
  sc.name = src.require_attr(s, "name", path);
  sc.type = src.require_attr(s, "type", path);
  if (sc.type.empty()) src.fail(s, path + "@type", "empty scenario type");
  const std::string sp = path + "[name=" + sc.name + "]";
  bool have_trigger = false;
  for (const pugi::xml_node c : s.children()) {
    if (c.type() != pugi::node_element) continue;
    if (is(c, "trigger_point")) {
      const std::string tp = sp + "/trigger_point";
      sc.trigger_point = {src.require_number(c, "x", tp), src.require_number(c, "y", tp),
                          src.require_number(c, "z", tp), src.require_number(c, "yaw", tp)};
      have_trigger = true;
    } else {
      sc.parameters[c.name()] = all_attributes(c);  // last one wins, like the leaderboard
    }
  }
  if (!have_trigger) src.fail(s, sp + "/trigger_point", "missing element");
  return sc;
}

RouteWeather parse_weather(const XmlSource& src, const pugi::xml_node& w, const std::string& path) {
  RouteWeather rw;
  rw.route_percentage = src.require_number(w, "route_percentage", path);
  for (const pugi::xml_attribute a : w.attributes()) {
    if (std::strcmp(a.name(), "route_percentage") == 0) continue;
    if (!detail::parse_number(a.value()))
      src.fail(w, path + "@" + a.name(), "'" + std::string(a.value()) + "' is not a finite number");
    rw.attributes[a.name()] = a.value();
  }
  return rw;
}

Route parse_route(const XmlSource& src, const pugi::xml_node& r, std::size_t index) {
  Route route;
  route.id = src.require_attr(r, "id", "route[" + std::to_string(index) + "]");
  if (route.id.empty()) src.fail(r, "route[" + std::to_string(index) + "]@id", "empty route id");
  const std::string path = "route[id=" + route.id + "]";
  route.town = src.require_attr(r, "town", path);
  if (route.town.empty()) src.fail(r, path + "@town", "empty town");
  if (const pugi::xml_attribute a = r.attribute("road_id")) route.road_id = a.value();

  const pugi::xml_node wps = r.child("waypoints");
  if (!wps) src.fail(r, path + "/waypoints", "missing element");
  std::size_t i = 0;
  for (const pugi::xml_node p : wps.children("position")) {
    const std::string pp = path + "/waypoints/position[" + std::to_string(i++) + "]";
    route.waypoints.push_back(
        {src.require_number(p, "x", pp), src.require_number(p, "y", pp), src.require_number(p, "z", pp)});
  }
  if (route.waypoints.empty()) src.fail(wps, path + "/waypoints", "no <position> element");

  if (const pugi::xml_node scs = r.child("scenarios")) {
    for (const pugi::xml_node s : scs.children("scenario"))
      route.scenarios.push_back(parse_scenario(src, s, path + "/scenarios/scenario"));
  }
  if (const pugi::xml_node ws = r.child("weathers")) {
    route.has_weathers = true;
    i = 0;
    for (const pugi::xml_node w : ws.children("weather"))
      route.weathers.push_back(
          parse_weather(src, w, path + "/weathers/weather[" + std::to_string(i++) + "]"));
  }
  return route;
}

template <class Map>
Json histogram(const Map& m) {
  Json j = Json::object();
  for (const auto& [k, v] : m) j[k] = v;
  return j;
}

}  // namespace

RouteFile RouteFile::load(const std::filesystem::path& path) { return parse(read_file(path), path.string()); }

RouteFile RouteFile::parse(std::string_view xml, std::string source) {
  pugi::xml_document doc;
  const pugi::xml_node root = detail::load_xml(doc, xml, source, "routes");
  const XmlSource src{source, xml};
  RouteFile f;
  std::size_t index = 0;
  for (const pugi::xml_node r : root.children()) {
    if (r.type() != pugi::node_element) continue;
    if (!is(r, "route"))
      src.fail(r, "routes/" + std::string(r.name()), "unexpected element, expected <route>");
    Route route = parse_route(src, r, index++);
    if (!f.by_id_.emplace(route.id, f.routes_.size()).second)
      src.fail(r, "route[id=" + route.id + "]@id", "duplicate route id");
    f.routes_.push_back(std::move(route));
  }
  f.source_ = std::move(source);
  return f;
}

const Route* RouteFile::find(std::string_view id) const {
  const auto it = by_id_.find(id);
  return it == by_id_.end() ? nullptr : &routes_[it->second];
}

std::optional<std::string> RouteFile::scenario_type(std::string_view id) const {
  const Route* r = find(id);
  if (r == nullptr || r->scenarios.empty()) return std::nullopt;
  return r->scenarios.front().type;
}

Json json_summary(const RouteFile& file) {
  std::map<std::string, int> types, towns, unknown;
  std::map<std::string, int> abilities;
  for (Ability a : kAllAbilities) abilities[ability_name(a)] = 0;
  std::size_t scenarios = 0, waypoints = 0, with_road_id = 0, without_weathers = 0;
  for (const Route& r : file.routes()) {
    ++towns[r.town];
    scenarios += r.scenarios.size();
    waypoints += r.waypoints.size();
    with_road_id += r.road_id.has_value() ? 1 : 0;
    without_weathers += r.has_weathers ? 0 : 1;
    for (const RouteScenario& s : r.scenarios) ++types[s.type];
    if (r.scenarios.empty()) continue;
    // Abilities are keyed by the first scenario's XML type (§5.2).
    const std::string& type = r.scenarios.front().type;
    if (const auto mask = scenario_abilities(type)) {
      for (Ability a : kAllAbilities)
        if ((*mask & ability_bit(a)) != 0) ++abilities[ability_name(a)];
    } else {
      ++unknown[type];
    }
  }
  Json j;
  j["kind"] = "route_file";
  j["path"] = file.source();
  j["routes"] = file.size();
  j["scenarios"] = scenarios;
  j["waypoints"] = waypoints;
  j["routes_with_road_id"] = with_road_id;
  j["routes_without_weathers"] = without_weathers;
  j["types"] = histogram(types);
  j["towns"] = histogram(towns);
  Json ab = Json::object();
  for (Ability a : kAllAbilities) ab[ability_name(a)] = abilities[ability_name(a)];
  j["abilities"] = ab;
  Json unk = Json::array();
  for (const auto& [k, v] : unknown) unk.push_back(k);
  j["unknown_types"] = unk;
  return j;
}

}  // namespace dmoe::dataset
