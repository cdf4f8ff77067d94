#include "dmoe/audit/pictures.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "dmoe/core/error.h"
#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/image/image_file.h"
#include "dmoe/labels/camera_label.h"

namespace dmoe::audit {
namespace {

using dataset::Vec2;
using dataset::Vec3;

constexpr double kPi = 3.14159265358979323846;
constexpr double kLaneWidth =
    3.5;  // drawn road strip per centre line, metres (rules_v1 camera.lane.lane_width)

// A mark's view is drawn unless it names no camera, NULL or the front view (always an input).
bool draws_view(const std::string& camera) {
  return !camera.empty() && camera != labels::kNullLabel &&
         camera != dataset::camera_sensor(dataset::Camera::kFront);
}

struct EgoView {
  dataset::Mat4 w2e;
  double scale;  // px per metre
  int size;
  cv::Point2d px(const Vec3& world) const { return from_ego(dataset::transform_point(w2e, world)); }
  cv::Point2d from_ego(const Vec3& e) const {
    return {size / 2.0 + e.y() * scale, size / 2.0 - e.x() * scale};
  }
};

cv::Scalar box_colour(const dataset::BoundingBox& b) {
  using dataset::BoxClass;
  switch (b.cls) {
    case BoxClass::kEgoVehicle:
      return {255, 255, 255};
    case BoxClass::kWalker:
      return {80, 200, 80};
    case BoxClass::kTrafficLight:
      return {0, 220, 220};
    case BoxClass::kTrafficSign:
      return {0, 200, 255};
    case BoxClass::kVehicle:
      break;
  }
  if (dataset::is_emergency_vehicle(b.type_id)) return {0, 60, 255};
  if (b.is_static_vehicle() || b.type_id.rfind("static.", 0) == 0) return {150, 150, 150};
  return {230, 140, 50};
}

std::vector<cv::Point> box_outline(const EgoView& v, const dataset::BoundingBox& b) {
  const double yaw = b.rotation.z() * kPi / 180.0;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double ex = std::max(b.extent.x(), 0.25), ey = std::max(b.extent.y(), 0.25);
  std::vector<cv::Point> out;
  for (const auto& [dx, dy] : {std::pair{ex, ey}, {ex, -ey}, {-ex, -ey}, {-ex, ey}}) {
    const Vec3 w(b.center.x() + c * dx - s * dy, b.center.y() + s * dx + c * dy, b.center.z());
    const cv::Point2d p = v.px(w);
    out.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  }
  return out;
}

// Camera position (ego frame), yaw (rad, + right) and FOV (deg) of a sensor name.
bool camera_pose(const dataset::AnnoFrame& f, const std::string& name, Vec3& pos, double& yaw, double& fov) {
  const auto id = dataset::camera_from_sensor(name);
  if (!id) return false;
  const dataset::CameraMount& m = dataset::camera_mount(*id);
  pos = Vec3(m.x, m.y, m.z);
  yaw = m.yaw_deg * kPi / 180.0;
  fov = m.fov_deg;
  const dataset::Sensor* s = f.find_sensor(name);
  if (s && s->kind == dataset::SensorKind::kCamera && !s->sensor2ego.isIdentity()) {
    pos = s->sensor2ego.block<3, 1>(0, 3);
    const Vec3 fwd = s->sensor2ego.block<3, 1>(0, 0);
    yaw = std::atan2(fwd.y(), fwd.x());
    if (s->fov > 0) fov = s->fov;
  }
  return true;
}

void put_text(cv::Mat& img, const std::string& text, cv::Point at, const cv::Scalar& colour,
              double scale = 0.45) {
  cv::putText(img, text, at + cv::Point(1, 1), cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 2, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Scalar mark_colour(const std::string& source) {
  if (source == "labels") return {0, 140, 255};
  if (source == "against") return {255, 230, 0};
  if (source == "truth") return {255, 0, 255};
  return {0, 255, 0};
}

BevMap::BevMap(const dataset::HdMap& map) {
  for (const dataset::Road& r : map.roads)
    for (const dataset::Lane& l : r.lanes)
      for (const dataset::LaneSegment& s : l.segments) {
        if (!s.is_center() || s.points.size() < 2) continue;
        Line line{{}, 1e300, 1e300, -1e300, -1e300, false};
        for (std::size_t i = 0; i < s.points.size(); ++i) {
          const Vec2 p(s.points[i].x, s.points[i].y);
          const bool last = i + 1 == s.points.size();
          if (!line.points.empty() && !last && (p - line.points.back()).norm() < 1.0) continue;
          line.points.push_back(p);
          line.min_x = std::min(line.min_x, p.x());
          line.min_y = std::min(line.min_y, p.y());
          line.max_x = std::max(line.max_x, p.x());
          line.max_y = std::max(line.max_y, p.y());
          if (i < s.is_junction.size() && s.is_junction[i]) line.junction = true;
        }
        if (line.points.size() >= 2) lines_.push_back(std::move(line));
      }
}

cv::Mat draw_bev(const dataset::AnnoFrame& frame, const std::vector<Vec3>& future, const BevMap* map,
                 const std::vector<ViewMark>& marks, const BevOptions& o, const std::string& caption) {
  const int W = o.pixels;
  cv::Mat img(W, W, CV_8UC3, cv::Scalar(34, 30, 28));
  if (frame.boxes.empty()) {
    put_text(img, "no ego box", {10, 20}, {255, 255, 255});
    return img;
  }
  const dataset::BoundingBox& ego = frame.ego();
  EgoView v{dataset::world_to_ego_matrix(ego), W / (2.0 * o.range_m), W};
  const double ex = ego.location.x(), ey = ego.location.y(), R = o.range_m * 1.5;

  // Roads: a lane-wide strip per centre line, then the centre line.
  if (map) {
    std::vector<std::pair<std::vector<cv::Point>, bool>> polys;
    for (const BevMap::Line& l : map->lines()) {
      if (l.max_x < ex - R || l.min_x > ex + R || l.max_y < ey - R || l.min_y > ey + R) continue;
      std::vector<cv::Point> pts;
      for (const Vec2& p : l.points) {
        const cv::Point2d q = v.px(Vec3(p.x(), p.y(), ego.location.z()));
        pts.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
      }
      polys.emplace_back(std::move(pts), l.junction);
    }
    const int strip = std::max(1, static_cast<int>(std::lround(kLaneWidth * v.scale)));
    for (const auto& [pts, junction] : polys)
      cv::polylines(img, pts, false, junction ? cv::Scalar(78, 70, 66) : cv::Scalar(70, 66, 62), strip,
                    cv::LINE_AA);
    for (const auto& [pts, junction] : polys)
      cv::polylines(img, pts, false, junction ? cv::Scalar(120, 150, 170) : cv::Scalar(150, 150, 150), 1,
                    cv::LINE_AA);
  } else {
    put_text(img, "no HD map", {10, W - 12}, {180, 180, 180}, 0.4);
  }

  // Field-of-view wedges of the marked cameras.
  for (std::size_t n = 0; n < marks.size(); ++n) {
    if (!draws_view(marks[n].camera)) continue;
    Vec3 pos;
    double yaw = 0, fov = 0;
    if (!camera_pose(frame, marks[n].camera, pos, yaw, fov)) continue;
    const double L = o.range_m * 1.2, half = fov * kPi / 360.0;
    std::vector<cv::Point> wedge;
    const cv::Point2d c = v.from_ego(pos);
    wedge.emplace_back(static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y)));
    for (int k = 0; k <= 16; ++k) {
      const double a = yaw - half + 2 * half * k / 16.0;
      const cv::Point2d q = v.from_ego(Vec3(pos.x() + L * std::cos(a), pos.y() + L * std::sin(a), 0));
      wedge.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
    }
    cv::Mat overlay = img.clone();
    cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{wedge}, mark_colour(marks[n].source));
    cv::addWeighted(overlay, 0.22, img, 0.78, 0, img);
    cv::polylines(img, wedge, true, mark_colour(marks[n].source), 1 + (n == 0 ? 1 : 0), cv::LINE_AA);
  }

  // Boxes (the ego last, on top).
  for (std::size_t i = frame.boxes.size(); i-- > 0;) {
    const dataset::BoundingBox& b = frame.boxes[i];
    if (i != 0 && std::hypot(b.location.x() - ex, b.location.y() - ey) > R) continue;
    if (b.cls == dataset::BoxClass::kTrafficLight) {
      const cv::Point2d p = v.px(b.location);
      cv::Scalar c = {160, 160, 160};
      if (b.light == dataset::TrafficLightState::kRed) c = {40, 40, 230};
      if (b.light == dataset::TrafficLightState::kYellow) c = {0, 210, 240};
      if (b.light == dataset::TrafficLightState::kGreen) c = {60, 210, 60};
      cv::circle(img, p, 4, c, cv::FILLED, cv::LINE_AA);
      continue;
    }
    const std::vector<cv::Point> poly = box_outline(v, b);
    const cv::Scalar col = box_colour(b);
    if (i == 0)
      cv::fillConvexPoly(img, poly, col, cv::LINE_AA);
    else
      cv::polylines(img, poly, true, col, 2, cv::LINE_AA);
  }

  // Ego future.
  std::vector<cv::Point> path;
  path.emplace_back(static_cast<int>(std::lround(v.px(ego.location).x)),
                    static_cast<int>(std::lround(v.px(ego.location).y)));
  for (const Vec3& p : future) {
    const cv::Point2d q = v.px(p);
    path.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
  }
  if (path.size() > 1) cv::polylines(img, path, false, {120, 255, 160}, 2, cv::LINE_AA);
  for (std::size_t i = 10; i < path.size(); i += 10)
    cv::circle(img, path[i], 3, {120, 255, 160}, cv::FILLED, cv::LINE_AA);

  put_text(img, caption, {8, 18}, {255, 255, 255});
  int y = 38;
  for (std::size_t n = 0; n < marks.size(); ++n, y += 18)
    put_text(img, marks[n].source + ": " + marks[n].camera, {8, y}, mark_colour(marks[n].source));
  put_text(img, std::to_string(static_cast<int>(o.range_m)) + " m", {W - 52, W - 12}, {200, 200, 200}, 0.4);
  return img;
}

cv::Mat contact_sheet(const dataset::Clip& clip, long long frame_number, const std::vector<ViewMark>& marks,
                      int tile_width, const std::string& caption) {
  using dataset::Camera;
  const int tw = tile_width, th = tile_width * 9 / 16, bar = 26;
  // nuScenes' grid: front row FL F FR, back row BL B BR.
  const Camera order[2][3] = {{Camera::kFrontLeft, Camera::kFront, Camera::kFrontRight},
                              {Camera::kBackLeft, Camera::kBack, Camera::kBackRight}};
  cv::Mat sheet(2 * th + bar, 3 * tw, CV_8UC3, cv::Scalar(20, 20, 20));
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) {
      const Camera cam = order[r][c];
      cv::Mat tile = sheet(cv::Rect(c * tw, r * th, tw, th));
      const std::string path = clip.camera_image(frame_number, cam).string();
      cv::Mat img;
      try {
        img = image::read_image(path);
      } catch (const Error&) {  // missing or unreadable: drawn as such
      }
      if (img.empty()) {
        tile.setTo(cv::Scalar(90, 90, 90));
        put_text(tile, "missing image", {10, th / 2}, {255, 255, 255});
      } else {
        cv::resize(img, tile, tile.size(), 0, 0, cv::INTER_AREA);
      }
      const std::string name = dataset::camera_sensor(cam);
      put_text(tile, name, {6, 16}, {255, 255, 255}, 0.42);
      for (std::size_t n = 0; n < marks.size(); ++n) {
        if (marks[n].camera != name || !draws_view(name)) continue;
        const int inset = 2 + static_cast<int>(n) * 6;
        cv::rectangle(tile, cv::Rect(inset, inset, tw - 2 * inset, th - 2 * inset),
                      mark_colour(marks[n].source), 4);
        put_text(tile, marks[n].source, {tw - 80, 18 + static_cast<int>(n) * 16},
                 mark_colour(marks[n].source), 0.42);
      }
    }
  cv::Mat b = sheet(cv::Rect(0, 2 * th, 3 * tw, bar));
  put_text(b, caption, {6, 18}, {255, 255, 255}, 0.45);
  int x = std::min(3 * tw - 10, 6 + static_cast<int>(caption.size()) * 9 + 12);
  for (std::size_t n = 0; n < marks.size(); ++n) {
    const std::string t = marks[n].source + ": " + marks[n].camera;
    put_text(b, t, {x, 18}, mark_colour(marks[n].source), 0.45);
    x += static_cast<int>(t.size()) * 9 + 14;
  }
  return sheet;
}

}  // namespace dmoe::audit
