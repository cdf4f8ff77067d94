#include "dmoe/closed_loop/leaderboard.h"

#include <cmath>

#include "dmoe/core/py_json.h"

namespace dmoe::closed_loop {
namespace {

void key(std::string& s, int level, std::string_view k, bool first = false) {
  if (!first) s += ",";
  append_py_newline(s, level);
  append_py_string(s, k);
  s += ": ";
}

void str(std::string& s, std::string_view v) { append_py_string(s, v); }
void num(std::string& s, double v) { append_py_float(s, v); }

}  // namespace

std::string save_name(const RouteSpec& r) {
  return r.record_id() + "_" + r.clip.town + "_" + r.scenario_name + "_" + std::to_string(r.clip.weather_id) +
         "_00_00_00_00_00";
}

std::string route_record_json(const RouteSpec& r, int index, const RouteOutcome& o, int level) {
  std::string s = "{";
  const int l = level + 1;
  key(s, l, "index", true);
  s += std::to_string(index);
  key(s, l, "route_id");
  str(s, r.record_id());
  key(s, l, "scenario_name");
  str(s, r.scenario_name);
  key(s, l, "weather_id");
  str(s, std::to_string(r.clip.weather_id));
  key(s, l, "save_name");
  str(s, save_name(r));
  key(s, l, "status");
  str(s, o.status);
  const auto lists = o.lists();
  std::size_t total = 0;
  for (const auto& v : lists) total += v.size();
  key(s, l, "num_infractions");
  s += std::to_string(total);
  key(s, l, "infractions");
  s += "{";
  for (std::size_t i = 0; i < eval::kInfractionCount; ++i) {
    key(s, l + 1, eval::infraction_key(static_cast<eval::Infraction>(i)), i == 0);
    if (lists[i].empty()) {
      s += "[]";
      continue;
    }
    s += "[";
    for (std::size_t m = 0; m < lists[i].size(); ++m) {
      if (m) s += ",";
      append_py_newline(s, l + 2);
      str(s, lists[i][m]);
    }
    append_py_newline(s, l + 1);
    s += "]";
  }
  append_py_newline(s, l);
  s += "}";
  key(s, l, "scores");
  s += "{";
  key(s, l + 1, "score_route", true);
  if (o.completed && o.score_route == 100.0)
    s += "100";  // the leaderboard's int 100 on success (§6.1)
  else
    num(s, o.score_route);
  key(s, l + 1, "score_penalty");
  num(s, o.score_penalty);
  key(s, l + 1, "score_composed");
  num(s, o.score_composed);
  append_py_newline(s, l);
  s += "}";
  key(s, l, "meta");
  s += "{";
  key(s, l + 1, "route_length", true);
  num(s, std::round(o.route_length * 1000.0) / 1000.0);
  key(s, l + 1, "duration_game");
  num(s, std::round(o.duration_game * 1000.0) / 1000.0);
  key(s, l + 1, "duration_system");
  num(s, std::round(o.duration_game * 1000.0) / 1000.0);
  append_py_newline(s, l);
  s += "}";
  key(s, l, "town_name");
  str(s, r.clip.town);
  append_py_newline(s, level);
  s += "}";
  return s;
}

std::string checkpoint_json(const RouteSpec& r, int index, const RouteOutcome& o) {
  std::string s = "{";
  key(s, 1, "_checkpoint", true);
  s += "{";
  key(s, 2, "global_record", true);
  s += "{}";
  key(s, 2, "progress");
  s += "[";
  append_py_newline(s, 3);
  s += "1,";
  append_py_newline(s, 3);
  s += "1";
  append_py_newline(s, 2);
  s += "]";
  key(s, 2, "records");
  s += "[";
  append_py_newline(s, 3);
  s += route_record_json(r, index, o, 3);
  append_py_newline(s, 2);
  s += "]";
  append_py_newline(s, 1);
  s += "}";
  key(s, 1, "entry_status");
  str(s, "Finished");
  key(s, 1, "eligible");
  s += "true";
  key(s, 1, "sensors");
  s += "[";
  for (int i = 0; i < 6; ++i) {
    if (i) s += ",";
    append_py_newline(s, 2);
    str(s, "carla_camera");
  }
  append_py_newline(s, 1);
  s += "]";
  // The leaderboard's global values/labels (§6.1: 15 strings), for this one route.
  const auto lists = o.lists();
  const double km = std::max(o.driven / 1000.0, 1e-9);
  auto per_km = [&](eval::Infraction i) {
    return static_cast<double>(lists[static_cast<std::size_t>(i)].size()) / km;
  };
  using I = eval::Infraction;
  const std::vector<std::pair<std::string, double>> values = {
      {"Avg. driving score", o.score_composed},
      {"Avg. route completion", o.score_route},
      {"Avg. infraction penalty", o.score_penalty},
      {"Collisions with pedestrians", per_km(I::kCollisionsPedestrian)},
      {"Collisions with vehicles", per_km(I::kCollisionsVehicle)},
      {"Collisions with layout", per_km(I::kCollisionsLayout)},
      {"Red lights infractions", per_km(I::kRedLight)},
      {"Stop sign infractions", per_km(I::kStopInfraction)},
      {"Off-road infractions", o.outside_lanes / 1000.0},
      {"Route deviations", per_km(I::kRouteDev)},
      {"Route timeouts", per_km(I::kRouteTimeout)},
      {"Agent blocked", per_km(I::kVehicleBlocked)},
      {"Yield emergency vehicles infractions", per_km(I::kYieldEmergencyVehicleInfractions)},
      {"Scenario timeouts", per_km(I::kScenarioTimeouts)},
      {"Min speed infractions", per_km(I::kMinSpeedInfractions)}};
  key(s, 1, "values");
  s += "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) s += ",";
    append_py_newline(s, 2);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f", values[i].second);
    str(s, buf);
  }
  append_py_newline(s, 1);
  s += "]";
  key(s, 1, "labels");
  s += "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) s += ",";
    append_py_newline(s, 2);
    str(s, values[i].first);
  }
  append_py_newline(s, 1);
  s += "]";
  append_py_newline(s, 0);
  s += "}";
  return s;
}

std::string metric_info_json(const std::vector<MetricTick>& ticks) {
  std::string s = "{";
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const MetricTick& t = ticks[i];
    s += i ? ", " : "";
    const double c = std::cos(t.yaw), sn = std::sin(t.yaw);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "\"%zu\": {\"acceleration\": [%.6f, %.6f, 0.0], \"angular_velocity\": [0.0, 0.0, %.6f], "
                  "\"forward_vector\": [%.6f, %.6f, 0.0], \"right_vector\": [%.6f, %.6f, 0.0], "
                  "\"location\": [%.4f, %.4f, %.4f], \"rotation\": [0.0, 0.0, %.4f]}",
                  i, t.ax, t.ay, t.wz_deg, c, sn, -sn, c, t.x, t.y, t.z,
                  t.yaw * 180.0 / 3.14159265358979323846);
    s += buf;
  }
  s += "}";
  return s;
}

}  // namespace dmoe::closed_loop
