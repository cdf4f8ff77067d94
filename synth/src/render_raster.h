// Internals of SceneRenderer: the camera view (world -> standard camera frame,
// frustum planes), polygon clipping in camera space, projection and an
// even-odd scanline rasteriser. Nothing here keeps state between calls.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dmoe/dataset/anno_frame.h"

namespace dmoe::synth::render_detail {

using V3 = Eigen::Vector3d;
using V2 = Eigen::Vector2d;

// Linear BGR colour in 0..255 floats.
struct Bgr {
  float b = 0, g = 0, r = 0;
};
inline Bgr operator*(Bgr c, float k) { return {c.b * k, c.g * k, c.r * k}; }
inline Bgr operator+(Bgr a, Bgr c) { return {a.b + c.b, a.g + c.g, a.r + c.r}; }
inline Bgr mix(Bgr a, Bgr c, float t) { return {a.b + (c.b - a.b) * t, a.g + (c.g - a.g) * t, a.r + (c.r - a.r) * t}; }
inline std::uint8_t to_u8(float v) {
  if (!(v > 0.0f)) return 0;  // also NaN
  return static_cast<std::uint8_t>(std::min(v, 255.0f) + 0.5f);
}
struct Px {
  std::uint8_t b, g, r;
};
inline Px to_px(Bgr c) { return {to_u8(c.b), to_u8(c.g), to_u8(c.r)}; }

// A camera, in the frame the projection uses: standard camera coordinates
// (x right, y down, z forward) = the (y, -z, x) permutation of the UE camera
// axes (bench2drive-format.md §2.1, tools/utils.py::get_image_point).
struct View {
  Eigen::Matrix3d R;  // world -> standard camera rotation
  V3 t;               // world -> standard camera translation
  Eigen::Matrix3d K;  // intrinsic
  Eigen::Matrix3d K_inv;
  V3 eye;  // camera centre, world
  int W = 0, H = 0;
  double near = 0.05;
  // Inside when n.dot(p) + w >= 0 (p in standard camera coordinates): near,
  // left, right, top, bottom. Side planes have a 2 px guard band.
  std::array<Eigen::Vector4d, 5> planes;

  static View from_sensor(const dataset::Sensor& camera, double near);
  V3 to_cam(const V3& world) const { return R * world + t; }
  // Bounding-sphere test against the five planes (world centre).
  bool sphere_visible(const V3& centre_world, double radius) const;
  // Inverse depth plane invz(u, v) = a u + b v + c for the camera-space plane n.p = d.
  Eigen::Vector3d inverse_depth_plane(const V3& n_cam, double d) const;
};

// Per-render scratch memory (one per render call, never shared).
struct Scratch {
  std::vector<V3> clip_a, clip_b;
  std::vector<V2> screen;
  std::vector<int> row_offset;
  std::vector<float> xs;
};

// Clips a polygon given in standard camera coordinates against the frustum
// (near plane first) and projects it; the result is in s.screen (empty when
// nothing is left). Returns false when nothing is visible.
bool clip_and_project(const View& view, Scratch& s, const V3* cam_pts, int n);

// Even-odd scanline fill of s.screen, sampling pixel centres (x + 0.5, y + 0.5).
// Calls span(y, x0, x1) for pixels x0 <= x < x1 of row y (already clipped to the image).
template <class Span>
void scan_polygon(const View& view, Scratch& s, Span&& span) {
  const auto& P = s.screen;
  const int n = static_cast<int>(P.size());
  if (n < 3) return;
  double ymin = P[0].y(), ymax = P[0].y();
  for (const auto& p : P) {
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  // clip_and_project keeps every vertex inside the guarded frustum, so these fit an int.
  const int r0 = std::max(0, static_cast<int>(std::ceil(ymin - 0.5)));
  const int r1 = std::min(view.H - 1, static_cast<int>(std::ceil(ymax - 0.5)) - 1);
  if (r1 < r0) return;
  const int rows = r1 - r0 + 1;
  auto& off = s.row_offset;
  off.assign(static_cast<std::size_t>(rows) + 1, 0);
  auto edge_rows = [&](const V2& a, const V2& b, int& e0, int& e1) {
    const double ya = std::min(a.y(), b.y()), yb = std::max(a.y(), b.y());
    e0 = std::max(r0, static_cast<int>(std::ceil(ya - 0.5)));
    e1 = std::min(r1, static_cast<int>(std::ceil(yb - 0.5)) - 1);
  };
  for (int i = 0; i < n; ++i) {
    const V2& a = P[i];
    const V2& b = P[(i + 1) % n];
    if (a.y() == b.y()) continue;
    int e0, e1;
    edge_rows(a, b, e0, e1);
    for (int r = e0; r <= e1; ++r) ++off[r - r0 + 1];
  }
  for (int r = 0; r < rows; ++r) off[r + 1] += off[r];
  s.xs.resize(static_cast<std::size_t>(off[rows]));
  // Fill: off[r] serves as the write cursor of row r; afterwards off[r] is the end of row r.
  for (int i = 0; i < n; ++i) {
    const V2& a = P[i];
    const V2& b = P[(i + 1) % n];
    if (a.y() == b.y()) continue;
    int e0, e1;
    edge_rows(a, b, e0, e1);
    const double slope = (b.x() - a.x()) / (b.y() - a.y());
    for (int r = e0; r <= e1; ++r)
      s.xs[static_cast<std::size_t>(off[r - r0]++)] = static_cast<float>(a.x() + (r + 0.5 - a.y()) * slope);
  }
  int start = 0;
  for (int r = 0; r < rows; ++r) {
    const int end = off[r];
    float* x = s.xs.data() + start;
    const int m = end - start;
    for (int i = 1; i < m; ++i) {  // insertion sort: m is almost always 2
      const float v = x[i];
      int j = i - 1;
      while (j >= 0 && x[j] > v) {
        x[j + 1] = x[j];
        --j;
      }
      x[j + 1] = v;
    }
    for (int j = 0; j + 1 < m; j += 2) {
      const int x0 = std::max(0, static_cast<int>(std::ceil(x[j] - 0.5f)));
      const int x1 = std::min(view.W, static_cast<int>(std::ceil(x[j + 1] - 0.5f)));
      if (x0 < x1) span(r0 + r, x0, x1);
    }
    start = end;
  }
}

}  // namespace dmoe::synth::render_detail
