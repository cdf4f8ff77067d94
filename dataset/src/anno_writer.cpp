#include "dmoe/dataset/anno_writer.h"

#include <charconv>
#include <cstdio>
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/core/py_json.h"

namespace dmoe::dataset {
namespace {

class Out {
 public:
  explicit Out(std::string& s) : s_(s) {}
  void raw(std::string_view v) { s_.append(v); }
  void ch(char c) { s_.push_back(c); }
  void num(double v) { append_py_float(s_, v); }  // as json.dumps: repr(), NaN, Infinity
  void integer(std::int64_t v) {
    char buf[24];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    s_.append(buf, static_cast<std::size_t>(r.ptr - buf));
  }
  void boolean(bool b) { raw(b ? "true" : "false"); }
  void str(std::string_view v) {
    ch('"');
    for (char c : v) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        ch('\\');
        ch(c);
      } else if (u < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", u);
        raw(buf);
      } else {
        ch(c);
      }
    }
    ch('"');
  }
  // "key": (with a leading comma unless first)
  void key(std::string_view k) {
    if (!first_) ch(',');
    first_ = false;
    str(k);
    ch(':');
  }
  void begin_obj() {
    ch('{');
    first_ = true;
  }
  void end_obj() {
    ch('}');
    first_ = false;
  }
  void vec3(const Vec3& v) {
    ch('[');
    num(v.x());
    ch(',');
    num(v.y());
    ch(',');
    num(v.z());
    ch(']');
  }
  void mat(const Mat4& m) {
    ch('[');
    for (int r = 0; r < 4; ++r) {
      if (r) ch(',');
      ch('[');
      for (int c = 0; c < 4; ++c) {
        if (c) ch(',');
        num(m(r, c));
      }
      ch(']');
    }
    ch(']');
  }
  void mat3(const Mat3& m) {
    ch('[');
    for (int r = 0; r < 3; ++r) {
      if (r) ch(',');
      ch('[');
      for (int c = 0; c < 3; ++c) {
        if (c) ch(',');
        num(m(r, c));
      }
      ch(']');
    }
    ch(']');
  }
  void corners(const std::vector<Vec3>& v) {
    ch('[');
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) ch(',');
      vec3(v[i]);
    }
    ch(']');
  }
  void tags(const std::vector<int>& t, bool nested) {
    if (nested) ch('[');
    ch('[');
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (i) ch(',');
      integer(t[i]);
    }
    ch(']');
    if (nested) ch(']');
  }
  bool& first() { return first_; }

 private:
  std::string& s_;
  bool first_ = true;
};

void ids(Out& o, const BoundingBox& b) {
  o.key("road_id");
  o.integer(b.road_id);
  o.key("lane_id");
  o.integer(b.lane_id);
  o.key("section_id");
  o.integer(b.section_id);
}

void trigger(Out& o, const BoundingBox& b) {
  o.key("trigger_volume_location");
  o.vec3(b.trigger_volume_location);
  o.key("trigger_volume_rotation");
  o.vec3(b.trigger_volume_rotation);
  o.key("trigger_volume_extent");
  o.vec3(b.trigger_volume_extent);
}

// Key orders of bench2drive-format.md §2.3 (and the real frame of §2.5).
void box(Out& o, const BoundingBox& b, bool is_first) {
  o.begin_obj();
  switch (b.cls) {
    case BoxClass::kEgoVehicle:
      if (!is_first) throw Error(ExitCode::kSoftware, "", "bounding_boxes", "ego_vehicle must be the first box");
      o.key("class"), o.str("ego_vehicle");
      o.key("id"), o.str(b.id);
      o.key("type_id"), o.str(b.type_id);
      o.key("base_type"), o.str(b.base_type);
      o.key("location"), o.vec3(b.location);
      o.key("rotation"), o.vec3(b.rotation);
      o.key("bbx_loc"), o.vec3(b.bbx_loc);
      o.key("center"), o.vec3(b.center);
      o.key("extent"), o.vec3(b.extent);
      o.key("world_cord"), o.corners(b.world_cord);
      o.key("semantic_tags"), o.tags(b.semantic_tags, true);
      o.key("color"), o.str(b.color);
      o.key("speed"), o.num(b.speed);
      o.key("brake"), o.num(b.brake);
      ids(o, b);
      o.key("world2ego"), o.mat(b.world2local);
      break;
    case BoxClass::kVehicle: {
      const bool stat = b.is_static_vehicle();
      o.key("class"), o.str("vehicle");
      o.key("state"), o.str(stat ? "static" : "dynamic");
      o.key("id"), o.str(b.id);
      o.key("location"), o.vec3(b.location);
      o.key("rotation"), o.vec3(b.rotation);
      o.key("bbx_loc"), o.vec3(b.bbx_loc);
      o.key("center"), o.vec3(b.center);
      o.key("extent"), o.vec3(b.extent);
      o.key("world_cord"), o.corners(b.world_cord);
      o.key("semantic_tags"), o.tags(b.semantic_tags, false);
      o.key("type_id"), o.str(b.type_id);
      if (!stat) {
        o.key("color"), o.str(b.color);
        o.key("base_type"), o.str(b.base_type);
      }
      o.key("num_points"), o.integer(b.num_points);
      o.key("distance"), o.num(b.distance);
      o.key("speed"), o.num(b.speed);
      o.key("brake"), o.num(b.brake);
      o.key("light_state"), o.str(b.light_state);
      ids(o, b);
      o.key("world2vehicle"), o.mat(b.world2local);
      break;
    }
    case BoxClass::kWalker:
      o.key("class"), o.str("walker");
      o.key("id"), o.str(b.id);
      o.key("location"), o.vec3(b.location);
      o.key("rotation"), o.vec3(b.rotation);
      o.key("bbx_loc"), o.vec3(b.bbx_loc);
      o.key("center"), o.vec3(b.center);
      o.key("extent"), o.vec3(b.extent);
      o.key("world_cord"), o.corners(b.world_cord);
      o.key("semantic_tags"), o.tags(b.semantic_tags, false);
      o.key("type_id"), o.str(b.type_id);
      o.key("gender"), o.str(b.gender);
      o.key("age"), o.str(b.age);
      o.key("num_points"), o.integer(b.num_points);
      o.key("distance"), o.num(b.distance);
      o.key("speed"), o.num(b.speed);
      o.key("bone");
      o.ch('[');
      for (std::size_t i = 0; i < b.bone.size(); ++i) {
        if (i) o.ch(',');
        o.ch('[');
        o.vec3(b.bone[i][0]);
        o.ch(',');
        o.vec3(b.bone[i][1]);
        o.ch(']');
      }
      o.ch(']');
      ids(o, b);
      o.key("world2ped"), o.mat(b.world2local);
      break;
    case BoxClass::kTrafficLight:
      o.key("class"), o.str("traffic_light");
      o.key("id"), o.str(b.id);
      o.key("location"), o.vec3(b.location);
      o.key("rotation"), o.vec3(b.rotation);
      o.key("center"), o.vec3(b.center);
      o.key("extent"), o.vec3(b.extent);
      o.key("semantic_tags"), o.tags(b.semantic_tags, false);
      o.key("type_id"), o.str(b.type_id);
      o.key("distance"), o.num(b.distance);
      o.key("state"), o.integer(static_cast<int>(b.light.value_or(TrafficLightState::kUnknown)));
      o.key("affects_ego"), o.boolean(b.affects_ego);
      trigger(o, b);
      ids(o, b);
      break;
    case BoxClass::kTrafficSign:
      o.key("class"), o.str("traffic_sign");
      o.key("id"), o.str(b.id);
      o.key("location"), o.vec3(b.location);
      o.key("rotation"), o.vec3(b.rotation);
      if (b.has_trigger_volume) {
        o.key("center"), o.vec3(b.center);
        o.key("extent"), o.vec3(b.extent);
        o.key("semantic_tags"), o.tags(b.semantic_tags, false);
        o.key("type_id"), o.str(b.type_id);
        o.key("distance"), o.num(b.distance);
        o.key("affects_ego"), o.boolean(b.affects_ego);
        trigger(o, b);
      } else {
        o.key("bbx_loc"), o.vec3(b.bbx_loc);
        o.key("center"), o.vec3(b.center);
        o.key("extent"), o.vec3(b.extent);
        o.key("world_cord"), o.corners(b.world_cord);
        o.key("semantic_tags"), o.tags(b.semantic_tags, false);
        o.key("type_id"), o.str(b.type_id);
        o.key("distance"), o.num(b.distance);
        o.key("affects_ego"), o.boolean(b.affects_ego);
      }
      ids(o, b);
      o.key("world2sign"), o.mat(b.world2local);
      break;
  }
  o.end_obj();
}

void sensor(Out& o, const Sensor& s) {
  o.key(s.name);
  o.begin_obj();
  o.key("location"), o.vec3(s.location);
  o.key("rotation"), o.vec3(s.rotation);
  switch (s.kind) {
    case SensorKind::kCamera:
      o.key("intrinsic"), o.mat3(s.intrinsic);
      o.key("world2cam"), o.mat(s.world2sensor);
      o.key("cam2ego"), o.mat(s.sensor2ego);
      o.key("fov"), o.num(s.fov);
      o.key("image_size_x"), o.integer(s.image_width);
      o.key("image_size_y"), o.integer(s.image_height);
      break;
    case SensorKind::kRadar:
      o.key("world2radar"), o.mat(s.world2sensor);
      o.key("radar2ego"), o.mat(s.sensor2ego);
      break;
    case SensorKind::kLidar:
      o.key("world2lidar"), o.mat(s.world2sensor);
      o.key("lidar2ego"), o.mat(s.sensor2ego);
      break;
  }
  o.end_obj();
}

}  // namespace

std::string light_state_string(std::uint32_t mask) {
  static const char* kNames[] = {"Position", "LowBeam", "HighBeam", "Brake",    "RightBlinker", "LeftBlinker",
                                 "Reverse",  "Fog",     "Interior", "Special1", "Special2"};
  if (mask == 0) return "NONE";
  for (int i = 0; i < 11; ++i)
    if (mask == (1u << i)) return kNames[i];
  return std::to_string(mask);
}

std::string write_anno_json(const AnnoFrame& f) {
  if (f.boxes.empty() || f.boxes.front().cls != BoxClass::kEgoVehicle)
    throw Error(ExitCode::kSoftware, f.source, "bounding_boxes", "the first box must be the ego_vehicle");
  std::string s;
  s.reserve(8192 + 1500 * f.boxes.size());
  Out o(s);
  o.begin_obj();
  o.key("x"), o.num(f.x);
  o.key("y"), o.num(f.y);
  o.key("throttle"), o.num(f.throttle);
  o.key("steer"), o.num(f.steer);
  o.key("brake"), o.num(f.brake);
  o.key("reverse"), o.boolean(f.reverse);
  o.key("theta"), o.num(f.theta);
  o.key("speed"), o.num(f.speed);
  o.key("x_command_far"), o.num(f.x_command_far);
  o.key("y_command_far"), o.num(f.y_command_far);
  o.key("command_far"), o.integer(static_cast<int>(f.command_far));
  o.key("x_command_near"), o.num(f.x_command_near);
  o.key("y_command_near"), o.num(f.y_command_near);
  o.key("command_near"), o.integer(static_cast<int>(f.command_near));
  o.key("should_brake"), o.boolean(f.should_brake);
  o.key("x_target"), o.num(f.x_target);
  o.key("y_target"), o.num(f.y_target);
  o.key("next_command"), o.integer(static_cast<int>(f.next_command));
  o.key("weather");
  {
    const Weather& w = f.weather;
    o.begin_obj();
    o.key("cloudiness"), o.num(w.cloudiness);
    o.key("precipitation"), o.num(w.precipitation);
    o.key("precipitation_deposits"), o.num(w.precipitation_deposits);
    o.key("wind_intensity"), o.num(w.wind_intensity);
    o.key("sun_azimuth_angle"), o.num(w.sun_azimuth_angle);
    o.key("sun_altitude_angle"), o.num(w.sun_altitude_angle);
    o.key("fog_density"), o.num(w.fog_density);
    o.key("fog_distance"), o.num(w.fog_distance);
    o.key("wetness"), o.num(w.wetness);
    o.key("fog_falloff"), o.num(w.fog_falloff);
    o.end_obj();
  }
  o.key("acceleration"), o.vec3(f.acceleration);
  o.key("angular_velocity"), o.vec3(f.angular_velocity);
  o.key("bounding_boxes");
  o.ch('[');
  for (std::size_t i = 0; i < f.boxes.size(); ++i) {
    if (i) o.ch(',');
    box(o, f.boxes[i], i == 0);
  }
  o.ch(']');
  o.first() = false;
  o.key("sensors");
  o.begin_obj();
  for (const Sensor& sn : f.sensors) sensor(o, sn);
  o.end_obj();
  o.key("only_ap_brake"), o.boolean(f.only_ap_brake);
  o.end_obj();
  return s;
}

}  // namespace dmoe::dataset
