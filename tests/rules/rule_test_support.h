// Hand-built anno frames and HD maps for the camera-rule tests (CARLA world
// frame: left-handed, +y is to the right of +x; yaw in degrees).
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/dataset/hd_map.h"
#include "dmoe/rules/map_context.h"

namespace dmoe::rules::testing {

using dataset::AnnoFrame;
using dataset::BoundingBox;
using dataset::BoxClass;
using dataset::Command;
using dataset::Vec3;

class FrameBuilder {
 public:
  FrameBuilder(double x, double y, double yaw_deg, double speed = 8.0, int index = 0) {
    f_.index = index;
    f_.source = "test";
    f_.speed = speed;
    f_.theta = (yaw_deg + 90.0) * M_PI / 180.0;
    BoundingBox ego;
    ego.cls = BoxClass::kEgoVehicle;
    ego.id = "1";
    ego.type_id = "vehicle.lincoln.mkz_2020";
    ego.location = Vec3(x, y, 0.0);
    ego.rotation = Vec3(0.0, 0.0, yaw_deg);
    ego.center = Vec3(x, y, 0.75);
    ego.extent = Vec3(2.45, 0.92, 0.75);
    ego.speed = speed;
    ego.road_id = 0;
    ego.lane_id = 0;
    f_.boxes.push_back(ego);
    const dataset::Mat4 ego_to_world = dataset::carla_transform(ego.location, ego.rotation);
    for (const auto& m : dataset::bench2drive_cameras())
      f_.sensors.push_back(dataset::make_camera_sensor(m, ego_to_world));
    // Route nodes straight ahead in the ego lane by default.
    const double r = yaw_deg * M_PI / 180.0;
    f_.x_command_near = x + 4.0 * std::cos(r);
    f_.y_command_near = y + 4.0 * std::sin(r);
    f_.x_command_far = x + 30.0 * std::cos(r);
    f_.y_command_far = y + 30.0 * std::sin(r);
    f_.command_near = f_.command_far = Command::kLaneFollow;
  }

  FrameBuilder& command(Command near) {
    f_.command_near = near;
    return *this;
  }
  FrameBuilder& command_far(Command far) {
    f_.command_far = far;
    return *this;
  }
  FrameBuilder& route_node(double x, double y) {
    f_.x_command_near = x;
    f_.y_command_near = y;
    return *this;
  }
  FrameBuilder& lane_ids(std::int64_t road, std::int64_t lane) {
    f_.boxes[0].road_id = road;
    f_.boxes[0].lane_id = lane;
    return *this;
  }
  FrameBuilder& vehicle(const std::string& id, double x, double y, double yaw_deg, double speed,
                        const std::string& type = "vehicle.tesla.model3", const std::string& base = "car",
                        bool is_static = false) {
    BoundingBox b;
    b.cls = BoxClass::kVehicle;
    b.id = id;
    b.type_id = type;
    b.base_type = base;
    b.state = is_static ? "static" : "dynamic";
    b.location = Vec3(x, y, 0.0);
    b.rotation = Vec3(0.0, 0.0, yaw_deg);
    b.center = Vec3(x, y, 0.8);
    b.extent = base == "bicycle" ? Vec3(0.8, 0.3, 0.8) : Vec3(2.3, 0.9, 0.8);
    b.speed = speed;
    f_.boxes.push_back(b);
    return *this;
  }
  FrameBuilder& prop(const std::string& id, double x, double y,
                     const std::string& type = "static.prop.constructioncone") {
    BoundingBox b;
    b.cls = BoxClass::kTrafficSign;
    b.id = id;
    b.type_id = type;
    b.location = b.center = Vec3(x, y, 0.3);
    b.extent = Vec3(0.2, 0.2, 0.3);
    f_.boxes.push_back(b);
    return *this;
  }
  FrameBuilder& walker(const std::string& id, double x, double y) {
    BoundingBox b;
    b.cls = BoxClass::kWalker;
    b.id = id;
    b.type_id = "walker.pedestrian.0001";
    b.location = b.center = Vec3(x, y, 0.9);
    b.extent = Vec3(0.3, 0.3, 0.9);
    f_.boxes.push_back(b);
    return *this;
  }
  FrameBuilder& light(const std::string& id, double x, double y, dataset::TrafficLightState s, bool affects) {
    BoundingBox b;
    b.cls = BoxClass::kTrafficLight;
    b.id = id;
    b.type_id = "traffic.traffic_light";
    b.location = b.center = Vec3(x, y, 5.0);
    b.light = s;
    b.affects_ego = affects;
    f_.boxes.push_back(b);
    return *this;
  }
  FrameBuilder& no_sensors() {
    f_.sensors.clear();
    return *this;
  }
  AnnoFrame build() const { return f_; }
  operator AnnoFrame() const { return f_; }

 private:
  AnnoFrame f_;
};

// --- maps ---
struct Pt {
  double x, y;
  bool junction = false;
};

inline std::vector<Pt> line(double x0, double y0, double x1, double y1, bool junction = false,
                            double step = 0.5) {
  const int n = std::max(1, static_cast<int>(std::round(std::hypot(x1 - x0, y1 - y0) / step)));
  std::vector<Pt> v;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    v.push_back({x0 + t * (x1 - x0), y0 + t * (y1 - y0), junction});
  }
  return v;
}

// Quarter arc (for turns), counter-clockwise in (x, y) when a1 > a0.
inline std::vector<Pt> arc(double cx, double cy, double r, double a0, double a1, bool junction = true) {
  const int n = std::max(2, static_cast<int>(std::fabs(a1 - a0) * r / 0.5));
  std::vector<Pt> v;
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    v.push_back({cx + r * std::cos(a), cy + r * std::sin(a), junction});
  }
  return v;
}

class MapBuilder {
 public:
  MapBuilder& lane(int road, int lane, const std::vector<Pt>& pts, std::vector<dataset::LaneKey> next = {}) {
    dataset::Road* rd = nullptr;
    for (auto& r : map_.roads)
      if (r.id == road) rd = &r;
    if (!rd) {
      map_.roads.push_back({});
      rd = &map_.roads.back();
      rd->id = road;
    }
    dataset::Lane l;
    l.id = lane;
    dataset::LaneSegment s;
    s.type = dataset::LaneMarkingType::kCenter;
    s.type_name = "Center";
    s.color = dataset::LaneMarkingColor::kWhite;
    s.color_name = "White";
    for (std::size_t i = 0; i < pts.size(); ++i) {
      dataset::MapPoint p;
      p.x = pts[i].x;
      p.y = pts[i].y;
      const std::size_t j = i + 1 < pts.size() ? i + 1 : i;
      const std::size_t k = i + 1 < pts.size() ? i : (i > 0 ? i - 1 : i);
      p.yaw = std::atan2(pts[j].y - pts[k].y, pts[j].x - pts[k].x) * 180.0 / M_PI;
      s.points.push_back(p);
      s.is_junction.push_back(pts[i].junction ? 1 : 0);
    }
    s.topology = std::move(next);
    s.topology_type =
        pts.front().junction ? dataset::TopologyType::kJunction : dataset::TopologyType::kNormal;
    l.segments.push_back(std::move(s));
    rd->lanes.push_back(std::move(l));
    return *this;
  }
  std::unique_ptr<MapContext> build() {
    map_.source = "test_map";
    return std::make_unique<MapContext>(map_);
  }

 private:
  dataset::HdMap map_;
};

// A straight two-way road along +x: lane -1 (ego direction, centre y = 0) and
// lane 1 (opposing, centre y = -3.5, i.e. on the ego's left), x in [0, 200].
inline std::unique_ptr<MapContext> two_way_road() {
  return MapBuilder().lane(1, -1, line(0, 0, 200, 0)).lane(1, 1, line(200, -3.5, 0, -3.5)).build();
}

// A one-way road with two lanes along +x: lane -1 at y = 0 and lane -2 at
// y = 3.5 (right), x in [0, 200].
inline std::unique_ptr<MapContext> two_lane_road() {
  return MapBuilder().lane(1, -1, line(0, 0, 200, 0)).lane(1, -2, line(0, 3.5, 200, 3.5)).build();
}

// A road along +x into a junction at x = 100: straight on (road 10, x 100..120)
// and a left turn (road 11: arc to -y, since +y is right); a two-way approach.
inline std::unique_ptr<MapContext> junction_map() {
  return MapBuilder()
      .lane(1, -1, line(0, 0, 100, 0), {{10, -1}, {11, -1}})
      .lane(1, 1, line(100, -3.5, 0, -3.5))
      .lane(10, -1, line(100, 0, 120, 0, true), {{12, -1}})
      .lane(11, -1, arc(100, -10, 10, M_PI / 2, 0.0, true), {{13, -1}})
      .lane(12, -1, line(120, 0, 200, 0))
      .lane(13, -1, line(110, -10, 110, -100))
      .build();
}

// A highway lane along +x with an on-ramp from the right joining at a
// junction: main 20 (x 0..100) -> 21 (junction, x 100..130) -> 22 (x 130..300);
// ramp 30 (from (40, 15) to (100, 6)) -> 31 (junction, (100, 6) -> (130, 0)) -> 22.
inline std::unique_ptr<MapContext> on_ramp_map() {
  return MapBuilder()
      .lane(20, -1, line(0, 0, 100, 0), {{21, -1}})
      .lane(21, -1, line(100, 0, 130, 0, true), {{22, -1}})
      .lane(22, -1, line(130, 0, 300, 0))
      .lane(30, -1, line(40, 15, 100, 6), {{31, -1}})
      .lane(31, -1, line(100, 6, 130, 0, true), {{22, -1}})
      .build();
}

}  // namespace dmoe::rules::testing
