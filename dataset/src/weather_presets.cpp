#include "dmoe/dataset/weather_presets.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/py_float.h"
#include "xml_util.h"

namespace dmoe::dataset {
namespace {

using detail::XmlSource;

std::optional<int> parse_int(std::string_view t) {
  int v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size() || t.empty()) return std::nullopt;
  return v;
}

// What str(getattr(carla.WeatherParameters, key)) would print for a value
// set from `v` (WeatherParameters fields are float32).
std::string as_carla_float_str(double v) { return py_float_repr(static_cast<double>(static_cast<float>(v))); }

template <class Lookup>
std::optional<int> match_impl(const std::vector<WeatherPreset>& presets, Lookup&& given_str) {
  for (const WeatherPreset& p : presets) {
    bool all = true;
    for (const auto& [key, want] : p.attributes) {
      const std::optional<std::string> got = given_str(key);
      if (!got || *got != want) {
        all = false;
        break;
      }
    }
    if (all) return p.id;
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> WeatherPreset::value(std::string_view key) const {
  for (const auto& [k, v] : attributes)
    if (k == key) return detail::parse_number(v);
  return std::nullopt;
}

WeatherPresets WeatherPresets::load(const std::filesystem::path& path) {
  return parse(read_file(path), path.string());
}

WeatherPresets WeatherPresets::parse(std::string_view xml, std::string source) {
  pugi::xml_document doc;
  const pugi::xml_node root = detail::load_xml(doc, xml, source, "weathers");
  const XmlSource src{source, xml};
  WeatherPresets out;
  std::size_t index = 0;
  for (const pugi::xml_node c : root.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string cpath = "case[" + std::to_string(index++) + "]";
    if (std::strcmp(c.name(), "case") != 0)
      src.fail(c, "weathers/" + std::string(c.name()), "unexpected element, expected <case>");
    const std::string id_text = src.require_attr(c, "weather_id", cpath);
    const std::optional<int> id = parse_int(id_text);
    if (!id) src.fail(c, cpath + "@weather_id", "'" + id_text + "' is not an integer");
    if (out.find(*id) != nullptr) src.fail(c, cpath + "@weather_id", "duplicate weather_id " + id_text);
    WeatherPreset p;
    p.id = *id;
    const std::string wpath = "case[weather_id=" + id_text + "]/weather";
    std::size_t wi = 0;
    for (const pugi::xml_node w : c.children("weather")) {
      const std::string path = wpath + "[" + std::to_string(wi++) + "]";
      RouteWeather rw;
      rw.route_percentage = src.require_number(w, "route_percentage", path);
      for (const pugi::xml_attribute a : w.attributes()) {
        if (std::strcmp(a.name(), "route_percentage") == 0) continue;
        if (!detail::parse_number(a.value()))
          src.fail(w, path + "@" + a.name(), "'" + std::string(a.value()) + "' is not a finite number");
        rw.attributes[a.name()] = a.value();
        if (p.weathers.empty()) p.attributes.emplace_back(a.name(), a.value());
      }
      p.weathers.push_back(std::move(rw));
    }
    if (p.weathers.empty()) src.fail(c, wpath, "case has no <weather> element");
    out.presets_.push_back(std::move(p));
  }
  out.source_ = std::move(source);
  return out;
}

const WeatherPreset* WeatherPresets::find(int id) const {
  for (const WeatherPreset& p : presets_)
    if (p.id == id) return &p;
  return nullptr;
}

std::optional<int> WeatherPresets::match(const XmlAttributes& attributes) const {
  return match_impl(presets_, [&](const std::string& key) -> std::optional<std::string> {
    const auto it = attributes.find(key);
    if (it == attributes.end()) return std::nullopt;
    if (const std::optional<double> v = detail::parse_number(it->second)) return as_carla_float_str(*v);
    return it->second;
  });
}

std::optional<int> WeatherPresets::match(const std::map<std::string, double, std::less<>>& values) const {
  return match_impl(presets_, [&](const std::string& key) -> std::optional<std::string> {
    const auto it = values.find(key);
    if (it == values.end()) return std::nullopt;
    return as_carla_float_str(it->second);
  });
}

Json json_summary(const WeatherPresets& presets) {
  Json j;
  j["kind"] = "weather_presets";
  j["path"] = presets.source();
  j["presets"] = presets.presets().size();
  Json ids = Json::array();
  for (const WeatherPreset& p : presets.presets()) ids.push_back(p.id);
  j["ids"] = ids;
  return j;
}

}  // namespace dmoe::dataset
