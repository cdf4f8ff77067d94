#include "dmoe/synth/weather_presets.h"

#include <algorithm>
#include <map>

#include "dmoe/core/error.h"

namespace dmoe::synth {
namespace {
struct Preset {
  int id;
  double cloudiness, precipitation, deposits, wetness, wind, sun_azimuth, sun_altitude, fog_density;
};
// Values of weather.xml (route_percentage 0 and 100 are identical in every case).
constexpr Preset kPresets[] = {
    {0, 5, 0, 0, 0, 10, -1, 90, 2},       {1, 5, 0, 0, 0, 10, -1, 15, 2},       {2, 20, 30, 50, 0, 30, -1, 45, 3},
    {3, 60, 60, 60, 0, 60, -1, 45, 3},    {5, 80, 0, 50, 20, 10, -1, 45, 3},    {6, 5, 0, 50, 0, 10, -1, 15, 10},
    {7, 5, 0, 0, 0, 10, -1, 45, 2},       {8, 100, 100, 90, 0, 100, -1, 45, 7}, {9, 70, 60, 60, 0, 60, -1, 45, 50},
    {10, 40, 100, 90, 0, 100, -1, 0, 7},  {11, 100, 60, 60, 0, 60, -1, 45, 50}, {12, 5, 0, 0, 0, 10, -1, 45, 50},
    {13, 5, 0, 0, 0, 10, -1, 15, 50},     {14, 100, 100, 50, 50, 100, -1, 45, 10}, {15, 100, 50, 100, 80, 80, -1, 45, 10},
    {18, 40, 0, 50, 0, 10, -1, 15, 2},    {19, 40, 0, 50, 0, 10, -1, -90, 2},   {20, 60, 30, 50, 60, 30, -1, -90, 3},
    {21, 100, 100, 90, 100, 100, -1, -90, 3}, {22, 5, 0, 0, 0, 10, -1, -90, 60}, {23, 80, 60, 60, 80, 60, -1, -90, 60},
    {25, 100, 100, 90, 100, 100, -1, -90, 100}, {26, 50, 0, 0, 0, 0, 0, 70, 0},
};
}  // namespace

const std::vector<int>& weather_ids() {
  static const std::vector<int> kIds = [] {
    std::vector<int> v;
    for (const auto& p : kPresets) v.push_back(p.id);
    return v;
  }();
  return kIds;
}

const dataset::Weather& weather_preset(int id) {
  static const std::map<int, dataset::Weather> kMap = [] {
    std::map<int, dataset::Weather> m;
    for (const auto& p : kPresets) {
      dataset::Weather w;
      w.cloudiness = p.cloudiness;
      w.precipitation = p.precipitation;
      w.precipitation_deposits = p.deposits;
      w.wind_intensity = p.wind;
      w.sun_azimuth_angle = p.sun_azimuth;
      w.sun_altitude_angle = p.sun_altitude;
      w.fog_density = p.fog_density;
      w.fog_distance = 0.0;
      w.wetness = p.wetness;
      w.fog_falloff = 0.0;
      m[p.id] = w;
    }
    return m;
  }();
  auto it = kMap.find(id);
  if (it == kMap.end()) throw Error(ExitCode::kUsage, "", "weather", "no weather preset " + std::to_string(id));
  return it->second;
}

}  // namespace dmoe::synth
