#include "dmoe/synth/world_scene.h"

#include "synth_math.h"

namespace dmoe::synth {

DynamicScene snapshot_scene(const World& w, const dataset::Weather& weather) {
  DynamicScene ds;
  ds.time_s = w.time();
  ds.sky.sun_altitude_deg = weather.sun_altitude_angle;
  ds.sky.cloudiness = weather.cloudiness;
  ds.sky.fog_density = weather.fog_density;
  ds.sky.precipitation = weather.precipitation;
  const auto& actors = w.actors();
  ds.actors.reserve(actors.size());
  for (std::size_t i = 1; i < actors.size(); ++i) {
    const Actor& a = actors[i];
    if (!a.alive) continue;
    ActorBox b;
    b.id = std::to_string(a.id);
    b.kind = a.kind;
    const Vec2 c = a.pos + a.bbx_loc.x() * heading_vec(a.yaw) + a.bbx_loc.y() * right_vec(a.yaw);
    b.center = Vec3(c.x(), c.y(), a.z + a.bbx_loc.z());
    b.extent = a.extent;
    b.yaw_deg = wrap_deg(a.yaw * kDegPerRad);
    b.r = a.rgb[0];
    b.g = a.rgb[1];
    b.b = a.rgb[2];
    b.siren_on = a.siren;
    b.brake_lights = (a.lights & dataset::light_bits::kBrake) != 0;
    ds.actors.push_back(std::move(b));
  }
  const Town& t = w.town();
  ds.lights.reserve(t.lights.size());
  for (const auto& l : t.lights) {
    TrafficLightHead h;
    h.id = std::to_string(l.index);
    h.position = l.head;
    h.yaw_deg = l.yaw_deg;
    h.state = w.light_state(l.index);
    ds.lights.push_back(std::move(h));
  }
  return ds;
}

}  // namespace dmoe::synth
