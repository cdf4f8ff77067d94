#include "dmoe/synth/anno_builder.h"

#include <algorithm>
#include <cmath>

#include "dmoe/dataset/anno_writer.h"
#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "synth_math.h"

namespace dmoe::synth {

using dataset::BoundingBox;
using dataset::BoxClass;
using dataset::Sensor;
using dataset::SensorKind;

namespace {

constexpr double kSaveDistance = 100.0;  // DIS_CAR_SAVE = DIS_WALKER_SAVE = DIS_SIGN_SAVE = DIS_LIGHT_SAVE (§2.3)
constexpr double kGnssBack = 1.4;        // GNSS mount x = -1.4 (§3)

Vec3 rotation_from_matrix(const Mat3& r) {
  const double pitch = std::asin(std::clamp(r(2, 0), -1.0, 1.0)) * kDegPerRad;
  const double roll = std::atan2(-r(2, 1), r(2, 2)) * kDegPerRad;
  const double yaw = std::atan2(r(1, 0), r(0, 0)) * kDegPerRad;
  return {pitch, roll, yaw};
}

Sensor mounted_sensor(const std::string& name, SensorKind kind, const Mat4& ego_to_world, const Vec3& mount,
                      const Vec3& mount_rotation_pry) {
  Sensor s;
  s.name = name;
  s.kind = kind;
  s.sensor2ego = dataset::carla_transform(mount, mount_rotation_pry);
  const Mat4 to_world = ego_to_world * s.sensor2ego;
  s.world2sensor = dataset::rigid_inverse(to_world);
  s.location = to_world.topRightCorner<3, 1>();
  s.rotation = rotation_from_matrix(to_world.topLeftCorner<3, 3>());
  return s;
}

void fill_geometry(BoundingBox& b, const Mat4& to_world, const Vec3& bbx_loc, const Vec3& extent, bool corners) {
  b.location = to_world.topRightCorner<3, 1>();
  b.bbx_loc = bbx_loc;
  b.extent = extent;
  b.center = dataset::transform_point(to_world, bbx_loc);
  if (corners) {
    // utils.calculate_cube_vertices order (§2.3).
    static const int kSigns[8][3] = {{1, 1, 1},   {1, 1, -1},  {1, -1, 1},  {1, -1, -1},
                                     {-1, 1, 1},  {-1, 1, -1}, {-1, -1, 1}, {-1, -1, -1}};
    b.world_cord.clear();
    for (const auto& sg : kSigns) {
      const Vec3 local = bbx_loc + Vec3(sg[0] * extent.x(), sg[1] * extent.y(), sg[2] * extent.z());
      b.world_cord.push_back(dataset::transform_point(to_world, local));
    }
  }
  b.has_world2local = true;
  b.world2local = dataset::rigid_inverse(to_world);
}

void lane_ids(BoundingBox& b, const Town& town, const Vec2& p) {
  const auto hit = town.nearest_lane(p, 60.0);
  if (hit) {
    b.road_id = hit->key.road;
    b.lane_id = hit->key.lane;
  }
  b.section_id = 0;
}

std::int64_t estimate_lidar_points(const Actor& a, double distance) {
  // 600k points/s at 10 Hz over 360 x 40 deg: about 4.2 points per square degree.
  if (distance > 85.0) return 0;
  const double d = std::max(distance, 2.0);
  const double face = std::max(a.extent.x(), a.extent.y()) * a.extent.z() * 4.0;  // m^2 seen side-on
  const double sq_deg = face / (d * d) * kDegPerRad * kDegPerRad;
  return static_cast<std::int64_t>(std::min(20000.0, std::floor(4.2 * sq_deg * 0.5)));
}

double deg360(double a) {
  a = std::fmod(a, 360.0);
  return a < 0 ? a + 360.0 : a;
}

// A simple walking skeleton in world coordinates: 14 segments [[x,y,z],[x,y,z]].
std::vector<std::array<Vec3, 2>> walker_bones(const Actor& a, const Mat4& to_world, double t) {
  const double h = 2.0 * a.extent.z();
  const double swing = a.speed > 0.05 ? 0.25 * std::sin(t * 2.0 * kPi * 0.9 * std::max(a.speed, 0.5)) : 0.0;
  const double base = -a.extent.z();  // feet at the ground (origin is the box centre)
  auto P = [&](double x, double y, double z) { return dataset::transform_point(to_world, Vec3(x, y, base + z * h)); };
  const Vec3 pelvis = P(0, 0, 0.53), spine = P(0, 0, 0.70), neck = P(0, 0, 0.84), head = P(0, 0, 0.97);
  const Vec3 ls = P(0, -0.11, 0.82), rs = P(0, 0.11, 0.82);
  const Vec3 le = P(-swing * 0.5, -0.13, 0.66), re = P(swing * 0.5, 0.13, 0.66);
  const Vec3 lh = P(-swing, -0.13, 0.52), rh = P(swing, 0.13, 0.52);
  const Vec3 lhip = P(0, -0.06, 0.52), rhip = P(0, 0.06, 0.52);
  const Vec3 lk = P(swing * 0.6, -0.07, 0.28), rk = P(-swing * 0.6, 0.07, 0.28);
  const Vec3 lf = P(swing, -0.07, 0.0), rf = P(-swing, 0.07, 0.0);
  return {{pelvis, spine}, {spine, neck}, {neck, head}, {neck, ls}, {ls, le}, {le, lh}, {neck, rs},
          {rs, re},        {re, rh},      {pelvis, lhip}, {lhip, lk}, {lk, lf}, {pelvis, rhip}, {rhip, rk},
          {rk, rf}};
}

}  // namespace

double compass_from_yaw(double yaw_rad) {
  double t = std::fmod(yaw_rad + kPi / 2.0, 2.0 * kPi);
  if (t < 0) t += 2.0 * kPi;
  if (t >= 2.0 * kPi) t = 0.0;
  return t;
}

Vec2 gnss_position(const Actor& a) { return a.pos - kGnssBack * heading_vec(a.yaw); }

AnnoBuilder::AnnoBuilder(int width, int height, const dataset::Weather& weather, int light_id_base, int sign_id_base)
    : width_(width), height_(height), weather_(weather), light_base_(light_id_base), sign_base_(sign_id_base) {}

Mat4 AnnoBuilder::actor_to_world(const Actor& a) {
  return dataset::carla_transform(Vec3(a.pos.x(), a.pos.y(), a.z), Vec3(0.0, 0.0, wrap_deg(a.yaw * kDegPerRad)));
}

std::vector<Sensor> AnnoBuilder::sensors(const Actor& ego) const {
  std::vector<Sensor> out;
  const Mat4 e2w = actor_to_world(ego);
  for (const auto& m : dataset::bench2drive_cameras()) out.push_back(dataset::make_camera_sensor(m, e2w, width_, height_));
  Sensor top = mounted_sensor("TOP_DOWN", SensorKind::kCamera, e2w, {0.0, 0.0, 50.0}, {-90.0, 0.0, 0.0});
  top.intrinsic = dataset::intrinsic_from_fov(width_, height_, 110.0);
  top.fov = 110.0;
  top.image_width = width_;
  top.image_height = height_;
  out.push_back(top);
  // Radars and LiDAR (§3; RADAR_BACK_RIGHT faces -90 like the real rig).
  struct M {
    const char* name;
    double x, y, z, yaw;
  };
  static const M kRadars[] = {{"RADAR_FRONT", 2.27, 0.0, 0.48, 0.0},
                              {"RADAR_FRONT_LEFT", 1.21, -0.85, 0.74, -90.0},
                              {"RADAR_FRONT_RIGHT", 1.21, 0.85, 0.74, 90.0},
                              {"RADAR_BACK_LEFT", -2.0, -0.67, 0.51, -90.0},
                              {"RADAR_BACK_RIGHT", -2.0, 0.67, 0.51, -90.0}};
  for (const auto& r : kRadars)
    out.push_back(mounted_sensor(r.name, SensorKind::kRadar, e2w, {r.x, r.y, r.z}, {0.0, 0.0, r.yaw}));
  out.push_back(mounted_sensor("LIDAR_TOP", SensorKind::kLidar, e2w, {-0.39, 0.0, 1.84}, {0.0, 0.0, 0.0}));
  return out;
}

dataset::AnnoFrame AnnoBuilder::build(const World& w, const ExpertDriver& drv, const PlannerOutput& plan,
                                      const ImuSample& imu, int frame) const {
  return build(w, drv, drv.should_brake(), drv.only_ap_brake(), plan, imu, frame);
}

dataset::AnnoFrame AnnoBuilder::build(const World& w, const Agent& drv, bool should_brake, bool only_ap_brake,
                                      const PlannerOutput& plan, const ImuSample& imu, int frame) const {
  const Town& town = w.town();
  const Actor& ego = w.ego();
  dataset::AnnoFrame f;
  f.index = frame;
  const Vec2 gnss = gnss_position(ego);
  f.x = gnss.x();
  f.y = gnss.y();
  f.throttle = ego.throttle;
  f.steer = ego.steer;
  f.brake = ego.brake;
  f.reverse = false;
  f.theta = compass_from_yaw(ego.yaw);
  f.speed = ego.speed;
  f.x_command_far = plan.far.p.x();
  f.y_command_far = plan.far.p.y();
  f.command_far = plan.far.cmd;
  f.x_command_near = plan.near.p.x();
  f.y_command_near = plan.near.p.y();
  f.command_near = plan.near.cmd;
  f.should_brake = should_brake;
  f.x_target = plan.far.p.x();
  f.y_target = plan.far.p.y();
  f.next_command = plan.next_command;
  f.weather = weather_;
  f.acceleration = Vec3(imu.accel, ego.speed * imu.yaw_rate, 9.81);
  f.angular_velocity = Vec3(0.0, 0.0, imu.yaw_rate);
  f.only_ap_brake = only_ap_brake;

  // Ego box.
  {
    BoundingBox b;
    b.cls = BoxClass::kEgoVehicle;
    b.id = std::to_string(ego.id);
    b.type_id = ego.type_id;
    b.base_type = ego.base_type;
    const Mat4 tw = actor_to_world(ego);
    fill_geometry(b, tw, ego.bbx_loc, ego.extent, true);
    b.rotation = Vec3(0.0, 0.0, wrap_deg(ego.yaw * kDegPerRad));
    b.semantic_tags = {ego.semantic_tag};
    b.color = ego.color;
    b.speed = ego.speed;
    b.brake = ego.brake;
    lane_ids(b, town, ego.pos);
    f.boxes.push_back(std::move(b));
  }
  const Vec2 ego_xy = ego.pos;
  auto near_ego = [&](const Vec2& p, double& d) {
    d = (p - ego_xy).norm();
    return d <= kSaveDistance;
  };
  const auto& actors = w.actors();
  // Dynamic vehicles, then static vehicles, then walkers.
  for (int pass = 0; pass < 3; ++pass) {
    for (std::size_t i = 1; i < actors.size(); ++i) {
      const Actor& a = actors[i];
      if (!a.alive) continue;
      const bool want = (pass == 0 && a.cls == ActorClass::kVehicle) || (pass == 1 && a.cls == ActorClass::kStaticVehicle) ||
                        (pass == 2 && a.cls == ActorClass::kWalker);
      if (!want) continue;
      double d;
      if (!near_ego(a.pos, d)) continue;
      BoundingBox b;
      b.id = std::to_string(a.id);
      b.type_id = a.type_id;
      const Mat4 tw = actor_to_world(a);
      fill_geometry(b, tw, a.bbx_loc, a.extent, true);
      b.rotation = Vec3(0.0, 0.0, wrap_deg(a.yaw * kDegPerRad));
      b.semantic_tags = {a.semantic_tag};
      b.distance = d;
      b.num_points = estimate_lidar_points(a, d);
      lane_ids(b, town, a.pos);
      if (a.cls == ActorClass::kWalker) {
        b.cls = BoxClass::kWalker;
        b.gender = a.gender;
        b.age = a.age;
        b.speed = a.speed;
        b.bone = walker_bones(a, tw, w.time());
      } else {
        b.cls = BoxClass::kVehicle;
        b.state = a.cls == ActorClass::kStaticVehicle ? "static" : "dynamic";
        if (a.cls == ActorClass::kVehicle) {
          b.color = a.color;
          b.base_type = a.base_type;
          b.brake = a.brake;
          b.speed = a.speed;
          b.light_state = dataset::light_state_string(a.lights);
        } else {
          b.speed = 0.0;
          b.brake = 1.0;  // §2.3: static vehicles have brake 1.0 and light_state "NONE"
          b.light_state = "NONE";
        }
      }
      f.boxes.push_back(std::move(b));
    }
  }

  // Which light / stop sign governs the ego's route next (within 50 m).
  int affecting_light = -1, affecting_sign = -1;
  {
    const RoutePath& p = *drv.path();
    const double s = drv.progress();
    const double front = ego.extent.x();
    for (int i = p.lane_index_at(s); i < static_cast<int>(p.lanes().size()); ++i) {
      const double end = p.lane_end(i);
      if (p.lane_begin(i) - s > 50.0) break;
      if (end - s - front < -1.0 || i + 1 >= static_cast<int>(p.lanes().size())) continue;
      const Lane& l = p.lane_ref(i);
      if (affecting_light < 0 && l.light_id >= 0) affecting_light = l.light_id;
      if (affecting_sign < 0 && l.stop_sign_id >= 0) affecting_sign = l.stop_sign_id;
    }
  }
  // Traffic lights.
  for (const auto& l : town.lights) {
    double d;
    if (!near_ego(l.head.head<2>(), d)) continue;
    BoundingBox b;
    b.cls = BoxClass::kTrafficLight;
    b.id = std::to_string(light_id(l.index));
    b.type_id = "traffic.traffic_light";
    b.location = l.head;
    b.rotation = Vec3(0.0, 0.0, l.yaw_deg);
    b.center = l.head;
    b.extent = Vec3(0.19, 0.14, 0.44);
    b.semantic_tags = {6, 7};
    b.distance = d;
    b.light = w.light_state(l.index);
    b.affects_ego = l.index == affecting_light;
    b.has_trigger_volume = true;
    b.trigger_volume_location = l.trigger_location;
    b.trigger_volume_rotation = Vec3(0.0, 0.0, deg360(l.trigger_yaw_deg));
    b.trigger_volume_extent = l.trigger_extent;
    b.road_id = l.own_lane.road;
    b.lane_id = l.own_lane.lane;
    f.boxes.push_back(std::move(b));
  }
  // Signs with a trigger volume.
  for (const auto& sg : town.signs) {
    double d;
    if (!near_ego(sg.location.head<2>(), d)) continue;
    BoundingBox b;
    b.cls = BoxClass::kTrafficSign;
    b.id = std::to_string(sign_id(sg.index));
    b.type_id = sg.type_id;
    const Mat4 tw = dataset::carla_transform(sg.location, Vec3(0.0, 0.0, sg.yaw_deg));
    b.location = sg.location;
    b.rotation = Vec3(0.0, 0.0, sg.yaw_deg);
    b.center = sg.location;
    b.extent = sg.extent;
    b.semantic_tags = {8, 6};
    b.distance = d;
    if (sg.stop) {
      b.affects_ego = sg.index == affecting_sign;
    } else {
      // A speed limit governs the ego while its road is the ego's and it lies ahead within 50 m.
      const Vec2 rel = sg.location.head<2>() - ego_xy;
      b.affects_ego = d < 50.0 && rel.dot(heading_vec(ego.yaw)) > 0.0 && f.boxes.front().road_id == sg.own_lane.road;
    }
    b.has_trigger_volume = true;
    b.trigger_volume_location = sg.trigger_location;
    b.trigger_volume_rotation = Vec3(0.0, 0.0, deg360(sg.trigger_yaw_deg));
    b.trigger_volume_extent = sg.trigger_extent;
    b.road_id = sg.own_lane.road;
    b.lane_id = sg.own_lane.lane;
    b.has_world2local = true;
    b.world2local = dataset::rigid_inverse(tw);
    f.boxes.push_back(std::move(b));
  }
  // Props (cones, warnings, debris): signs without a trigger volume.
  for (std::size_t i = 1; i < actors.size(); ++i) {
    const Actor& a = actors[i];
    if (!a.alive || a.cls != ActorClass::kProp) continue;
    double d;
    if (!near_ego(a.pos, d)) continue;
    BoundingBox b;
    b.cls = BoxClass::kTrafficSign;
    b.id = std::to_string(a.id);
    b.type_id = a.type_id;
    const Mat4 tw = actor_to_world(a);
    fill_geometry(b, tw, a.bbx_loc, a.extent, true);
    b.rotation = Vec3(0.0, 0.0, wrap_deg(a.yaw * kDegPerRad));
    b.semantic_tags = {};
    b.distance = d;
    b.affects_ego = false;
    lane_ids(b, town, a.pos);
    f.boxes.push_back(std::move(b));
  }
  f.sensors = sensors(ego);
  return f;
}

}  // namespace dmoe::synth
