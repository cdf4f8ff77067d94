// The leaderboard files of a closed-loop run (bench2drive-format.md §6.1,
// §6.2, §6.5), so that `dmoe eval bench2drive` reads them as it reads a real
// Bench2Drive run:
//  - one checkpoint file per route, results/<RouteScenario_id>.json:
//    {"_checkpoint": {"global_record": {}, "progress": [1, 1], "records":
//    [RouteRecord]}, "entry_status": "Finished", "eligible": true, "sensors",
//    "values", "labels"}, written as json.dump(indent=4) writes it;
//  - results/merged.json from them with the eval library's own merge;
//  - metric_info/<save_name>/metric_info.json (per 20 Hz tick: world-frame
//    acceleration, angular velocity in deg/s as CARLA gives it, forward and
//    right vectors, location, rotation) for Driving Smoothness.
// Nothing time-dependent is written: save_name's date is 00_00_00_00_00 and
// meta.duration_system is the simulated time (outputs stay byte-identical).
#pragma once

#include <string>
#include <vector>

#include "dmoe/closed_loop/infractions.h"
#include "dmoe/closed_loop/route.h"

namespace dmoe::closed_loop {

struct MetricTick {
  double ax = 0, ay = 0, wz_deg = 0;  // world acceleration, yaw rate (deg/s)
  double x = 0, y = 0, z = 0, yaw = 0;
};

std::string save_name(const RouteSpec& r);
// The RouteRecord object (§6.1 key order) at `indent` levels, Python's json.dump(indent=4) text.
std::string route_record_json(const RouteSpec& r, int index, const RouteOutcome& o, int level);
// A whole checkpoint file holding one finished route.
std::string checkpoint_json(const RouteSpec& r, int index, const RouteOutcome& o);
std::string metric_info_json(const std::vector<MetricTick>& ticks);

}  // namespace dmoe::closed_loop
