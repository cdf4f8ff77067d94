#include "dmoe/dataset/geometry.h"

#include <array>
#include <cmath>
#include <numbers>

namespace dmoe::dataset {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

Mat3 carla_rotation(double pitch_deg, double roll_deg, double yaw_deg) {
  const double cp = std::cos(pitch_deg * kDeg), sp = std::sin(pitch_deg * kDeg);
  const double cr = std::cos(roll_deg * kDeg), sr = std::sin(roll_deg * kDeg);
  const double cy = std::cos(yaw_deg * kDeg), sy = std::sin(yaw_deg * kDeg);
  Mat3 r;
  // bench2drive-format.md §2.1 (tools/utils.py::get_matrix).
  r << cp * cy, cy * sp * sr - sy * cr, -cy * sp * cr - sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, -sy * sp * cr + cy * sr,   //
      sp, -cp * sr, cp * cr;
  return r;
}

Mat4 carla_transform(const Vec3& location, const Vec3& rotation_pry) {
  Mat4 m = Mat4::Identity();
  m.topLeftCorner<3, 3>() = carla_rotation(rotation_pry[0], rotation_pry[1], rotation_pry[2]);
  m.topRightCorner<3, 1>() = location;
  return m;
}

Mat4 rigid_inverse(const Mat4& m) {
  Mat4 inv = Mat4::Identity();
  const Mat3 rt = m.topLeftCorner<3, 3>().transpose();
  inv.topLeftCorner<3, 3>() = rt;
  inv.topRightCorner<3, 1>() = -rt * m.topRightCorner<3, 1>();
  return inv;
}

Vec3 transform_point(const Mat4& m, const Vec3& p) {
  return m.topLeftCorner<3, 3>() * p + m.topRightCorner<3, 1>();
}

double ego_heading_from_theta(double theta) {
  if (std::isnan(theta)) theta = 0.0;  // drivemoe-implementation.md §4: NaN theta -> 0
  return theta - std::numbers::pi / 2.0;
}

Vec2 world_to_ego_2d(const Vec2& p, const Vec2& origin, double theta) {
  const double psi = ego_heading_from_theta(theta);
  const double c = std::cos(psi), s = std::sin(psi);
  const Vec2 d = p - origin;
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

Vec2 ego_to_world_2d(const Vec2& p, const Vec2& origin, double theta) {
  const double psi = ego_heading_from_theta(theta);
  const double c = std::cos(psi), s = std::sin(psi);
  return origin + Vec2{c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}

Mat4 world_to_ego_matrix(const BoundingBox& ego) {
  if (ego.has_world2local) return ego.world2local;
  return rigid_inverse(carla_transform(ego.location, ego.rotation));
}

Vec3 world_to_ego(const BoundingBox& ego, const Vec3& world_point) {
  return transform_point(world_to_ego_matrix(ego), world_point);
}

Vec3 ego_to_world(const BoundingBox& ego, const Vec3& ego_point) {
  return transform_point(rigid_inverse(world_to_ego_matrix(ego)), ego_point);
}

Mat3 intrinsic_from_fov(int width, int height, double fov_deg) {
  const double f = width / (2.0 * std::tan(fov_deg * std::numbers::pi / 360.0));
  Mat3 k = Mat3::Identity();
  k(0, 0) = f;
  k(1, 1) = f;
  k(0, 2) = width / 2.0;
  k(1, 2) = height / 2.0;
  return k;
}

namespace {
std::optional<ImagePoint> project_camera_point(const Sensor& camera, const Vec3& p_ue, double min_depth) {
  // UE camera axes (x fwd, y right, z up) -> standard (y, -z, x).
  const Vec3 std_cam{p_ue.y(), -p_ue.z(), p_ue.x()};
  if (!(std_cam.z() > min_depth)) return std::nullopt;
  const Vec3 h = camera.intrinsic * std_cam;
  ImagePoint ip;
  ip.uv = {h.x() / h.z(), h.y() / h.z()};
  ip.depth = std_cam.z();
  ip.inside = ip.uv.x() >= 0 && ip.uv.y() >= 0 && ip.uv.x() < camera.image_width &&
              ip.uv.y() < camera.image_height;
  return ip;
}
}  // namespace

std::optional<ImagePoint> project_world_point(const Sensor& camera, const Vec3& world_point, double min_depth) {
  return project_camera_point(camera, transform_point(camera.world2sensor, world_point), min_depth);
}

std::optional<ImagePoint> project_ego_point(const Sensor& camera, const Vec3& ego_point, double min_depth) {
  return project_camera_point(camera, transform_point(rigid_inverse(camera.sensor2ego), ego_point), min_depth);
}

double bearing_deg(const Sensor& sensor, const Vec3& world_point) {
  const Vec3 p = transform_point(sensor.world2sensor, world_point);
  return std::atan2(p.y(), p.x()) * 180.0 / std::numbers::pi;
}

bool within_horizontal_fov(const Sensor& camera, const Vec3& world_point, double margin_deg) {
  return std::abs(bearing_deg(camera, world_point)) <= camera.fov / 2.0 + margin_deg;
}

bool is_emergency_vehicle(std::string_view type_id) {
  static constexpr std::array<std::string_view, 4> kEmergency = {
      "vehicle.ford.ambulance", "vehicle.carlamotors.firetruck", "vehicle.dodge.charger_police",
      "vehicle.dodge.charger_police_2020"};
  for (auto e : kEmergency)
    if (type_id == e) return true;
  return false;
}

}  // namespace dmoe::dataset
