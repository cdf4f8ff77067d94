#include "dmoe/synth/catalog.h"

#include <array>
#include <cstdio>

#include "dmoe/core/error.h"

namespace dmoe::synth {

const Blueprint& ego_blueprint() {
  // The real frame's ego box (bench2drive-format.md §2.5).
  static const Blueprint kEgo{"vehicle.lincoln.mkz_2020", "car", 2.44619083404541, 0.9183566570281982,
                              0.7451388239860535, 0.748845100402832, 14, ActorKind::kCar};
  return kEgo;
}

const std::vector<Blueprint>& background_vehicles() {
  static const std::vector<Blueprint> kAll = {
      {"vehicle.lincoln.mkz_2020", "car", 2.446, 0.918, 0.745, 0.749, 14, ActorKind::kCar},
      {"vehicle.audi.tt", "car", 2.090, 0.998, 0.692, 0.692, 14, ActorKind::kCar},
      {"vehicle.tesla.model3", "car", 2.396, 1.082, 0.744, 0.744, 14, ActorKind::kCar},
      {"vehicle.toyota.prius", "car", 2.257, 1.007, 0.763, 0.763, 14, ActorKind::kCar},
      {"vehicle.nissan.patrol_2021", "car", 2.782, 1.075, 1.025, 1.025, 14, ActorKind::kCar},
      {"vehicle.mercedes.coupe_2020", "car", 2.336, 1.010, 0.727, 0.727, 14, ActorKind::kCar},
      {"vehicle.mini.cooper_s_2021", "car", 2.264, 1.034, 0.888, 0.888, 14, ActorKind::kCar},
      {"vehicle.ford.mustang", "car", 2.359, 0.948, 0.650, 0.650, 14, ActorKind::kCar},
      {"vehicle.audi.etron", "car", 2.428, 1.032, 0.819, 0.819, 14, ActorKind::kCar},
      {"vehicle.volkswagen.t2_2021", "van", 2.202, 0.899, 1.036, 1.036, 14, ActorKind::kVan},
      {"vehicle.mercedes.sprinter", "van", 2.958, 0.995, 1.278, 1.278, 14, ActorKind::kVan},
      {"vehicle.carlamotors.carlacola", "truck", 2.602, 1.308, 1.242, 1.242, 15, ActorKind::kTruck},
      {"vehicle.carlamotors.european_hgv", "truck", 3.989, 1.303, 1.853, 1.853, 15, ActorKind::kTruck},
      {"vehicle.kawasaki.ninja", "motorcycle", 1.017, 0.402, 0.638, 0.638, 18, ActorKind::kMotorcycle},
      {"vehicle.yamaha.yzf", "motorcycle", 1.104, 0.434, 0.628, 0.628, 18, ActorKind::kMotorcycle},
      {"vehicle.diamondback.century", "bicycle", 0.821, 0.186, 0.539, 0.539, 19, ActorKind::kBicycle},
  };
  return kAll;
}

const std::vector<Blueprint>& emergency_vehicles() {
  // special_type == 'emergency' blueprints (bench2drive-format.md §2.3).
  static const std::vector<Blueprint> kAll = {
      {"vehicle.ford.ambulance", "van", 3.182, 1.175, 1.212, 1.212, 14, ActorKind::kAmbulance},
      {"vehicle.dodge.charger_police_2020", "car", 2.500, 1.035, 0.780, 0.780, 14, ActorKind::kPolice},
      {"vehicle.carlamotors.firetruck", "truck", 4.234, 1.447, 1.906, 1.906, 15, ActorKind::kFiretruck},
  };
  return kAll;
}

const Blueprint& police_car() { return emergency_vehicles()[1]; }

const Blueprint& find_blueprint(std::string_view type_id) {
  if (type_id == ego_blueprint().type_id) return ego_blueprint();
  for (const auto& b : background_vehicles())
    if (b.type_id == type_id) return b;
  for (const auto& b : emergency_vehicles())
    if (b.type_id == type_id) return b;
  throw Error(ExitCode::kSoftware, "", "type_id", "unknown blueprint " + std::string(type_id));
}

const std::vector<ParkedMesh>& parked_meshes() {
  // Static mesh paths as in Bench2Drive static vehicles (bench2drive-format.md §2.3).
  static const std::vector<ParkedMesh> kAll = {
      {"/Game/Carla/Static/Car/4Wheeled/ParkedVehicles/Lincoln/SM_LincolnParked.SM_LincolnParked", 2.45, 1.05, 0.75,
       0.75},
      {"/Game/Carla/Static/Car/4Wheeled/ParkedVehicles/MercedesCCC/SM_MercedesCCC_Parked.SM_MercedesCCC_Parked", 2.35,
       1.0, 0.72, 0.72},
      {"/Game/Carla/Static/Car/4Wheeled/ParkedVehicles/NissanMicra/SM_NissanMicra_parked.SM_NissanMicra_parked", 1.85,
       0.9, 0.77, 0.77},
      {"/Game/Carla/Static/Car/4Wheeled/ParkedVehicles/ToyotaPrius/SM_ToyotaPrius_parked.SM_ToyotaPrius_parked", 2.26,
       1.0, 0.76, 0.76},
      {"/Game/Carla/Static/Car/4Wheeled/ParkedVehicles/Mini2021/SM_Mini2021_parked.SM_Mini2021_parked", 2.26, 1.03,
       0.88, 0.88},
      {"/Game/Carla/Static/Truck/ParkedTruck/SM_Truck_parked.SM_Truck_parked", 3.6, 1.3, 1.6, 1.6},
  };
  return kAll;
}

const PropBlueprint& prop(std::string_view type_id) {
  static const std::array<PropBlueprint, 6> kAll = {{
      {"static.prop.constructioncone", 0.17, 0.17, 0.35, 0.35, ActorKind::kCone},
      {"static.prop.trafficwarning", 1.10, 1.60, 1.45, 1.45, ActorKind::kConstructionSign},
      {"static.prop.warningconstruction", 0.53, 0.67, 0.92, 0.93, ActorKind::kConstructionSign},
      {"static.prop.warningaccident", 0.53, 0.67, 0.92, 0.93, ActorKind::kAccidentSign},
      {"static.prop.dirtdebris01", 1.20, 1.10, 0.05, 0.05, ActorKind::kDebris},
      {"static.prop.dirtdebris02", 1.40, 1.20, 0.05, 0.05, ActorKind::kDebris},
  }};
  for (const auto& p : kAll)
    if (p.type_id == type_id) return p;
  throw Error(ExitCode::kSoftware, "", "type_id", "unknown prop " + std::string(type_id));
}

WalkerBlueprint random_walker(Xoshiro256ss& rng) {
  WalkerBlueprint w;
  const int n = rng.range_modulo(1, 48);
  char buf[32];
  std::snprintf(buf, sizeof buf, "walker.pedestrian.%04d", n);
  w.type_id = buf;
  const bool child = n >= 9 && n <= 14;  // CARLA 0.9.15: 0009-0014 are children
  w.gender = (n % 2 == 0) ? "female" : "male";
  w.age = child ? "child" : "adult";
  w.ex = child ? 0.15 : 0.187;
  w.ey = w.ex;
  w.ez = child ? 0.62 : 0.93;
  return w;
}

std::string random_color(Xoshiro256ss& rng, unsigned char rgb[3]) {
  static const unsigned char kPalette[][3] = {{17, 37, 103},  {180, 180, 180}, {20, 20, 20},   {240, 240, 240},
                                              {150, 20, 20},  {30, 90, 40},    {200, 160, 40}, {90, 60, 130},
                                              {100, 100, 110}, {0, 110, 160},  {190, 80, 20},  {60, 40, 30}};
  const auto& c = kPalette[rng.below_modulo(std::size(kPalette))];
  rgb[0] = c[0];
  rgb[1] = c[1];
  rgb[2] = c[2];
  return std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]);
}

}  // namespace dmoe::synth
