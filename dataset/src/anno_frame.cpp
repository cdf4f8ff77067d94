// Helpers of the typed anno frame (anno_frame.h).
#include "dmoe/dataset/anno_frame.h"

#include <charconv>

namespace dmoe::dataset {

// RoadOption names as CARLA's agents spell them (bench2drive-format.md §2.2 "Commands").
const char* command_name(Command c) {
  switch (c) {
    case Command::kVoid: return "VOID";
    case Command::kLeft: return "LEFT";
    case Command::kRight: return "RIGHT";
    case Command::kStraight: return "STRAIGHT";
    case Command::kLaneFollow: return "LANEFOLLOW";
    case Command::kChangeLaneLeft: return "CHANGELANELEFT";
    case Command::kChangeLaneRight: return "CHANGELANERIGHT";
  }
  return "UNKNOWN";
}

std::optional<Command> command_from_int(std::int64_t v) {
  if (v == -1 || (v >= 1 && v <= 6)) return static_cast<Command>(v);
  return std::nullopt;
}

const char* box_class_name(BoxClass c) {
  switch (c) {
    case BoxClass::kEgoVehicle: return "ego_vehicle";
    case BoxClass::kVehicle: return "vehicle";
    case BoxClass::kWalker: return "walker";
    case BoxClass::kTrafficLight: return "traffic_light";
    case BoxClass::kTrafficSign: return "traffic_sign";
  }
  return "unknown";
}

const char* traffic_light_state_name(TrafficLightState s) {
  switch (s) {
    case TrafficLightState::kRed: return "Red";
    case TrafficLightState::kYellow: return "Yellow";
    case TrafficLightState::kGreen: return "Green";
    case TrafficLightState::kOff: return "Off";
    case TrafficLightState::kUnknown: return "Unknown";
  }
  return "Unknown";
}

// light_state is str(carla.VehicleLightState): a flag name when the value is
// exactly one named flag (or NONE/All), else the decimal bitmask
// (bench2drive-format.md §2.3; LibCarla rpc/VehicleLightState.h).
std::uint32_t BoundingBox::light_mask() const {
  const std::string_view s = light_state;
  if (s.empty()) return 0;
  if (s.front() >= '0' && s.front() <= '9') {
    std::uint32_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return (r.ec == std::errc() && r.ptr == s.data() + s.size()) ? v : 0;
  }
  struct Named {
    std::string_view name;
    std::uint32_t bits;
  };
  static constexpr Named kNames[] = {
      {"NONE", 0},
      {"Position", light_bits::kPosition},
      {"LowBeam", light_bits::kLowBeam},
      {"HighBeam", light_bits::kHighBeam},
      {"Brake", light_bits::kBrake},
      {"RightBlinker", light_bits::kRightBlinker},
      {"LeftBlinker", light_bits::kLeftBlinker},
      {"Reverse", light_bits::kReverse},
      {"Fog", light_bits::kFog},
      {"Interior", light_bits::kInterior},
      {"Special1", light_bits::kSpecial1},
      {"Special2", light_bits::kSpecial2},
      {"All", 0xFFFFFFFFu},
  };
  for (const Named& n : kNames) {
    if (n.name == s) return n.bits;
  }
  return 0;  // "None" (the call failed) or anything unknown
}

const Sensor* AnnoFrame::find_sensor(std::string_view name) const {
  for (const Sensor& s : sensors) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

}  // namespace dmoe::dataset
