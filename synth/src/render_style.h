// Internals of SceneRenderer: the look. Sky and lighting from the weather,
// surface and marking colours, and the low-poly models of every actor class
// (a few tapered boxes each, all inside the actor's bounding box).
#pragma once

#include <array>
#include <vector>

#include "dmoe/synth/scene.h"
#include "render_raster.h"

namespace dmoe::synth::render_detail {

struct Lighting {
  Bgr zenith, horizon;  // sky gradient ends (horizon == haze)
  Bgr haze;             // colour distant things fade to
  Bgr far_ground;       // the ground plane beyond the drawn polygons (before fog)
  double fog_k = 0.0;   // extinction per metre: fog factor = 1 - exp(-fog_k * distance)
  V3 sun;               // unit vector towards the light, world
  V3 fill;              // unit vector of a weak fill light, world
  double ambient = 0.6, direct = 0.4, fill_k = 0.15;
  double shadow = 0.65;  // contact-shadow darkening factor
  bool night = false;

  // Intensity of a non-emissive surface with world normal n.
  float shade(const V3& n) const;
  float ground_shade() const;  // horizontal surface
  float fog_factor(double distance) const;
};
Lighting lighting_from_sky(const SceneSky& sky);
Bgr sky_colour(const Lighting& l, double sin_elevation);

Bgr surface_colour(SurfaceKind kind);
Bgr marking_colour(MarkingStyle style);

// A planar convex polygon of a model in the model's local frame (x forward,
// y right, z up, metres). Its visible side (outside) points along `normal`; back faces are culled.
struct LocalFace {
  std::array<V3, 8> p;
  int n = 0;
  V3 normal = V3::UnitZ();
  Bgr colour;
  bool emissive = false;
};

// Appends the model of an actor, in its local frame centred on the box centre
// (time_s drives the siren flashing).
void build_actor_model(const ActorBox& actor, double time_s, std::vector<LocalFace>& out);
// Traffic light: pole from `ground_z_local` (relative to the head centre) up to
// the head, head centred at the origin, lamps on the face that points along
// local +x = yaw (towards the traffic it controls). `metres_per_pixel` at the
// light's distance lets the lamps keep ~2.5 px far away.
void build_traffic_light_model(const TrafficLightHead& light, double ground_z_local, double metres_per_pixel,
                               std::vector<LocalFace>& out);
// Stop sign: post from the position (its base on the ground) and a red octagon
// facing along yaw.
void build_stop_sign_model(std::vector<LocalFace>& out);

}  // namespace dmoe::synth::render_detail
