// Bench2Drive anno frame reader: JSON (dmoe::json) -> typed AnnoFrame.
// Field list and per-class key sets: ../shared/reference/bench2drive-format.md
// §2.2 (top level), §2.3 (bounding_boxes), §2.4 (sensors), §8 (pitfalls).
//
// Speed: each JSON object is walked once; its keys are mapped to slots through
// a small perfect-enough hash table, then the slots are converted with type
// checks. Error paths (field names, messages) are built only when failing.
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/geometry.h"

#include <array>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <limits>
#include <numbers>
#include <nlohmann/json.hpp>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/gzip.h"

namespace dmoe::dataset {
namespace {

using json::Value;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------- key tables

// Maps the keys of one object kind to dense slot numbers (their position in
// `names`). Open addressing over 128 entries; lookups compare the full key.
class KeyTable {
 public:
  template <std::size_t N>
  constexpr explicit KeyTable(const std::array<std::string_view, N>& names) {
    static_assert(N < kSize / 2);
    slot_.fill(-1);
    for (std::size_t i = 0; i < N; ++i) {
      std::size_t h = hash(names[i]);
      while (slot_[h] >= 0) h = (h + 1) & (kSize - 1);
      keys_[h] = names[i];
      slot_[h] = static_cast<std::int8_t>(i);
    }
  }
  int lookup(std::string_view k) const {
    if (k.empty()) return -1;
    std::size_t h = hash(k);
    while (slot_[h] >= 0) {
      if (same(keys_[h], k)) return slot_[h];
      h = (h + 1) & (kSize - 1);
    }
    return -1;
  }

 private:
  static constexpr std::size_t kSize = 128;
  // Equal keys? Short keys are compared with two overlapping loads each (all
  // within both strings), which beats a memcmp call.
  static bool same(std::string_view a, std::string_view b) {
    const std::size_t n = a.size();
    if (n != b.size()) return false;
    if (n >= 8 && n <= 16) return load<8>(a.data()) == load<8>(b.data()) &&
                                  load<8>(a.data() + n - 8) == load<8>(b.data() + n - 8);
    if (n >= 4 && n < 8) return load<4>(a.data()) == load<4>(b.data()) &&
                                load<4>(a.data() + n - 4) == load<4>(b.data() + n - 4);
    return a == b;
  }
  template <int N>
  static std::conditional_t<N == 8, std::uint64_t, std::uint32_t> load(const char* p);
  static constexpr std::size_t hash(std::string_view k) {
    const auto c = [&](std::size_t i) { return static_cast<std::size_t>(static_cast<unsigned char>(k[i])); };
    return (k.size() * 31 + c(0) * 7 + c(k.size() - 1) * 3 + c(k.size() / 2) * 11 + c(k.size() * 3 / 4)) &
           (kSize - 1);
  }
  std::array<std::string_view, kSize> keys_{};
  std::array<std::int8_t, kSize> slot_{};
};

template <int N>
std::conditional_t<N == 8, std::uint64_t, std::uint32_t> KeyTable::load(const char* p) {
  std::conditional_t<N == 8, std::uint64_t, std::uint32_t> v;
  std::memcpy(&v, p, N);
  return v;
}

// Fills slots[k] with the first member whose key maps to slot k.
template <std::size_t N>
void collect(Value obj, const KeyTable& table, std::array<Value, N>& slots) {
  slots.fill(Value());
  const std::size_t n = obj.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int s = table.lookup(obj.key_at(i));
    if (s >= 0 && !slots[static_cast<std::size_t>(s)].valid()) slots[static_cast<std::size_t>(s)] = obj.value_at(i);
  }
}

// Top level, §2.2 (in file order).
enum TopKey : std::size_t {
  kX, kY, kThrottle, kSteer, kBrake, kReverse, kTheta, kSpeed, kXCommandFar, kYCommandFar, kCommandFar,
  kXCommandNear, kYCommandNear, kCommandNear, kShouldBrake, kXTarget, kYTarget, kNextCommand, kWeather,
  kAcceleration, kAngularVelocity, kBoundingBoxes, kSensors, kOnlyApBrake, kTopKeyCount
};
constexpr std::array<std::string_view, kTopKeyCount> kTopNames = {
    "x", "y", "throttle", "steer", "brake", "reverse", "theta", "speed", "x_command_far", "y_command_far",
    "command_far", "x_command_near", "y_command_near", "command_near", "should_brake", "x_target", "y_target",
    "next_command", "weather", "acceleration", "angular_velocity", "bounding_boxes", "sensors", "only_ap_brake"};

// carla.WeatherParameters as written by _weather_to_dict (§2.2).
constexpr std::array<std::string_view, 10> kWeatherNames = {
    "cloudiness",  "precipitation", "precipitation_deposits", "wind_intensity", "sun_azimuth_angle",
    "sun_altitude_angle", "fog_density", "fog_distance", "wetness", "fog_falloff"};

// Union of the keys of every box class, §2.3.
enum BoxKey : std::size_t {
  bClass, bState, bId, bTypeId, bBaseType, bLocation, bRotation, bBbxLoc, bCenter, bExtent, bWorldCord,
  bSemanticTags, bColor, bSpeed, bBrake, bNumPoints, bDistance, bLightState, bRoadId, bLaneId, bSectionId,
  bWorld2Ego, bWorld2Vehicle, bWorld2Ped, bWorld2Sign, bGender, bAge, bBone, bAffectsEgo, bTvLocation,
  bTvRotation, bTvExtent, kBoxKeyCount
};
constexpr std::array<std::string_view, kBoxKeyCount> kBoxNames = {
    "class", "state", "id", "type_id", "base_type", "location", "rotation", "bbx_loc", "center", "extent",
    "world_cord", "semantic_tags", "color", "speed", "brake", "num_points", "distance", "light_state", "road_id",
    "lane_id", "section_id", "world2ego", "world2vehicle", "world2ped", "world2sign", "gender", "age", "bone",
    "affects_ego", "trigger_volume_location", "trigger_volume_rotation", "trigger_volume_extent"};

// Sensor calibration keys, §2.4.
enum SensorKey : std::size_t {
  sLocation, sRotation, sIntrinsic, sWorld2Cam, sCam2Ego, sFov, sImageSizeX, sImageSizeY, sWorld2Radar,
  sRadar2Ego, sWorld2Lidar, sLidar2Ego, kSensorKeyCount
};
constexpr std::array<std::string_view, kSensorKeyCount> kSensorNames = {
    "location", "rotation", "intrinsic", "world2cam", "cam2ego", "fov", "image_size_x", "image_size_y",
    "world2radar", "radar2ego", "world2lidar", "lidar2ego"};

// Built at compile time: no function-local static guards on the hot path.
constexpr KeyTable kTopTable(kTopNames);
constexpr KeyTable kWeatherTable(kWeatherNames);
constexpr KeyTable kBoxTable(kBoxNames);
constexpr KeyTable kSensorTable(kSensorNames);

// ------------------------------------------------------------ error context

std::string describe(Value v) {
  switch (v.type()) {
    case json::Type::kNull: return "null";
    case json::Type::kBool: return v.as_bool() ? "true" : "false";
    case json::Type::kNumber: return "a number";
    case json::Type::kString: {
      std::string s(v.as_string().substr(0, 40));
      return "the string \"" + s + (v.as_string().size() > 40 ? "...\"" : "\"");
    }
    case json::Type::kArray: return "an array of " + std::to_string(v.size()) + " elements";
    case json::Type::kObject: return "an object";
  }
  return "?";
}

// Where we are in the document; builds "bounding_boxes[3].extent" etc. on failure.
struct Ctx {
  enum class Kind { kTop, kWeather, kBox, kSensor };
  std::string_view source;
  Kind kind = Kind::kTop;
  std::size_t index = 0;     // box index
  std::string_view name;     // sensor name
  const char* cls = nullptr; // box class, for messages

  std::string path(std::string_view field) const {
    std::string p;
    switch (kind) {
      case Kind::kTop: break;
      case Kind::kWeather: p = "weather"; break;
      case Kind::kBox: p = "bounding_boxes[" + std::to_string(index) + "]"; break;
      case Kind::kSensor: p = "sensors." + std::string(name); break;
    }
    if (!field.empty()) {
      if (!p.empty()) p += '.';
      p += field;
    }
    return p;
  }
  [[noreturn]] [[gnu::cold]] void fail(std::string_view field, const std::string& msg) const {
    throw_data_error(std::string(source), path(field), msg);
  }
  [[noreturn]] [[gnu::cold]] void missing(std::string_view field) const {
    fail(field, cls ? std::string("missing required field (class ") + cls + ")" : "missing required field");
  }
  [[noreturn]] [[gnu::cold]] void wrong(std::string_view field, const char* expected, Value got) const {
    if (!got.valid()) missing(field);
    fail(field, std::string("expected ") + expected + ", got " + describe(got));
  }
};

// -------------------------------------------------------------- converters

inline double get_double(const Ctx& c, std::string_view f, Value v) {
  if (v.is_number()) [[likely]] return v.as_double();
  if (v.is_null() && v.valid()) return kNaN;  // Python None
  c.wrong(f, "a number", v);
}

inline std::int64_t get_int(const Ctx& c, std::string_view f, Value v) {
  if (v.is_integer()) [[likely]] return v.as_int64();
  c.wrong(f, "an integer", v);
}

inline bool get_bool(const Ctx& c, std::string_view f, Value v) {
  if (v.is_bool()) [[likely]] return v.as_bool();
  c.wrong(f, "true or false", v);
}

inline std::string_view get_string(const Ctx& c, std::string_view f, Value v) {
  if (v.is_string()) [[likely]] return v.as_string();
  c.wrong(f, "a string", v);
}

Command get_command(const Ctx& c, std::string_view f, Value v) {
  const std::int64_t i = get_int(c, f, v);
  const auto cmd = command_from_int(i);
  if (!cmd) c.fail(f, "unknown RoadOption value " + std::to_string(i) + " (expected -1 or 1..6)");
  return *cmd;
}

[[noreturn]] [[gnu::cold]] void bad_element(const Ctx& c, std::string_view f, const std::string& where,
                                            const char* expected, Value got) {
  c.fail(f, where + ": expected " + expected + ", got " + describe(got));
}

// A [x, y, z] list of numbers.
inline void get_vec3_into(const Ctx& c, std::string_view f, Value v, Vec3& out) {
  if (!v.is_array() || v.size() != 3) [[unlikely]] c.wrong(f, "an array of 3 numbers", v);
  for (std::size_t i = 0; i < 3; ++i) {
    const Value e = v.at(i);
    if (!e.is_number()) [[unlikely]] bad_element(c, f, "element " + std::to_string(i), "a number", e);
    out[static_cast<Eigen::Index>(i)] = e.as_double();
  }
}

// A row-major N x N nested list (§2.1).
template <int N>
void get_matrix(const Ctx& c, std::string_view f, Value v, Eigen::Matrix<double, N, N>& out) {
  static constexpr const char* kWhat = N == 4 ? "a 4x4 nested list of numbers" : "a 3x3 nested list of numbers";
  if (!v.is_array() || v.size() != N) [[unlikely]] c.wrong(f, kWhat, v);
  for (int r = 0; r < N; ++r) {
    const Value row = v.at(static_cast<std::size_t>(r));
    if (!row.is_array() || row.size() != N) [[unlikely]] {
      bad_element(c, f, "row " + std::to_string(r), N == 4 ? "4 numbers" : "3 numbers", row);
    }
    for (int k = 0; k < N; ++k) {
      const Value e = row.at(static_cast<std::size_t>(k));
      if (!e.is_number()) [[unlikely]] {
        bad_element(c, f, "row " + std::to_string(r) + " element " + std::to_string(k), "a number", e);
      }
      out(r, k) = e.as_double();
    }
  }
}

// world_cord: the 8 box corners (§2.3).
void get_corners(const Ctx& c, std::string_view f, Value v, std::vector<Vec3>& out) {
  if (!v.is_array() || v.size() != 8) [[unlikely]] c.wrong(f, "an array of 8 [x, y, z] corners", v);
  out.resize(8);
  for (std::size_t i = 0; i < 8; ++i) {
    const Value p = v.at(i);
    if (!p.is_array() || p.size() != 3) [[unlikely]] bad_element(c, f, "corner " + std::to_string(i), "[x, y, z]", p);
    for (std::size_t k = 0; k < 3; ++k) {
      const Value e = p.at(k);
      if (!e.is_number()) [[unlikely]] {
        bad_element(c, f, "corner " + std::to_string(i) + " element " + std::to_string(k), "a number", e);
      }
      out[i][static_cast<Eigen::Index>(k)] = e.as_double();
    }
  }
}

// semantic_tags: a list of ints; the ego's is nested [[14]] (§2.3, §8.4), so
// one level of nesting is flattened for every class.
void get_tags(const Ctx& c, std::string_view f, Value v, std::vector<int>& out) {
  if (!v.is_array()) [[unlikely]] c.wrong(f, "a list of integer tags", v);
  out.clear();
  out.reserve(v.size());
  auto push = [&](Value e, std::size_t i) {
    if (!e.is_integer() || e.as_int64() < std::numeric_limits<int>::min() ||
        e.as_int64() > std::numeric_limits<int>::max()) [[unlikely]] {
      bad_element(c, f, "element " + std::to_string(i), "an integer tag", e);
    }
    out.push_back(static_cast<int>(e.as_int64()));
  };
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Value e = v.at(i);
    if (e.is_array()) {
      for (std::size_t k = 0; k < e.size(); ++k) push(e.at(k), i);
    } else {
      push(e, i);
    }
  }
}

// bone: list of [[x,y,z],[x,y,z]] world segments (walkers, §2.3).
void get_bones(const Ctx& c, std::string_view f, Value v, std::vector<std::array<Vec3, 2>>& out) {
  if (!v.is_array()) [[unlikely]] c.wrong(f, "a list of [[x,y,z],[x,y,z]] segments", v);
  out.resize(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Value seg = v.at(i);
    if (!seg.is_array() || seg.size() != 2) [[unlikely]] {
      bad_element(c, f, "segment " + std::to_string(i), "[[x,y,z],[x,y,z]]", seg);
    }
    for (std::size_t k = 0; k < 2; ++k) {
      const Value p = seg.at(k);
      if (!p.is_array() || p.size() != 3) [[unlikely]] {
        bad_element(c, f, "segment " + std::to_string(i) + " point " + std::to_string(k), "[x, y, z]", p);
      }
      for (std::size_t j = 0; j < 3; ++j) {
        const Value e = p.at(j);
        if (!e.is_number()) [[unlikely]] {
          bad_element(c, f, "segment " + std::to_string(i) + " point " + std::to_string(k), "numbers", e);
        }
        out[i][k][static_cast<Eigen::Index>(j)] = e.as_double();
      }
    }
  }
}

// ------------------------------------------------------------------- boxes

void read_box(Ctx& c, Value v, BoundingBox& b) {
  if (!v.is_object()) [[unlikely]] c.wrong("", "an object", v);
  std::array<Value, kBoxKeyCount> s;
  collect(v, kBoxTable, s);
  auto name = [](BoxKey k) { return kBoxNames[k]; };
  auto str = [&](BoxKey k, std::string& out) { out.assign(get_string(c, name(k), s[k])); };
  auto num = [&](BoxKey k) { return get_double(c, name(k), s[k]); };
  auto integer = [&](BoxKey k) { return get_int(c, name(k), s[k]); };
  auto vec = [&](BoxKey k, Vec3& out) { get_vec3_into(c, name(k), s[k], out); };

  const std::string_view cls = get_string(c, "class", s[bClass]);
  if (cls == "ego_vehicle") {
    b.cls = BoxClass::kEgoVehicle;
  } else if (cls == "vehicle") {
    b.cls = BoxClass::kVehicle;
  } else if (cls == "walker") {
    b.cls = BoxClass::kWalker;
  } else if (cls == "traffic_light") {
    b.cls = BoxClass::kTrafficLight;
  } else if (cls == "traffic_sign") {
    b.cls = BoxClass::kTrafficSign;
  } else {
    c.fail("class", "unknown class \"" + std::string(cls.substr(0, 40)) +
                        "\" (expected ego_vehicle, vehicle, walker, traffic_light or traffic_sign)");
  }
  c.cls = box_class_name(b.cls);

  // Keys every class has.
  str(bId, b.id);
  str(bTypeId, b.type_id);
  vec(bLocation, b.location);
  vec(bRotation, b.rotation);
  vec(bCenter, b.center);
  vec(bExtent, b.extent);
  get_tags(c, name(bSemanticTags), s[bSemanticTags], b.semantic_tags);
  b.road_id = integer(bRoadId);
  b.lane_id = integer(bLaneId);
  b.section_id = integer(bSectionId);

  auto actor_geometry = [&]() {  // bbx_loc + world_cord (not lights)
    vec(bBbxLoc, b.bbx_loc);
    get_corners(c, name(bWorldCord), s[bWorldCord], b.world_cord);
  };
  auto world2local = [&](BoxKey k) {
    get_matrix<4>(c, name(k), s[k], b.world2local);
    b.has_world2local = true;
  };
  auto trigger_volume = [&]() {
    vec(bTvLocation, b.trigger_volume_location);
    vec(bTvRotation, b.trigger_volume_rotation);
    vec(bTvExtent, b.trigger_volume_extent);
    b.has_trigger_volume = true;
  };

  switch (b.cls) {
    case BoxClass::kEgoVehicle:
      str(bBaseType, b.base_type);
      actor_geometry();
      str(bColor, b.color);
      b.speed = num(bSpeed);
      b.brake = num(bBrake);
      world2local(bWorld2Ego);
      break;
    case BoxClass::kVehicle: {
      const std::string_view state = get_string(c, "state", s[bState]);
      if (state != "dynamic" && state != "static") {
        c.fail("state", "expected \"dynamic\" or \"static\" for a vehicle, got " + describe(s[bState]));
      }
      b.state.assign(state);
      // Static (parked) vehicles have no color/base_type (§2.3, §8.5).
      if (state == "dynamic" || s[bColor].valid()) str(bColor, b.color);
      if (state == "dynamic" || s[bBaseType].valid()) str(bBaseType, b.base_type);
      actor_geometry();
      b.num_points = integer(bNumPoints);
      b.distance = num(bDistance);
      b.speed = num(bSpeed);
      b.brake = num(bBrake);
      str(bLightState, b.light_state);
      world2local(bWorld2Vehicle);
      break;
    }
    case BoxClass::kWalker:
      actor_geometry();
      str(bGender, b.gender);
      str(bAge, b.age);
      b.num_points = integer(bNumPoints);
      b.distance = num(bDistance);
      b.speed = num(bSpeed);
      get_bones(c, name(bBone), s[bBone], b.bone);
      world2local(bWorld2Ped);
      break;
    case BoxClass::kTrafficLight: {
      // No bbx_loc, world_cord or world2X matrix for lights (§2.3).
      b.distance = num(bDistance);
      const std::int64_t st = integer(bState);  // an int enum here, unlike vehicles (§8.6)
      if (st < 0 || st > 4) c.fail("state", "traffic light state " + std::to_string(st) + " is not in 0..4");
      b.light = static_cast<TrafficLightState>(st);
      b.affects_ego = get_bool(c, name(bAffectsEgo), s[bAffectsEgo]);
      trigger_volume();
      break;
    }
    case BoxClass::kTrafficSign:
      b.distance = num(bDistance);
      b.affects_ego = get_bool(c, name(bAffectsEgo), s[bAffectsEgo]);
      // Speed limits / stop / yield have a trigger volume; warning props and
      // cones have bbx_loc + world_cord instead (§2.3).
      if (s[bTvLocation].valid() || s[bTvRotation].valid() || s[bTvExtent].valid()) trigger_volume();
      if (s[bBbxLoc].valid()) vec(bBbxLoc, b.bbx_loc);
      if (s[bWorldCord].valid()) get_corners(c, name(bWorldCord), s[bWorldCord], b.world_cord);
      world2local(bWorld2Sign);
      break;
  }
}

// ----------------------------------------------------------------- sensors

void read_sensor(const Ctx& c, Value v, Sensor& out) {
  if (!v.is_object()) [[unlikely]] c.wrong("", "an object", v);
  std::array<Value, kSensorKeyCount> s;
  collect(v, kSensorTable, s);
  auto name = [](SensorKey k) { return kSensorNames[k]; };
  get_vec3_into(c, name(sLocation), s[sLocation], out.location);
  get_vec3_into(c, name(sRotation), s[sRotation], out.rotation);
  switch (out.kind) {
    case SensorKind::kCamera: {
      get_matrix<3>(c, name(sIntrinsic), s[sIntrinsic], out.intrinsic);
      get_matrix<4>(c, name(sWorld2Cam), s[sWorld2Cam], out.world2sensor);
      get_matrix<4>(c, name(sCam2Ego), s[sCam2Ego], out.sensor2ego);
      out.fov = get_double(c, name(sFov), s[sFov]);
      auto size = [&](SensorKey k) {
        const std::int64_t px = get_int(c, name(k), s[k]);
        if (px < 0 || px > std::numeric_limits<int>::max()) c.fail(name(k), "image size " + std::to_string(px) + " out of range");
        return static_cast<int>(px);
      };
      out.image_width = size(sImageSizeX);
      out.image_height = size(sImageSizeY);
      break;
    }
    case SensorKind::kRadar:
      get_matrix<4>(c, name(sWorld2Radar), s[sWorld2Radar], out.world2sensor);
      get_matrix<4>(c, name(sRadar2Ego), s[sRadar2Ego], out.sensor2ego);
      break;
    case SensorKind::kLidar:
      get_matrix<4>(c, name(sWorld2Lidar), s[sWorld2Lidar], out.world2sensor);
      get_matrix<4>(c, name(sLidar2Ego), s[sLidar2Ego], out.sensor2ego);
      break;
  }
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

}  // namespace

// ------------------------------------------------------------------- frame

void anno_frame_from_json(Value root, std::string_view source, int index, AnnoFrame& f) {
  Ctx c;
  c.source = source;
  f.source.assign(source.data(), source.size());
  f.index = index;
  if (!root.is_object()) c.wrong("", "a JSON object at the top level", root);

  std::array<Value, kTopKeyCount> s;
  collect(root, kTopTable, s);
  auto num = [&](TopKey k) { return get_double(c, kTopNames[k], s[k]); };
  auto flag = [&](TopKey k) { return get_bool(c, kTopNames[k], s[k]); };
  auto cmd = [&](TopKey k) { return get_command(c, kTopNames[k], s[k]); };

  f.x = num(kX);
  f.y = num(kY);
  f.throttle = num(kThrottle);
  f.steer = num(kSteer);
  f.brake = num(kBrake);
  f.reverse = flag(kReverse);
  f.theta = num(kTheta);
  f.speed = num(kSpeed);
  f.x_command_far = num(kXCommandFar);
  f.y_command_far = num(kYCommandFar);
  f.command_far = cmd(kCommandFar);
  f.x_command_near = num(kXCommandNear);
  f.y_command_near = num(kYCommandNear);
  f.command_near = cmd(kCommandNear);
  f.should_brake = flag(kShouldBrake);
  f.x_target = num(kXTarget);
  f.y_target = num(kYTarget);
  f.next_command = cmd(kNextCommand);
  f.only_ap_brake = flag(kOnlyApBrake);
  get_vec3_into(c, kTopNames[kAcceleration], s[kAcceleration], f.acceleration);
  get_vec3_into(c, kTopNames[kAngularVelocity], s[kAngularVelocity], f.angular_velocity);

  {
    const Value w = s[kWeather];
    if (!w.is_object()) c.wrong("weather", "an object", w);
    std::array<Value, kWeatherNames.size()> ws;
    collect(w, kWeatherTable, ws);
    Ctx wc = c;
    wc.kind = Ctx::Kind::kWeather;
    double* const dst[] = {&f.weather.cloudiness,         &f.weather.precipitation,
                           &f.weather.precipitation_deposits, &f.weather.wind_intensity,
                           &f.weather.sun_azimuth_angle,  &f.weather.sun_altitude_angle,
                           &f.weather.fog_density,        &f.weather.fog_distance,
                           &f.weather.wetness,            &f.weather.fog_falloff};
    for (std::size_t i = 0; i < ws.size(); ++i) *dst[i] = get_double(wc, kWeatherNames[i], ws[i]);
  }

  {
    const Value boxes = s[kBoundingBoxes];
    if (!boxes.is_array()) c.wrong("bounding_boxes", "an array", boxes);
    if (boxes.size() == 0) c.fail("bounding_boxes", "empty; bounding_boxes[0] must be the ego_vehicle");
    f.boxes.clear();
    f.boxes.resize(boxes.size());
    Ctx bc = c;
    bc.kind = Ctx::Kind::kBox;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      bc.index = i;
      bc.cls = nullptr;
      read_box(bc, boxes.at(i), f.boxes[i]);
      const bool ego = f.boxes[i].cls == BoxClass::kEgoVehicle;
      if (i == 0 && !ego) {
        bc.fail("class", std::string("bounding_boxes[0] must be the ego_vehicle, got class ") +
                             box_class_name(f.boxes[i].cls));
      }
      if (i != 0 && ego) bc.fail("class", "a second ego_vehicle (only bounding_boxes[0] may be the ego)");
    }
  }

  {
    const Value sensors = s[kSensors];
    if (!sensors.is_object()) c.wrong("sensors", "an object", sensors);
    f.sensors.clear();
    f.sensors.reserve(sensors.size());
    Ctx sc = c;
    sc.kind = Ctx::Kind::kSensor;
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      const std::string_view nm = sensors.key_at(i);
      SensorKind kind;
      if (starts_with(nm, "CAM_") || nm == "TOP_DOWN") {
        kind = SensorKind::kCamera;
      } else if (starts_with(nm, "RADAR_")) {
        kind = SensorKind::kRadar;
      } else if (starts_with(nm, "LIDAR_")) {
        kind = SensorKind::kLidar;
      } else {
        continue;  // unknown extra entry: ignored
      }
      sc.name = nm;
      Sensor& out = f.sensors.emplace_back();
      out.name.assign(nm);
      out.kind = kind;
      read_sensor(sc, sensors.value_at(i), out);
    }
  }
}

AnnoFrame anno_frame_from_json(Value root, std::string_view source, int index) {
  AnnoFrame f;
  anno_frame_from_json(root, source, index, f);
  return f;
}

AnnoFrame parse_anno_frame(std::string json_text, std::string_view source, int index) {
  const json::Document doc = json::Document::parse(std::move(json_text), source);
  return anno_frame_from_json(doc.root(), source, index);
}

int anno_index_from_filename(std::string_view name) {
  if (name.size() > 3 && name.substr(name.size() - 3) == ".gz") name.remove_suffix(3);
  if (name.size() <= 5 || name.substr(name.size() - 5) != ".json") return -1;
  name.remove_suffix(5);
  if (name.empty() || name.size() > 9) return -1;
  int v = 0;
  for (const char ch : name) {
    if (ch < '0' || ch > '9') return -1;
    v = v * 10 + (ch - '0');
  }
  return v;
}

AnnoFrame read_anno_frame(const std::filesystem::path& p) {
  AnnoReader reader;
  return reader.read(p);
}

// text_ holds the JSON; parse it into doc_, convert, and take the buffer back
// (also on errors) so that its capacity serves the next frame.
void AnnoReader::convert_text(std::string_view source, int index, AnnoFrame& out) {
  try {
    doc_.reparse(std::move(text_), source);
    anno_frame_from_json(doc_.root(), source, index, out);
  } catch (...) {
    text_ = doc_.release_text();
    throw;
  }
  text_ = doc_.release_text();
}

void AnnoReader::read_into(const std::filesystem::path& p, AnnoFrame& out) {
  const std::string& source = p.native();
  read_file_into(p, file_);
  if (is_gzip(file_)) {
    gunzip_into(file_, source, text_, kMaxAnnoJsonBytes);
  } else {
    text_.swap(file_);
  }
  const std::size_t slash = source.rfind('/');
  const std::string_view filename =
      slash == std::string::npos ? std::string_view(source) : std::string_view(source).substr(slash + 1);
  convert_text(source, anno_index_from_filename(filename), out);
}

AnnoFrame AnnoReader::read(const std::filesystem::path& p) {
  AnnoFrame f;
  read_into(p, f);
  return f;
}

void AnnoReader::decode_into(std::string_view bytes, std::string_view source, int index, AnnoFrame& out) {
  if (is_gzip(bytes)) {
    gunzip_into(bytes, source, text_, kMaxAnnoJsonBytes);
  } else {
    text_.assign(bytes.data(), bytes.size());
  }
  convert_text(source, index, out);
}

AnnoFrame AnnoReader::decode(std::string_view bytes, std::string_view source, int index) {
  AnnoFrame f;
  decode_into(bytes, source, index, f);
  return f;
}

// ----------------------------------------------------------------- summary

namespace {
nlohmann::ordered_json vec_json(const Vec3& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); }
nlohmann::ordered_json command_json(double x, double y, Command c) {
  return {{"x", x}, {"y", y}, {"command", static_cast<int>(c)}, {"name", command_name(c)}};
}
const char* sensor_kind_name(SensorKind k) {
  switch (k) {
    case SensorKind::kCamera: return "camera";
    case SensorKind::kRadar: return "radar";
    case SensorKind::kLidar: return "lidar";
  }
  return "?";
}
}  // namespace

nlohmann::ordered_json json_summary(const AnnoFrame& f) {
  using J = nlohmann::ordered_json;
  J j;
  j["kind"] = "anno_frame";
  j["source"] = f.source;
  j["index"] = f.index;
  if (!f.boxes.empty()) {
    const BoundingBox& e = f.ego();
    // CARLA yaw = degrees(theta) - 90 (§2.1 "Heading").
    j["ego"] = {{"x", f.x},
                {"y", f.y},
                {"theta", f.theta},
                {"theta_deg", f.theta * 180.0 / std::numbers::pi},
                {"speed", f.speed},
                {"id", e.id},
                {"type_id", e.type_id},
                {"location", vec_json(e.location)},
                {"rotation_pitch_roll_yaw", vec_json(e.rotation)},
                {"extent", vec_json(e.extent)},
                {"road_id", e.road_id},
                {"lane_id", e.lane_id},
                {"section_id", e.section_id}};
  }
  j["control"] = {{"throttle", f.throttle}, {"steer", f.steer}, {"brake", f.brake}, {"reverse", f.reverse}};
  j["commands"] = {{"far", command_json(f.x_command_far, f.y_command_far, f.command_far)},
                   {"near", command_json(f.x_command_near, f.y_command_near, f.command_near)},
                   {"target", {{"x", f.x_target}, {"y", f.y_target}}},
                   {"next_command", {{"command", static_cast<int>(f.next_command)}, {"name", command_name(f.next_command)}}}};
  j["should_brake"] = f.should_brake;
  j["only_ap_brake"] = f.only_ap_brake;
  j["imu"] = {{"acceleration", vec_json(f.acceleration)}, {"angular_velocity", vec_json(f.angular_velocity)}};
  const Weather& w = f.weather;
  j["weather"] = {{"cloudiness", w.cloudiness},
                  {"precipitation", w.precipitation},
                  {"precipitation_deposits", w.precipitation_deposits},
                  {"wind_intensity", w.wind_intensity},
                  {"sun_azimuth_angle", w.sun_azimuth_angle},
                  {"sun_altitude_angle", w.sun_altitude_angle},
                  {"fog_density", w.fog_density},
                  {"fog_distance", w.fog_distance},
                  {"wetness", w.wetness},
                  {"fog_falloff", w.fog_falloff}};

  int counts[5] = {0, 0, 0, 0, 0};
  int dynamic = 0, parked = 0, nan_brake = 0;
  J emergency = J::array();
  J lights = J::array();
  J signs = J::array();
  for (const BoundingBox& b : f.boxes) {
    ++counts[static_cast<int>(b.cls)];
    if (b.cls == BoxClass::kVehicle) {
      (b.is_static_vehicle() ? parked : dynamic) += 1;
      if (std::isnan(b.brake)) ++nan_brake;
      if (is_emergency_vehicle(b.type_id)) {
        const std::uint32_t m = b.light_mask();
        emergency.push_back({{"id", b.id},
                             {"type_id", b.type_id},
                             {"distance", b.distance},
                             {"speed", b.speed},
                             {"light_state", b.light_state},
                             {"sirens", (m & (light_bits::kSpecial1 | light_bits::kSpecial2)) != 0}});
      }
    } else if (b.cls == BoxClass::kTrafficLight) {
      lights.push_back({{"id", b.id},
                        {"state", b.light ? traffic_light_state_name(*b.light) : "Unknown"},
                        {"affects_ego", b.affects_ego},
                        {"distance", b.distance}});
    } else if (b.cls == BoxClass::kTrafficSign) {
      signs.push_back({{"id", b.id}, {"type_id", b.type_id}, {"affects_ego", b.affects_ego}, {"distance", b.distance}});
    }
  }
  J by_class = J::object();
  for (int k = 0; k < 5; ++k) by_class[box_class_name(static_cast<BoxClass>(k))] = counts[k];
  j["boxes"] = {{"total", f.boxes.size()},
                {"by_class", by_class},
                {"dynamic_vehicles", dynamic},
                {"static_vehicles", parked},
                {"vehicles_with_nan_brake", nan_brake}};
  j["emergency_vehicles"] = emergency;
  j["traffic_lights"] = lights;
  j["traffic_signs"] = signs;
  J sensors = J::array();
  for (const Sensor& s : f.sensors) {
    J o = {{"name", s.name}, {"kind", sensor_kind_name(s.kind)}};
    if (s.kind == SensorKind::kCamera) {
      o["fov"] = s.fov;
      o["image_size"] = J::array({s.image_width, s.image_height});
    }
    o["location"] = vec_json(s.location);
    sensors.push_back(std::move(o));
  }
  j["sensors"] = sensors;
  return j;
}

}  // namespace dmoe::dataset
