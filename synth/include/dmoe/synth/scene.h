// What the camera renderer draws: a world-frame description of one instant,
// produced by the synthetic world (World) and consumed by SceneRenderer.
// All coordinates are CARLA world frame (left-handed, metres, z up), yaw in
// degrees like the anno files (bench2drive-format.md §2.1).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dmoe/dataset/anno_frame.h"

namespace dmoe::synth {

using dataset::Vec3;
using Vec2 = Eigen::Vector2d;

// Flat ground patches (z = height), drawn first, in order of `layer`.
enum class SurfaceKind : std::uint8_t { kGrass, kSidewalk, kRoad, kJunction, kParking };
struct GroundPolygon {
  SurfaceKind kind = SurfaceKind::kRoad;
  std::vector<Vec2> outline;  // closed polygon, world xy
  double height = 0.0;
};

enum class MarkingStyle : std::uint8_t { kSolidWhite, kBrokenWhite, kSolidYellow, kDoubleYellow, kStopLine };
struct LaneMarking {
  MarkingStyle style = MarkingStyle::kSolidWhite;
  std::vector<Vec3> polyline;  // world points along the marking
  double width = 0.15;         // metres
};

enum class ActorKind : std::uint8_t {
  kCar, kVan, kTruck, kBus, kMotorcycle, kBicycle, kWalker,
  kAmbulance, kPolice, kFiretruck,  // emergency vehicles (distinct colours + light bar)
  kParkedCar, kCone, kConstructionSign, kAccidentSign, kDebris
};
struct ActorBox {
  std::string id;
  ActorKind kind = ActorKind::kCar;
  Vec3 center = Vec3::Zero();  // box centre, world
  Vec3 extent = Vec3::Zero();  // HALF sizes (x length, y width, z height)
  double yaw_deg = 0.0;
  std::uint8_t r = 128, g = 128, b = 128;  // body colour
  bool siren_on = false;      // emergency light bar flashing
  bool brake_lights = false;
};

struct TrafficLightHead {
  std::string id;
  Vec3 position = Vec3::Zero();  // the head (box centre), world
  double yaw_deg = 0.0;          // facing direction
  dataset::TrafficLightState state = dataset::TrafficLightState::kRed;
};

struct StopSignPost {
  Vec3 position = Vec3::Zero();
  double yaw_deg = 0.0;
};

struct SceneSky {
  double sun_altitude_deg = 45.0;  // < 0: night
  double cloudiness = 0.0;         // 0..100
  double fog_density = 0.0;        // 0..100
  double precipitation = 0.0;      // 0..100
};

// The static part (per town) and the dynamic part (per frame) are separate so
// the static geometry can be prepared once.
struct StaticScene {
  std::vector<GroundPolygon> ground;
  std::vector<LaneMarking> markings;
  std::vector<StopSignPost> stop_signs;
};
struct DynamicScene {
  std::vector<ActorBox> actors;  // everything but the ego
  std::vector<TrafficLightHead> lights;
  SceneSky sky;
  double time_s = 0.0;  // for siren flashing
};

}  // namespace dmoe::synth
