#include "dmoe/synth/scene_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "dmoe/core/error.h"
#include "dmoe/image/jpeg_codec.h"
#include "render_raster.h"
#include "render_style.h"

namespace dmoe::synth {

using render_detail::Bgr;
using render_detail::LocalFace;
using render_detail::Px;
using render_detail::Scratch;
using render_detail::V2;
using render_detail::V3;
using render_detail::View;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMarkingLift = 0.02;      // metres above the surface (drawn in painter's order anyway)
constexpr double kMarkingPiece = 6.0;      // longest marking quad, metres
constexpr double kDash = 3.0, kGap = 6.0;  // broken line pattern, metres
constexpr double kMinMarkingPx = 0.6;      // half width kept on screen, pixels

struct PreparedGround {
  std::vector<V3> outline;  // world
  V3 centre;
  double radius = 0;
  Bgr colour;
  double height = 0;
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  std::vector<Vec2> outline2d;
};

struct PreparedMarking {
  V3 a, b;     // centre line ends (world, lifted)
  V3 lateral;  // unit, horizontal, perpendicular to a->b
  double half_width = 0.075;
  Bgr colour;
  V3 centre;
  double radius = 0;
};

// A uniform 2D grid over item centres (compressed rows) for distance queries.
class CentreGrid {
 public:
  static constexpr double kCell = 25.0;  // metres

  template <class Item>
  void build(const std::vector<Item>& items) {
    if (items.empty()) return;
    x0_ = y0_ = 1e300;
    double x1 = -1e300, y1 = -1e300;
    for (const auto& it : items) {
      x0_ = std::min(x0_, it.centre.x());
      y0_ = std::min(y0_, it.centre.y());
      x1 = std::max(x1, it.centre.x());
      y1 = std::max(y1, it.centre.y());
      max_radius_ = std::max(max_radius_, it.radius);
    }
    // A very large extent falls back to coarser cells (at most 2048 x 2048).
    cell_ = std::max(kCell, std::max(x1 - x0_, y1 - y0_) / 2047.0);
    nx_ = static_cast<int>((x1 - x0_) / cell_) + 1;
    ny_ = static_cast<int>((y1 - y0_) / cell_) + 1;
    start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    std::vector<int> cell_of(items.size());
    for (std::size_t i = 0; i < items.size(); ++i) {
      cell_of[i] = cell_index(items[i].centre.x(), items[i].centre.y());
      ++start_[static_cast<std::size_t>(cell_of[i]) + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    items_.resize(items.size());
    std::vector<int> cursor(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < items.size(); ++i)
      items_[static_cast<std::size_t>(cursor[static_cast<std::size_t>(cell_of[i])]++)] = static_cast<int>(i);
  }

  // Indices (ascending, i.e. in the original order) of the items whose centre
  // may lie within `range` + their radius of (x, y).
  void query(double x, double y, double range, std::vector<int>& out) const {
    out.clear();
    if (items_.empty()) return;
    const double r = range + max_radius_;
    // Cell coordinates clamped in floating point before the conversion to int.
    auto cell = [&](double v, int n) {
      return static_cast<int>(std::clamp(std::floor(v / cell_), -1.0, double(n)));
    };
    const int cx0 = std::max(0, cell(x - r - x0_, nx_));
    const int cy0 = std::max(0, cell(y - r - y0_, ny_));
    const int cx1 = std::min(nx_ - 1, cell(x + r - x0_, nx_));
    const int cy1 = std::min(ny_ - 1, cell(y + r - y0_, ny_));
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) {
        const std::size_t c = static_cast<std::size_t>(cy) * nx_ + cx;
        out.insert(out.end(), items_.begin() + start_[c], items_.begin() + start_[c + 1]);
      }
    std::sort(out.begin(), out.end());
  }

 private:
  int cell_index(double x, double y) const {
    const int cx = std::clamp(static_cast<int>((x - x0_) / cell_), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>((y - y0_) / cell_), 0, ny_ - 1);
    return cy * nx_ + cx;
  }
  double x0_ = 0, y0_ = 0, cell_ = kCell, max_radius_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_;
  std::vector<int> items_;
};

struct WorldFace {
  std::array<V3, 8> p;
  int n = 0;
  V3 normal;
  Bgr colour;
  bool emissive = false;
};

struct PreparedSign {
  V3 anchor;  // bounding sphere centre
  double radius = 0;
  std::vector<WorldFace> faces;
};

int surface_priority(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::kGrass:
      return 0;
    case SurfaceKind::kSidewalk:
      return 1;
    case SurfaceKind::kRoad:
      return 2;
    case SurfaceKind::kParking:
      return 3;
    case SurfaceKind::kJunction:
      return 4;
  }
  return 2;
}

// Finite and within +-10,000 km: anything else is not a place in a town (and
// would overflow the grid and pixel arithmetic), so it is not drawn.
constexpr double kFar = 1e7;
bool finite(double v) { return std::abs(v) < kFar; }  // false for NaN too
bool finite(const V3& p) { return finite(p.x()) && finite(p.y()) && finite(p.z()); }

Eigen::Matrix3d yaw_matrix(double yaw_deg) {
  // carla_rotation(0, 0, yaw) (bench2drive-format.md §2.1).
  const double c = std::cos(yaw_deg * kDeg), s = std::sin(yaw_deg * kDeg);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

void to_world(const std::vector<LocalFace>& local, const Eigen::Matrix3d& rot, const V3& origin,
              std::vector<WorldFace>& out) {
  for (const auto& f : local) {
    WorldFace w;
    w.n = f.n;
    for (int i = 0; i < f.n; ++i)
      w.p[static_cast<std::size_t>(i)] = rot * f.p[static_cast<std::size_t>(i)] + origin;
    w.normal = rot * f.normal;
    w.colour = f.colour;
    w.emissive = f.emissive;
    out.push_back(w);
  }
}

bool point_in_polygon(const std::vector<Vec2>& poly, double x, double y) {
  bool in = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

// Adds the quads of one marking line (possibly offset sideways and dashed).
void add_marking_line(const LaneMarking& m, double offset, bool dashed, Bgr colour,
                      std::vector<PreparedMarking>& out) {
  const double hw = std::clamp(std::isfinite(m.width) ? m.width : 0.15, 0.02, 5.0) / 2.0;
  double along = 0.0;  // arc length at the start of the current segment
  for (std::size_t i = 0; i + 1 < m.polyline.size(); ++i) {
    const V3& p0 = m.polyline[i];
    const V3& p1 = m.polyline[i + 1];
    if (!finite(p0) || !finite(p1)) continue;
    const V3 d = p1 - p0;
    const double len = d.norm();
    if (len < 1e-6) continue;
    V3 lat(-d.y(), d.x(), 0.0);
    if (lat.norm() < 1e-9) lat = V3(1, 0, 0);
    lat.normalize();
    const V3 q0 = p0 + lat * offset + V3(0, 0, kMarkingLift), q1 = p1 + lat * offset + V3(0, 0, kMarkingLift);
    // Intervals [s0, s1] of this segment to draw, in segment-local arc length.
    double s = 0.0;
    while (s < len) {
      double s0 = s, s1 = len;
      if (dashed) {
        const double period = kDash + kGap;
        const double phase = std::fmod(along + s, period);
        if (phase >= kDash) {  // in a gap: skip to the next dash
          s += period - phase;
          continue;
        }
        s1 = std::min(len, s + (kDash - phase));
      }
      s1 = std::min(s1, s0 + kMarkingPiece);
      PreparedMarking pm;
      pm.a = q0 + (q1 - q0) * (s0 / len);
      pm.b = q0 + (q1 - q0) * (s1 / len);
      pm.lateral = lat;
      pm.half_width = hw;
      pm.colour = colour;
      pm.centre = (pm.a + pm.b) / 2.0;
      pm.radius = (pm.b - pm.a).norm() / 2.0 + 6.0 * hw;
      out.push_back(pm);
      s = s1;
    }
    along += len;
  }
}

int to_u8_int(float v) { return render_detail::to_u8(v); }

// Pixels [x0, x1) of a BGR row to one colour: 4-byte stores that overlap the
// next pixel (rewritten right after), the last pixel byte by byte.
void fill_row(std::uint8_t* row, int x0, int x1, Px c) {
  if (x0 >= x1) return;
  const std::uint8_t v[4] = {c.b, c.g, c.r, c.b};
  std::uint8_t* p = row + 3 * x0;
  for (int x = x0; x < x1 - 1; ++x, p += 3) std::memcpy(p, v, 4);
  p[0] = c.b;
  p[1] = c.g;
  p[2] = c.r;
}

// Fills the spans of s.screen with one colour.
void fill_flat(cv::Mat& img, const View& view, Scratch& s, Px c) {
  render_detail::scan_polygon(view, s,
                              [&](int y, int x0, int x1) { fill_row(img.ptr<std::uint8_t>(y), x0, x1, c); });
}

void fill_darken(cv::Mat& img, const View& view, Scratch& s, int k256) {
  render_detail::scan_polygon(view, s, [&](int y, int x0, int x1) {
    auto* row = img.ptr<std::uint8_t>(y) + 3 * x0;
    for (int x = 3 * x0; x < 3 * x1; ++x, ++row) *row = static_cast<std::uint8_t>((*row * k256) >> 8);
  });
}

struct Target {
  cv::Mat& img;
  std::vector<float>& zbuf;  // inverse depth, 0 = nothing drawn
};

// Draws one world face with the z-buffer: cull, shade, fog, clip, project, rasterise.
void draw_face(Target& t, const View& view, Scratch& s, const render_detail::Lighting& light,
               const WorldFace& f, std::vector<V3>& cam) {
  if (f.n < 3) return;
  if ((f.p[0] - view.eye).dot(f.normal) >= 0.0) return;  // back face
  V3 centroid = V3::Zero();
  for (int i = 0; i < f.n; ++i) centroid += f.p[static_cast<std::size_t>(i)];
  centroid /= f.n;
  Bgr c = f.emissive ? f.colour : f.colour * light.shade(f.normal);
  const float fog = light.fog_factor((centroid - view.eye).norm()) * (f.emissive ? 0.6f : 1.0f);
  c = render_detail::mix(c, light.haze, fog);
  const Px px = render_detail::to_px(c);

  cam.resize(static_cast<std::size_t>(f.n));
  for (int i = 0; i < f.n; ++i)
    cam[static_cast<std::size_t>(i)] = view.to_cam(f.p[static_cast<std::size_t>(i)]);
  const V3 n_cam = view.R * f.normal;
  const double d = n_cam.dot(cam[0]);
  if (!(std::abs(d) > 1e-9)) return;  // edge-on
  if (!render_detail::clip_and_project(view, s, cam.data(), f.n)) return;
  const Eigen::Vector3d pl = view.inverse_depth_plane(n_cam, d);
  const int W = view.W;
  render_detail::scan_polygon(view, s, [&](int y, int x0, int x1) {
    float* z = t.zbuf.data() + static_cast<std::size_t>(y) * W;
    auto* row = t.img.ptr<std::uint8_t>(y);
    const double iz0 = pl.x() * (x0 + 0.5) + pl.y() * (y + 0.5) + pl.z();
    const float a = static_cast<float>(pl.x());
    float iz = static_cast<float>(iz0);
    for (int x = x0; x < x1; ++x, iz += a) {
      if (iz > z[x]) {
        z[x] = iz;
        row[3 * x] = px.b;
        row[3 * x + 1] = px.g;
        row[3 * x + 2] = px.r;
      }
    }
  });
}

}  // namespace

struct SceneRenderer::Impl {
  std::vector<PreparedGround> ground;  // in draw order
  std::vector<PreparedMarking> markings;
  CentreGrid marking_grid;
  std::vector<PreparedSign> signs;
  double min_ground_height = 0.0;

  // Height of the highest ground patch under (x, y) not above z_max.
  double ground_height_at(double x, double y, double z_max) const {
    double best = -1e300;
    for (const auto& g : ground) {
      if (g.height > z_max || g.height <= best) continue;
      if (x < g.xmin || x > g.xmax || y < g.ymin || y > g.ymax) continue;
      if (point_in_polygon(g.outline2d, x, y)) best = g.height;
    }
    return best > -1e299 ? best : min_ground_height;
  }
};

SceneRenderer::SceneRenderer(const StaticScene& world, RenderOptions opt) : opt_(opt) {
  if (opt_.width < 8 || opt_.height < 8 || opt_.width > 8192 || opt_.height > 8192)
    throw Error(ExitCode::kConfig, "", "resolution",
                "image size must be between 8x8 and 8192x8192, got " + std::to_string(opt_.width) + "x" +
                    std::to_string(opt_.height));
  if (opt_.jpeg_quality < 1 || opt_.jpeg_quality > 100)
    throw Error(ExitCode::kConfig, "", "jpeg_quality",
                "must be in 1..100, got " + std::to_string(opt_.jpeg_quality));
  if (!(opt_.max_distance > 0) || !(opt_.near_plane > 0) || !(opt_.near_plane < opt_.max_distance))
    throw Error(ExitCode::kConfig, "", "max_distance/near_plane", "need 0 < near_plane < max_distance");

  auto impl = std::make_unique<Impl>();
  // Ground: lower patches first (exact painter's order for horizontal patches
  // below the camera), then by surface kind, then as given.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < world.ground.size(); ++i) {
    const auto& g = world.ground[i];
    if (g.outline.size() < 3 || !finite(g.height)) continue;
    bool ok = true;
    for (const auto& p : g.outline) ok = ok && finite(p.x()) && finite(p.y());
    if (ok) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto& ga = world.ground[a];
    const auto& gb = world.ground[b];
    if (ga.height != gb.height) return ga.height < gb.height;
    return surface_priority(ga.kind) < surface_priority(gb.kind);
  });
  double min_h = 1e300;
  for (std::size_t i : order) {
    const auto& g = world.ground[i];
    PreparedGround pg;
    pg.height = g.height;
    pg.colour = render_detail::surface_colour(g.kind);
    pg.outline2d = g.outline;
    pg.xmin = pg.ymin = 1e300;
    pg.xmax = pg.ymax = -1e300;
    for (const auto& p : g.outline) {
      pg.outline.emplace_back(p.x(), p.y(), g.height);
      pg.xmin = std::min(pg.xmin, p.x());
      pg.xmax = std::max(pg.xmax, p.x());
      pg.ymin = std::min(pg.ymin, p.y());
      pg.ymax = std::max(pg.ymax, p.y());
    }
    pg.centre = V3((pg.xmin + pg.xmax) / 2, (pg.ymin + pg.ymax) / 2, g.height);
    for (const auto& p : pg.outline) pg.radius = std::max(pg.radius, (p - pg.centre).norm());
    min_h = std::min(min_h, g.height);
    impl->ground.push_back(std::move(pg));
  }
  impl->min_ground_height = impl->ground.empty() ? 0.0 : min_h;

  for (const auto& m : world.markings) {
    const Bgr c = render_detail::marking_colour(m.style);
    const double w = std::clamp(std::isfinite(m.width) ? m.width : 0.15, 0.02, 5.0);
    switch (m.style) {
      case MarkingStyle::kBrokenWhite:
        add_marking_line(m, 0.0, true, c, impl->markings);
        break;
      case MarkingStyle::kDoubleYellow:
        add_marking_line(m, -(w / 2 + 0.06), false, c, impl->markings);
        add_marking_line(m, +(w / 2 + 0.06), false, c, impl->markings);
        break;
      default:
        add_marking_line(m, 0.0, false, c, impl->markings);
        break;
    }
  }

  impl->marking_grid.build(impl->markings);

  std::vector<LocalFace> local;
  render_detail::build_stop_sign_model(local);
  for (const auto& sp : world.stop_signs) {
    if (!finite(sp.position) || !std::isfinite(sp.yaw_deg)) continue;
    PreparedSign ps;
    ps.anchor = sp.position + V3(0, 0, 1.3);
    ps.radius = 1.4;
    to_world(local, yaw_matrix(sp.yaw_deg), sp.position, ps.faces);
    impl->signs.push_back(std::move(ps));
  }
  impl_ = std::move(impl);
}

SceneRenderer::~SceneRenderer() = default;
SceneRenderer::SceneRenderer(SceneRenderer&&) noexcept = default;
SceneRenderer& SceneRenderer::operator=(SceneRenderer&&) noexcept = default;

cv::Mat SceneRenderer::render(const DynamicScene& frame, const dataset::Sensor& camera) const {
  cv::Mat img;
  render(frame, camera, img);
  return img;
}

void SceneRenderer::render(const DynamicScene& frame, const dataset::Sensor& camera, cv::Mat& img) const {
  if (camera.image_width != opt_.width)
    throw Error(ExitCode::kDataErr, camera.name, "image_width",
                "camera is " + std::to_string(camera.image_width) + " px wide, the renderer " +
                    std::to_string(opt_.width));
  if (camera.image_height != opt_.height)
    throw Error(ExitCode::kDataErr, camera.name, "image_height",
                "camera is " + std::to_string(camera.image_height) + " px high, the renderer " +
                    std::to_string(opt_.height));
  if (!camera.world2sensor.allFinite() || !camera.intrinsic.allFinite() || !(camera.intrinsic(0, 0) > 0) ||
      !(camera.intrinsic(1, 1) > 0))
    throw Error(ExitCode::kDataErr, camera.name, "world2cam/intrinsic", "not a finite camera");

  const Impl& im = *impl_;
  const View view = View::from_sensor(camera, opt_.near_plane);
  if (!finite(view.eye) || !view.K_inv.allFinite())
    throw Error(ExitCode::kDataErr, camera.name, "world2cam/intrinsic",
                "camera position or intrinsic out of range");
  const render_detail::Lighting light = render_detail::lighting_from_sky(frame.sky);
  const int W = view.W, H = view.H;
  img.create(H, W, CV_8UC3);  // reuses img's buffer when it already has this size and type
  // Per-thread scratch memory, reused between calls (no page faults for the
  // z-buffer on every view); never shared between threads.
  thread_local Scratch s;
  thread_local std::vector<V3> cam;
  thread_local std::vector<float> zbuf;
  thread_local std::vector<LocalFace> local;
  thread_local std::vector<WorldFace> faces;

  // --- 1. background: sky above the horizon, far ground plane below ---
  // The ground plane z = gz (the ego origin is at ground level, §2.1), in camera
  // coordinates n.p = d; its inverse depth is affine in the pixel.
  double mount_z = camera.sensor2ego(2, 3);
  if (!(mount_z > 0.2 && mount_z < 20.0)) mount_z = 1.6;  // bench2drive-format.md §3: cameras at z = 1.6
  const double gz = view.eye.z() - mount_z;
  const V3 n_ground = view.R * V3::UnitZ();
  const double d_ground = gz + n_ground.dot(view.t);
  const Eigen::Vector3d gp =
      d_ground < -1e-6 ? view.inverse_depth_plane(n_ground, d_ground) : Eigen::Vector3d::Zero();
  const Px far_ground = render_detail::to_px(light.far_ground);
  // Ground pixels of row y: iz(x) > 0 with iz affine in x, so one interval
  // touching an image edge (or empty / the whole row). Found exactly by bisection.
  auto ground_span = [&](int y) {
    const double base = gp.y() * (y + 0.5) + gp.z();
    auto is_ground = [&](int x) { return gp.x() * (x + 0.5) + base > 1e-9; };
    const bool left = is_ground(0), right = is_ground(W - 1);
    if (left == right) return left ? std::pair{0, W} : std::pair{0, 0};
    int lo = 0, hi = W - 1;  // is_ground(lo) == left, is_ground(hi) == right
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      (is_ground(mid) == left ? lo : hi) = mid;
    }
    return left ? std::pair{0, hi} : std::pair{hi, W};
  };
  thread_local std::vector<std::pair<int, int>> spans;
  spans.resize(static_cast<std::size_t>(H));
  for (int y = 0; y < H; ++y) {
    const auto span = ground_span(y);
    spans[static_cast<std::size_t>(y)] = span;
    const V3 dir_c = view.K_inv * V3(W / 2.0, y + 0.5, 1.0);
    const V3 dir_w = view.R.transpose() * dir_c;
    const Px sky = render_detail::to_px(render_detail::sky_colour(light, dir_w.z() / dir_w.norm()));
    auto* row = img.ptr<std::uint8_t>(y);
    fill_row(row, 0, span.first, sky);
    fill_row(row, span.first, span.second, far_ground);
    fill_row(row, span.second, W, sky);
  }

  // --- 2. ground patches, markings, contact shadows (painter's order) ---
  const float gshade = light.ground_shade();
  for (const auto& g : im.ground) {
    if (!view.sphere_visible(g.centre, g.radius)) continue;
    cam.resize(g.outline.size());
    for (std::size_t i = 0; i < g.outline.size(); ++i) cam[i] = view.to_cam(g.outline[i]);
    if (!render_detail::clip_and_project(view, s, cam.data(), static_cast<int>(cam.size()))) continue;
    fill_flat(img, view, s, render_detail::to_px(g.colour * gshade));
  }
  const double maxd = opt_.max_distance;
  const double fx = view.K(0, 0), fy = view.K(1, 1);
  thread_local std::vector<int> nearby;
  im.marking_grid.query(view.eye.x(), view.eye.y(), maxd, nearby);
  for (int mi : nearby) {
    const PreparedMarking& m = im.markings[static_cast<std::size_t>(mi)];
    const double dist = (m.centre - view.eye).norm();
    if (dist - m.radius > maxd || !view.sphere_visible(m.centre, m.radius)) continue;
    const V3 ca = view.to_cam(m.a), cb = view.to_cam(m.b);
    const V3 lc = view.R * m.lateral;
    // Keep at least kMinMarkingPx half width on screen (thin lines far away or
    // seen at grazing angles would otherwise break up), up to 6x the true width.
    auto half_width = [&](const V3& p) {
      if (p.z() <= opt_.near_plane) return m.half_width;
      const double du = fx * (lc.x() / p.z() - p.x() * lc.z() / (p.z() * p.z()));
      const double dv = fy * (lc.y() / p.z() - p.y() * lc.z() / (p.z() * p.z()));
      const double ppm = std::hypot(du, dv);
      return std::clamp(kMinMarkingPx / std::max(ppm, 1e-9), m.half_width, 6.0 * m.half_width);
    };
    const double ha = half_width(ca), hb = half_width(cb);
    const V3 quad[4] = {ca - lc * ha, cb - lc * hb, cb + lc * hb, ca + lc * ha};
    if (!render_detail::clip_and_project(view, s, quad, 4)) continue;
    fill_flat(img, view, s, render_detail::to_px(m.colour * gshade));
  }
  const int shadow_k = std::clamp(static_cast<int>(light.shadow * 256.0), 0, 256);
  for (const auto& a : frame.actors) {
    if (!finite(a.center) || !finite(a.extent) || !std::isfinite(a.yaw_deg)) continue;
    const double r = a.extent.cwiseAbs().norm() + 0.3;
    if ((a.center - view.eye).norm() - r > maxd || !view.sphere_visible(a.center, r)) continue;
    const double margin = a.kind == ActorKind::kWalker || a.kind == ActorKind::kCone ? 0.05 : 0.12;
    const double ex = std::abs(a.extent.x()) + margin, ey = std::abs(a.extent.y()) + margin;
    const Eigen::Matrix3d rot = yaw_matrix(a.yaw_deg);
    const V3 base = a.center - V3(0, 0, std::abs(a.extent.z()) - 0.015);
    V3 quad[4] = {V3(-ex, -ey, 0), V3(ex, -ey, 0), V3(ex, ey, 0), V3(-ex, ey, 0)};
    for (auto& q : quad) q = view.to_cam(rot * q + base);
    if (!render_detail::clip_and_project(view, s, quad, 4)) continue;
    fill_darken(img, view, s, shadow_k);
  }

  // --- 3. distance fog / haze over the ground (per-pixel ground distance) ---
  if (d_ground < -1e-6) {
    // Fog weight (0..256) by 1/distance: index = (1/distance) * (kLut - 1), distance >= 1 m.
    constexpr int kLut = 8192;
    thread_local std::vector<std::uint16_t> lut_cache;
    thread_local double lut_k = -1.0;  // the fog_k the cached table is for
    if (lut_cache.size() != kLut || lut_k != light.fog_k) {
      lut_cache.resize(kLut);
      for (int i = 0; i < kLut; ++i) {
        const double inv_dist = static_cast<double>(i) / (kLut - 1);
        const double f = inv_dist > 0 ? 1.0 - std::exp(-light.fog_k / inv_dist) : 1.0;
        lut_cache[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(std::lround(f * 256.0));
      }
      lut_k = light.fog_k;
    }
    const std::uint16_t* lut = lut_cache.data();
    auto weight = [&](int x, int y) {
      const double xn = view.K_inv(0, 0) * (x + 0.5) + view.K_inv(0, 1) * (y + 0.5) + view.K_inv(0, 2);
      const double yn = view.K_inv(1, 1) * (y + 0.5) + view.K_inv(1, 2);
      const double iz = gp.x() * (x + 0.5) + gp.y() * (y + 0.5) + gp.z();
      const double inv_dist = std::clamp(iz / std::sqrt(1.0 + xn * xn + yn * yn), 0.0, 1.0);
      return static_cast<int>(lut[static_cast<int>(inv_dist * (kLut - 1))]) << 8;  // 8.8 fixed point
    };
    const int hb = to_u8_int(light.haze.b), hg = to_u8_int(light.haze.g), hr = to_u8_int(light.haze.r);
    constexpr int kBlock = 16;  // the weight is smooth along a row: sample every 16 px, interpolate
    for (int y = 0; y < H; ++y) {
      const auto [x0, x1] = spans[static_cast<std::size_t>(y)];
      auto* row = img.ptr<std::uint8_t>(y);
      int w_next = x0 < x1 ? weight(x0, y) : 0;
      for (int bx = x0; bx < x1; bx += kBlock) {
        // Samples at bx and at the next block start (or the last pixel), shared between blocks.
        const int ex = std::min(x1, bx + kBlock);
        const int w0 = w_next;
        const int last = ex < x1 ? ex : x1 - 1;
        const int w1 = weight(last, y);
        w_next = w1;
        const int n = last - bx;
        const int step = n > 0 ? (w1 - w0) / n : 0;
        int w88 = w0;
        for (int x = bx; x < ex; ++x, w88 += step) {
          const int w = w88 >> 8;
          std::uint8_t* p = row + 3 * x;
          p[0] = static_cast<std::uint8_t>((p[0] * (256 - w) + hb * w + 128) >> 8);
          p[1] = static_cast<std::uint8_t>((p[1] * (256 - w) + hg * w + 128) >> 8);
          p[2] = static_cast<std::uint8_t>((p[2] * (256 - w) + hr * w + 128) >> 8);
        }
      }
    }
  }

  // --- 4. actors, traffic lights, stop signs (z-buffer) ---
  zbuf.assign(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), 0.0f);
  Target target{img, zbuf};
  for (const auto& a : frame.actors) {
    if (!finite(a.center) || !finite(a.extent) || !std::isfinite(a.yaw_deg)) continue;
    const double r = a.extent.cwiseAbs().norm() + 0.1;
    if ((a.center - view.eye).norm() - r > maxd || !view.sphere_visible(a.center, r)) continue;
    local.clear();
    faces.clear();
    render_detail::build_actor_model(a, std::isfinite(frame.time_s) ? frame.time_s : 0.0, local);
    to_world(local, yaw_matrix(a.yaw_deg), a.center, faces);
    for (const auto& f : faces) draw_face(target, view, s, light, f, cam);
  }
  for (const auto& tl : frame.lights) {
    if (!finite(tl.position) || !std::isfinite(tl.yaw_deg)) continue;
    const double gz_light = im.ground_height_at(tl.position.x(), tl.position.y(), tl.position.z() - 0.6);
    const double pole = std::min(0.0, gz_light - tl.position.z());
    const V3 centre = tl.position + V3(0, 0, pole / 2.0);
    const double r = 0.8 - pole / 2.0;
    const double dist = (tl.position - view.eye).norm();
    if (dist - r > maxd || !view.sphere_visible(centre, r)) continue;
    local.clear();
    faces.clear();
    render_detail::build_traffic_light_model(tl, pole, std::max(dist, 0.0) / fx, local);
    to_world(local, yaw_matrix(tl.yaw_deg), tl.position, faces);
    for (const auto& f : faces) draw_face(target, view, s, light, f, cam);
  }
  for (const auto& sg : im.signs) {
    if ((sg.anchor - view.eye).norm() - sg.radius > maxd || !view.sphere_visible(sg.anchor, sg.radius))
      continue;
    for (const auto& f : sg.faces) draw_face(target, view, s, light, f, cam);
  }
}

std::string SceneRenderer::encode_jpeg(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw Error(ExitCode::kSoftware, "", "image", "encode_jpeg expects a non-empty 8-bit BGR image");
  thread_local image::JpegCodec codec;  // one per thread: encode_jpeg stays thread-safe
  // TurboJPEG's default DCT (the fast one below quality 96), as every clip
  // written so far: the bytes of the synthetic worlds stay the same.
  return codec.encode(bgr, {image::PixelOrder::kBgr, opt_.jpeg_quality, true});
}

}  // namespace dmoe::synth
