// Blueprints of the synthetic world: CARLA 0.9.15 type ids with their
// bounding-box half extents (m), box offset, semantic tag and render kind.
// Extents are rounded CARLA values (the ego's are the real frame's,
// bench2drive-format.md §2.5).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/random.h"
#include "dmoe/synth/scene.h"

namespace dmoe::synth {

struct Blueprint {
  std::string_view type_id;
  std::string_view base_type;  // car / truck / van / motorcycle / bicycle (empty for non-vehicles)
  double ex, ey, ez;           // half extents
  double bbx_z;                // bbx_loc z (box centre above the actor origin)
  int semantic_tag;            // CARLA tag: 14 car, 15 truck, 18 motorcycle, 19 bicycle, 12 pedestrian
  ActorKind kind;
};

const Blueprint& ego_blueprint();                         // vehicle.lincoln.mkz_2020
const std::vector<Blueprint>& background_vehicles();     // cars, vans, trucks, two-wheelers
const std::vector<Blueprint>& emergency_vehicles();      // ambulance, police, firetruck
const Blueprint& police_car();                           // vehicle.dodge.charger_police_2020
const Blueprint& find_blueprint(std::string_view type_id);  // throws Error(kSoftware) if unknown

struct ParkedMesh {
  std::string_view mesh_path;  // type_id of a static (parked) vehicle: the mesh path
  double ex, ey, ez, bbx_z;
};
const std::vector<ParkedMesh>& parked_meshes();

struct PropBlueprint {
  std::string_view type_id;
  double ex, ey, ez, bbx_z;
  ActorKind kind;
};
const PropBlueprint& prop(std::string_view type_id);  // static.prop.* (cone, warnings, debris)

// Walker type ids walker.pedestrian.0001..0048 with gender/age.
struct WalkerBlueprint {
  std::string type_id;
  std::string gender, age;
  double ex, ey, ez;
};
WalkerBlueprint random_walker(Xoshiro256ss& rng);

// A vehicle colour "R,G,B" (CARLA recommended colours style).
std::string random_color(Xoshiro256ss& rng, unsigned char rgb[3]);

}  // namespace dmoe::synth
