// The routes of a closed-loop run: the clips `dmoe synth` plans for a preset
// and seed (same scenarios, towns, seeds and weathers), or the routes of a
// routes XML. Every route is one synthetic clip world (synth/clip_world.h)
// driven from the ego's start for at most route_max_length metres.
//
// Routes XML (bench2drive-format.md §5.1): `<route id town>` with
// `<waypoints>` (the sparse plan, world metres) and one
// `<scenario name="<Type>_<k>" type="<Type>">` holding `<trigger_point>` (the
// ego's start) and two parameters of this world: `<seed value>` (the clip
// seed) and `<weather_id value>`; a route without a seed gets
// fnv1a("route:<id>"), without a weather 1. `dmoe eval bench2drive` reads the
// file as any route XML (abilities by scenario type).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/synth/synth_runner.h"

namespace dmoe::closed_loop {

struct RouteSpec {
  std::string id;             // route id ("RouteScenario_<id>_rep0" in the records)
  std::string scenario_name;  // "<Type>_<k>"
  synth::ClipSpec clip;       // scenario, town, seed, weather
  std::string record_id() const { return "RouteScenario_" + id + "_rep0"; }
};

// As `dmoe synth --preset P --seed N` plans its clips; route id = the clip's route id.
std::vector<RouteSpec> routes_from_preset(const std::string& preset, std::uint64_t seed);
// Error(kNoInput) / Error(kDataErr, file, field) for a bad file, an unknown
// town or scenario type.
std::vector<RouteSpec> routes_from_file(const std::filesystem::path& path);

// What routes.xml says of one route (filled by the harness once the world is built).
struct RouteXmlEntry {
  RouteSpec spec;
  std::vector<std::array<double, 3>> waypoints;
  double trigger_x = 0, trigger_y = 0, trigger_z = 0, trigger_yaw_deg = 0;
};
std::string routes_xml(const std::vector<RouteXmlEntry>& routes);

}  // namespace dmoe::closed_loop
