#include "dmoe/synth/clip_world.h"

#include <algorithm>

#include "dmoe/core/stable_hash.h"
#include "dmoe/synth/weather_presets.h"

namespace dmoe::synth {
namespace {

constexpr int kLightIdBase = 20;  // anno ids of the traffic lights (then the signs)

bool is_night(const dataset::Weather& w) { return w.sun_altitude_angle < 0.0; }
bool is_foggy(const dataset::Weather& w) { return w.fog_density >= 40.0; }

// The actor ids start after the lights and signs, at a seeded offset; then the scenario.
std::unique_ptr<Scenario> number_actors_then_scenario(World& world, Xoshiro256ss& rng, const Town& town,
                                                      const ClipSpec& spec) {
  world.set_next_actor_id(kLightIdBase + static_cast<int>(town.lights.size() + town.signs.size()) + 80 +
                          rng.range_modulo(0, 60));
  return make_scenario(spec.scenario);
}

}  // namespace

ClipWorld::ClipWorld(const Town& town, const ClipSpec& s, int width, int height)
    : spec(s),
      weather(weather_preset(s.weather_id)),
      world(town, seed_from_pair(s.seed, 1)),
      rng(seed_from_pair(s.seed, 2)),
      scenario(number_actors_then_scenario(world, rng, town, s)),
      builder(world, rng, is_night(weather), is_foggy(weather)),
      anno(width, height, weather, kLightIdBase, kLightIdBase + static_cast<int>(town.lights.size())) {
  scenario->setup(builder);
  ego = &builder.ego_driver();

  // Global plan (dense 1 m + sparse), with the route's own lane changes at their earliest positions.
  std::vector<RouteLaneChange> changes;
  LateralProfile planned(ego->profile().at(ego->progress()));
  {
    double d = planned.at(ego->progress());
    for (const auto& pc : ego->config().lane_changes) {
      const double s0 = std::max(pc.s_min, ego->progress());
      d += pc.direction * ego->config().lane_width;
      planned.add(s0, s0 + 20.0, d);
      changes.push_back({s0, s0 + 20.0, pc.direction});
    }
    if (ego->config().parking_exit) planned = LateralProfile(0.0);
  }
  dense = dense_plan(*ego->path(), planned, changes, std::max(0.0, ego->progress() - 2.0));
  sparse = downsample_plan(dense, 50.0);
}

}  // namespace dmoe::synth
