// Frame conventions and transforms for Bench2Drive data.
//
// World: CARLA/UE4, left-handed, metres, z up; rotations in degrees with the
// anno order [pitch, roll, yaw] (bench2drive-format.md §2.1).
// Ego frame (DriveMoE, drivemoe-implementation.md §4): x forward, y right,
// psi = theta - pi/2 with NaN theta -> 0; p_ego = R(psi) (p - p0) with
// R = [[cos psi, sin psi], [-sin psi, cos psi]].
// Camera: world2cam maps to UE camera axes (x fwd, y right, z up); the image
// uses the standard (y, -z, x) permutation then K (bench2drive-format.md §2.1).
#pragma once

#include <optional>
#include <string_view>

#include "dmoe/dataset/anno_frame.h"

namespace dmoe::dataset {

using Vec2 = Eigen::Vector2d;

// CARLA rotation matrix from degrees (tools/utils.py::get_matrix formula, §2.1).
Mat3 carla_rotation(double pitch_deg, double roll_deg, double yaw_deg);
// 4x4 actor->world transform from a location and an anno-order rotation [pitch, roll, yaw].
Mat4 carla_transform(const Vec3& location, const Vec3& rotation_pry);
// Rigid inverse of a 4x4 transform (rotation part assumed orthonormal).
Mat4 rigid_inverse(const Mat4& m);

Vec3 transform_point(const Mat4& m, const Vec3& p);

// --- DriveMoE ego frame (2D) ---
// Heading psi = theta - pi/2 (theta NaN -> 0), as DriveMoE's preprocessing does.
double ego_heading_from_theta(double theta);
// World (x, y) -> ego frame (x forward, y right) for an ego at `origin` with compass `theta`.
Vec2 world_to_ego_2d(const Vec2& p, const Vec2& origin, double theta);
Vec2 ego_to_world_2d(const Vec2& p, const Vec2& origin, double theta);

// --- 3D ego frame from the ego box (CARLA axes: x fwd, y right, z up) ---
// The ego's world2ego matrix: the file's when present, else from location/rotation.
Mat4 world_to_ego_matrix(const BoundingBox& ego);
Vec3 world_to_ego(const BoundingBox& ego, const Vec3& world_point);
Vec3 ego_to_world(const BoundingBox& ego, const Vec3& ego_point);

// --- Cameras ---
// fx = fy = W / (2 tan(fov/2)), cx = W/2, cy = H/2 (build_projection_matrix, §2.1).
Mat3 intrinsic_from_fov(int width, int height, double fov_deg);

struct ImagePoint {
  Vec2 uv;       // pixel coordinates (u right, v down)
  double depth;  // along the optical axis, metres (> 0)
  bool inside;   // 0 <= u < W and 0 <= v < H
};
// Projects a world point into a camera; nullopt when it is behind the camera
// (depth <= min_depth).
std::optional<ImagePoint> project_world_point(const Sensor& camera, const Vec3& world_point,
                                              double min_depth = 1e-3);
// The same for a point in the ego frame (uses inv(cam2ego)).
std::optional<ImagePoint> project_ego_point(const Sensor& camera, const Vec3& ego_point,
                                            double min_depth = 1e-3);

// Horizontal bearing of a world point seen from a sensor, in degrees, 0 on the
// optical axis, positive to the right; and whether it lies within the camera's
// horizontal field of view (|bearing| <= fov/2 + margin).
double bearing_deg(const Sensor& sensor, const Vec3& world_point);
bool within_horizontal_fov(const Sensor& camera, const Vec3& world_point, double margin_deg = 0.0);

// --- Actors ---
// Emergency vehicles by type_id (CARLA 0.9.15 blueprints with special_type ==
// 'emergency', bench2drive-format.md §2.3 "Emergency vehicles").
bool is_emergency_vehicle(std::string_view type_id);

}  // namespace dmoe::dataset
