// Fixture paths and helpers shared by the eval tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_support.h"

namespace dmoe::eval::testing {

inline std::filesystem::path b2d220_xml() {
  return test::fixture("bench2drive/Thinklab-SJTU_Bench2Drive/leaderboard/data/bench2drive220.xml");
}
inline std::filesystem::path uniad_base() {
  return test::fixture("bench2drive/Thinklab-SJTU_Bench2DriveZoo/analysis/UniAD-Base.json");
}
inline std::filesystem::path pdm_dir() {
  return test::fixture("bench2drive/carla_garage_pdm_lite_b2d_traj/Bench2Drive/pdm_lite_b2d_traj");
}
inline std::filesystem::path taxonomy(const std::string& rel) {
  return test::fixture("bench2drive/lloitesa013_bench2drive-failure-taxonomy/results/" + rel);
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary);
  f << text;
}

// A minimal merged.json record (schema of bench2drive-format.md §6.1).
struct RecordSpec {
  std::string route;  // XML route id
  std::string status = "Completed";
  double score_route = 100;
  double score_penalty = 1.0;
  std::map<std::string, std::vector<std::string>> lists;  // non-empty infraction lists
  std::string save_name;                                  // default RouteScenario_<id>_rep0_save
};

inline RecordSpec spec(std::string route) {
  RecordSpec s;
  s.route = std::move(route);
  return s;
}

inline nlohmann::ordered_json record_json(const RecordSpec& s) {
  static const char* keys[] = {"collisions_layout",     "collisions_pedestrian",
                               "collisions_vehicle",    "red_light",
                               "stop_infraction",       "outside_route_lanes",
                               "min_speed_infractions", "yield_emergency_vehicle_infractions",
                               "scenario_timeouts",     "route_dev",
                               "vehicle_blocked",       "route_timeout"};
  nlohmann::ordered_json inf = nlohmann::ordered_json::object();
  std::size_t n = 0;
  for (const char* k : keys) {
    std::vector<std::string> v;
    if (auto it = s.lists.find(k); it != s.lists.end())
      v = it->second;
    else if (std::string(k) == "min_speed_infractions")
      v = {"Average speed is 100.0% of the surrounding traffic's one"};
    n += v.size();
    inf[k] = v;
  }
  nlohmann::ordered_json r;
  r["route_id"] = "RouteScenario_" + s.route + "_rep0";
  r["scenario_name"] = "X_1";
  r["weather_id"] = "1";
  r["save_name"] = s.save_name.empty() ? "RouteScenario_" + s.route + "_rep0_save" : s.save_name;
  r["status"] = s.status;
  r["num_infractions"] = n;
  r["infractions"] = inf;
  r["scores"] = {{"score_route", s.score_route},
                 {"score_penalty", s.score_penalty},
                 {"score_composed", s.score_route * s.score_penalty}};
  r["meta"] = {{"route_length", 100.0}, {"duration_game", 10.0}, {"duration_system", 20.0}};
  r["town_name"] = "Town12";
  return r;
}

inline std::string merged_json_text(const std::vector<RecordSpec>& specs) {
  nlohmann::ordered_json recs = nlohmann::ordered_json::array();
  for (const auto& s : specs) recs.push_back(record_json(s));
  nlohmann::ordered_json j;
  j["_checkpoint"] = {{"records", recs}};
  j["eval num"] = specs.size();
  return j.dump(4);
}

}  // namespace dmoe::eval::testing
