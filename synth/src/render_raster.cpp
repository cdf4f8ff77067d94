#include "render_raster.h"

#include <Eigen/LU>  // Matrix3d::inverse

namespace dmoe::synth::render_detail {

View View::from_sensor(const dataset::Sensor& camera, double near_plane) {
  View v;
  // UE camera axes (x fwd, y right, z up) -> standard (y, -z, x): bench2drive-format.md §2.1.
  Eigen::Matrix3d perm;
  perm << 0, 1, 0,  //
      0, 0, -1,     //
      1, 0, 0;
  v.R = perm * camera.world2sensor.topLeftCorner<3, 3>();
  v.t = perm * camera.world2sensor.topRightCorner<3, 1>();
  v.K = camera.intrinsic;
  v.K_inv = v.K.inverse();
  v.eye = -v.R.transpose() * v.t;
  v.W = camera.image_width;
  v.H = camera.image_height;
  v.near = near_plane;
  // Image-border planes from K rows: u >= -g  <=>  (K0 + g K2).p >= 0, etc.
  constexpr double g = 2.0;  // guard band, pixels
  const Eigen::RowVector3d k0 = v.K.row(0), k1 = v.K.row(1), k2 = v.K.row(2);
  const Eigen::RowVector3d sides[4] = {k0 + g * k2, (v.W + g) * k2 - k0, k1 + g * k2, (v.H + g) * k2 - k1};
  v.planes[0] = Eigen::Vector4d(0, 0, 1, -near_plane);
  for (int i = 0; i < 4; ++i) {
    const V3 n = sides[i].transpose().normalized();
    v.planes[static_cast<std::size_t>(i) + 1] = Eigen::Vector4d(n.x(), n.y(), n.z(), 0.0);
  }
  return v;
}

bool View::sphere_visible(const V3& centre_world, double radius) const {
  const V3 c = to_cam(centre_world);
  for (const auto& p : planes)
    if (p.head<3>().dot(c) + p.w() < -radius) return false;
  return true;
}

Eigen::Vector3d View::inverse_depth_plane(const V3& n_cam, double d) const {
  // Points on the ray through pixel (u, v): p = z K^-1 [u v 1]; n.p = d gives
  // 1/z = (K^-T n).[u v 1] / d — affine in (u, v).
  return K_inv.transpose() * n_cam / d;
}

namespace {
// Sutherland–Hodgman against one plane; in -> out.
void clip_plane(const std::vector<V3>& in, std::vector<V3>& out, const Eigen::Vector4d& pl) {
  out.clear();
  const std::size_t n = in.size();
  if (n == 0) return;
  const V3 nrm = pl.head<3>();
  V3 prev = in[n - 1];
  double dp = nrm.dot(prev) + pl.w();
  for (std::size_t i = 0; i < n; ++i) {
    const V3& cur = in[i];
    const double dc = nrm.dot(cur) + pl.w();
    if (dc >= 0) {
      if (dp < 0) out.push_back(prev + (cur - prev) * (dp / (dp - dc)));
      out.push_back(cur);
    } else if (dp >= 0) {
      out.push_back(prev + (cur - prev) * (dp / (dp - dc)));
    }
    prev = cur;
    dp = dc;
  }
}
}  // namespace

bool clip_and_project(const View& view, Scratch& s, const V3* cam_pts, int n) {
  s.screen.clear();
  s.clip_a.assign(cam_pts, cam_pts + n);
  // Fast path: all vertices inside every plane.
  bool all_inside = true;
  for (const auto& pl : view.planes) {
    for (int i = 0; i < n && all_inside; ++i)
      if (pl.head<3>().dot(cam_pts[i]) + pl.w() < 0) all_inside = false;
    if (!all_inside) break;
  }
  if (!all_inside) {
    for (const auto& pl : view.planes) {  // near plane first: nothing behind the camera survives
      clip_plane(s.clip_a, s.clip_b, pl);
      s.clip_a.swap(s.clip_b);
      if (s.clip_a.size() < 3) return false;
    }
  }
  const Eigen::RowVector3d k0 = view.K.row(0), k1 = view.K.row(1), k2 = view.K.row(2);
  for (const V3& p : s.clip_a) {
    const double w = k2.dot(p);
    const V2 uv(k0.dot(p) / w, k1.dot(p) / w);
    if (!std::isfinite(uv.x()) || !std::isfinite(uv.y())) {
      s.screen.clear();
      return false;
    }
    s.screen.push_back(uv);
  }
  return s.screen.size() >= 3;
}

}  // namespace dmoe::synth::render_detail
