// A typed Bench2Drive anno frame: every field of
// ../shared/reference/bench2drive-format.md §2 (top level §2.2, boxes §2.3,
// sensors §2.4). Coordinates are exactly as on disk: CARLA/UE4 world frame
// (left-handed, z up), rotations in degrees as [pitch, roll, yaw].
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dmoe::dataset {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;

// CARLA RoadOption values (reference §2.2 "Commands").
enum class Command : int {
  kVoid = -1,
  kLeft = 1,
  kRight = 2,
  kStraight = 3,
  kLaneFollow = 4,
  kChangeLaneLeft = 5,
  kChangeLaneRight = 6,
};
const char* command_name(Command c);                   // "LEFT", "CHANGELANELEFT", ...
std::optional<Command> command_from_int(std::int64_t v);  // nullopt for values outside the enum

enum class BoxClass : std::uint8_t { kEgoVehicle, kVehicle, kWalker, kTrafficLight, kTrafficSign };
const char* box_class_name(BoxClass c);  // the on-disk strings: "ego_vehicle", "vehicle", ...

// carla.TrafficLightState (reference §2.3): an integer on disk.
enum class TrafficLightState : int { kRed = 0, kYellow = 1, kGreen = 2, kOff = 3, kUnknown = 4 };
const char* traffic_light_state_name(TrafficLightState s);  // "Red", "Yellow", "Green", "Off", "Unknown"

// CARLA VehicleLightState bits (reference §2.3).
namespace light_bits {
inline constexpr std::uint32_t kPosition = 1, kLowBeam = 2, kHighBeam = 4, kBrake = 8,
                               kRightBlinker = 16, kLeftBlinker = 32, kReverse = 64, kFog = 128,
                               kInterior = 256, kSpecial1 = 512, kSpecial2 = 1024;
}

struct Weather {
  double cloudiness = 0, precipitation = 0, precipitation_deposits = 0, wind_intensity = 0,
         sun_azimuth_angle = 0, sun_altitude_angle = 0, fog_density = 0, fog_distance = 0,
         wetness = 0, fog_falloff = 0;
};

// One entry of bounding_boxes. Fields absent for a class keep their defaults;
// the has_* flags say which optional groups were present.
struct BoundingBox {
  BoxClass cls = BoxClass::kVehicle;
  std::string id;        // always a string on disk
  std::string type_id;   // blueprint id or mesh path
  std::string state;     // vehicles: "dynamic" | "static"; empty otherwise
  std::string base_type; // car/truck/van/motorcycle/bicycle; empty when absent
  std::string color;     // "R,G,B"; empty when absent

  Vec3 location = Vec3::Zero();  // actor transform, world
  Vec3 rotation = Vec3::Zero();  // [pitch, roll, yaw] deg
  Vec3 bbx_loc = Vec3::Zero();   // box offset in the actor frame (absent for lights/some signs)
  Vec3 center = Vec3::Zero();    // world
  Vec3 extent = Vec3::Zero();    // HALF sizes
  std::vector<Vec3> world_cord;  // 8 corners, or empty when absent
  std::vector<int> semantic_tags;  // flattened (the ego's is nested [[14]] on disk)

  double speed = 0;     // m/s (NaN allowed)
  double brake = 0;     // may be NaN on disk
  double distance = 0;  // 2D distance to the ego (not for the ego)
  std::int64_t num_points = -1;
  std::string light_state;  // vehicles: "NONE", "131", "1539", ...
  std::int64_t road_id = 0, lane_id = 0, section_id = 0;

  // world2ego / world2vehicle / world2ped / world2sign, when present.
  bool has_world2local = false;
  Mat4 world2local = Mat4::Identity();

  // Walkers.
  std::string gender, age;
  std::vector<std::array<Vec3, 2>> bone;

  // Traffic lights and signs.
  bool affects_ego = false;
  std::optional<TrafficLightState> light;  // traffic lights only
  bool has_trigger_volume = false;
  Vec3 trigger_volume_location = Vec3::Zero();
  Vec3 trigger_volume_rotation = Vec3::Zero();
  Vec3 trigger_volume_extent = Vec3::Zero();

  bool is_static_vehicle() const { return cls == BoxClass::kVehicle && state == "static"; }
  // Vehicle light bitmask parsed from light_state (decimal or flag name); 0 if unknown.
  std::uint32_t light_mask() const;
};

enum class SensorKind : std::uint8_t { kCamera, kRadar, kLidar };

struct Sensor {
  std::string name;  // "CAM_FRONT", "RADAR_BACK_LEFT", "LIDAR_TOP", ...
  SensorKind kind = SensorKind::kCamera;
  Vec3 location = Vec3::Zero();  // world
  Vec3 rotation = Vec3::Zero();  // [pitch, roll, yaw] deg, world
  Mat4 world2sensor = Mat4::Identity();  // world2cam / world2radar / world2lidar
  Mat4 sensor2ego = Mat4::Identity();    // cam2ego / radar2ego / lidar2ego
  // Cameras only.
  Mat3 intrinsic = Mat3::Identity();
  double fov = 0;
  int image_width = 0, image_height = 0;
};

struct AnnoFrame {
  std::string source;  // file it was read from (for messages)
  int index = -1;      // frame number from the file name, -1 if unknown

  double x = 0, y = 0;  // ego (GNSS-derived) world position
  double throttle = 0, steer = 0, brake = 0;
  bool reverse = false;
  double theta = 0;  // compass rad; may be NaN
  double speed = 0;  // m/s
  double x_command_far = 0, y_command_far = 0;
  Command command_far = Command::kLaneFollow;
  double x_command_near = 0, y_command_near = 0;
  Command command_near = Command::kLaneFollow;
  bool should_brake = false;
  double x_target = 0, y_target = 0;
  Command next_command = Command::kLaneFollow;
  Weather weather;
  Vec3 acceleration = Vec3::Zero();      // IMU, incl. gravity
  Vec3 angular_velocity = Vec3::Zero();  // IMU, rad/s
  bool only_ap_brake = false;

  std::vector<BoundingBox> boxes;  // boxes[0] is the ego (checked when read)
  std::vector<Sensor> sensors;     // in file order

  const BoundingBox& ego() const { return boxes.front(); }
  const Sensor* find_sensor(std::string_view name) const;
};

}  // namespace dmoe::dataset
