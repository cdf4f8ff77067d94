// The leaderboard's weather presets, B2D leaderboard/data/weather.xml
// (../shared/reference/bench2drive-format.md §1.2, §5.1):
//   <weathers><case weather_id="N"><weather route_percentage="0" cloudiness="…" …/>
//                                   <weather route_percentage="100" …/></case>…</weathers>
// 23 presets, ids 0–3, 5–15, 18–23, 25, 26. A clip's "Weather<id>" is such an id.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/dataset/route_file.h"

namespace dmoe::dataset {

struct WeatherPreset {
  int id = 0;
  // The attributes of the case's first <weather> except route_percentage, in
  // document order, exactly as written (e.g. {"cloudiness", "5.0"}).
  std::vector<std::pair<std::string, std::string>> attributes;
  std::vector<RouteWeather> weathers;  // every <weather> of the case

  // A numeric attribute of the first weather; nullopt when absent.
  std::optional<double> value(std::string_view key) const;
};

class WeatherPresets {
 public:
  // Error(kNoInput) for a missing file; Error(kDataErr, file, field) for bad XML,
  // a missing/non-integer weather_id, a duplicate id, a case without <weather>.
  static WeatherPresets load(const std::filesystem::path& path);
  static WeatherPresets parse(std::string_view xml, std::string source);

  const std::string& source() const { return source_; }
  const std::vector<WeatherPreset>& presets() const { return presets_; }
  const WeatherPreset* find(int id) const;

  // The leaderboard's get_weather_id (§5.1): the id of the first preset whose
  // first-weather attributes (except route_percentage) all string-equal the
  // given ones, where a given value v is compared as Python's
  // str(float32(v)) (carla.WeatherParameters holds float32) — so "5", "5.0"
  // and 5.0 all match "5.0". Extra given keys are ignored; a missing key or a
  // non-numeric value that is not string-equal means no match. nullopt when
  // none matches (the leaderboard then records None).
  std::optional<int> match(const XmlAttributes& attributes) const;
  std::optional<int> match(const std::map<std::string, double, std::less<>>& values) const;

 private:
  std::string source_;
  std::vector<WeatherPreset> presets_;
};

// {kind, path, presets, ids[]}.
Json json_summary(const WeatherPresets& presets);

}  // namespace dmoe::dataset
