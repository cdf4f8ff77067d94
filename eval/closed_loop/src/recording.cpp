#include "dmoe/closed_loop/recording.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "dmoe/core/gzip.h"
#include "dmoe/core/py_json.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/image/png.h"

namespace dmoe::closed_loop {
namespace {

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

const char* class_name(synth::ActorClass c) {
  switch (c) {
    case synth::ActorClass::kVehicle:
      return "vehicle";
    case synth::ActorClass::kStaticVehicle:
      return "static_vehicle";
    case synth::ActorClass::kWalker:
      return "walker";
    case synth::ActorClass::kProp:
      return "prop";
  }
  return "?";
}

std::string json_str(std::string_view s) {
  std::string out;
  append_py_string(out, s);
  return out;
}

}  // namespace

ReplayWriter::ReplayWriter(const RouteSpec& r, const std::string& agent, const synth::World& w) {
  text_ = fmt::format(
      "{{\"format\": \"dmoe-closed-loop-replay\", \"version\": 1, \"route_id\": {}, \"agent\": {}, "
      "\"town\": {}, \"scenario\": {}, \"seed\": {}, \"weather_id\": {}, \"dt\": 0.05, \"actors\": [",
      json_str(r.record_id()), json_str(agent), json_str(r.clip.town), json_str(r.clip.scenario), r.clip.seed,
      r.clip.weather_id);
  for (std::size_t i = 0; i < w.actors().size(); ++i) {
    const synth::Actor& a = w.actors()[i];
    text_ += fmt::format(
        "{}{{\"id\": {}, \"class\": \"{}\", \"type_id\": {}, \"extent\": [{:.3f}, {:.3f}, {:.3f}], "
        "\"pose\": [{:.3f}, {:.3f}, {:.2f}]}}",
        i ? ", " : "", a.id, class_name(a.cls), json_str(a.type_id), a.extent.x(), a.extent.y(), a.extent.z(),
        a.pos.x(), a.pos.y(), deg(a.yaw));
  }
  text_ += "]}\n";
}

void ReplayWriter::tick(int tick, const synth::World& w, const Control& c) {
  const synth::Actor& e = w.ego();
  text_ += fmt::format(
      "{{\"tick\": {}, \"ego\": [{:.3f}, {:.3f}, {:.2f}, {:.3f}], \"control\": [{:.4f}, {:.4f}, {:.4f}], "
      "\"actors\": [",
      tick, e.pos.x(), e.pos.y(), deg(e.yaw), e.speed, c.steer, c.throttle, c.brake);
  bool first = true;
  for (std::size_t i = 1; i < w.actors().size(); ++i) {
    const synth::Actor& a = w.actors()[i];
    if (!a.alive || a.agent < 0) continue;
    text_ += fmt::format("{}[{}, {:.3f}, {:.3f}, {:.2f}, {:.3f}]", first ? "" : ", ", a.id, a.pos.x(),
                         a.pos.y(), deg(a.yaw), a.speed);
    first = false;
  }
  text_ += "]}\n";
}

std::string ReplayWriter::finish(const RouteOutcome& o) const {
  std::string t = text_;
  for (const InfractionEvent& e : o.events)
    t += fmt::format("{{\"infraction\": \"{}\", \"tick\": {}, \"message\": {}}}\n",
                     eval::infraction_key(e.kind), e.tick, json_str(e.message));
  t += fmt::format("{{\"status\": {}, \"score_route\": {}, \"score_penalty\": {}, \"score_composed\": {}}}\n",
                   json_str(o.status), o.score_route, o.score_penalty, o.score_composed);
  return gzip_compress(t, 6);
}

void ContactSheet::add(int tick, const cv::Mat& front, const dataset::Sensor& camera,
                       const std::optional<std::vector<Vec2>>& trajectory, const Vec2& gps, double compass,
                       double ground_z) {
  cv::Mat img = front.clone();
  if (trajectory && !trajectory->empty()) {
    std::vector<cv::Point> pts;
    for (const Vec2& p : *trajectory) {
      const Vec2 w = dataset::ego_to_world_2d(p, gps, compass);
      const auto ip = dataset::project_world_point(camera, dataset::Vec3(w.x(), w.y(), ground_z), 0.5);
      if (!ip) continue;
      pts.emplace_back(static_cast<int>(std::lround(ip->uv.x())), static_cast<int>(std::lround(ip->uv.y())));
    }
    if (pts.size() >= 2) cv::polylines(img, pts, false, cv::Scalar(0, 255, 0), 2, cv::LINE_AA);
    for (const cv::Point& p : pts) cv::circle(img, p, 3, cv::Scalar(0, 200, 255), cv::FILLED, cv::LINE_AA);
  }
  cv::Mat tile;
  cv::resize(img, tile, cv::Size(), c_.sheet_scale, c_.sheet_scale, cv::INTER_AREA);
  cv::putText(tile, fmt::format("t={} ({:.1f}s)", tick, tick * 0.05), cv::Point(4, 14),
              cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  tiles_.push_back(std::move(tile));
}

std::string ContactSheet::png() const {
  if (tiles_.empty()) return {};
  std::vector<const cv::Mat*> pick;
  const std::size_t n = std::min<std::size_t>(tiles_.size(), static_cast<std::size_t>(c_.sheet_max_frames));
  for (std::size_t i = 0; i < n; ++i) pick.push_back(&tiles_[n == 1 ? 0 : i * (tiles_.size() - 1) / (n - 1)]);
  const int cols = std::min<int>(c_.sheet_columns, static_cast<int>(pick.size()));
  const int rows = (static_cast<int>(pick.size()) + cols - 1) / cols;
  const int tw = pick[0]->cols, th = pick[0]->rows;
  cv::Mat sheet(rows * th, cols * tw, CV_8UC3, cv::Scalar(32, 32, 32));
  for (std::size_t i = 0; i < pick.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    pick[i]->copyTo(sheet(cv::Rect(c * tw, r * th, tw, th)));
  }
  return image::encode_png(sheet);
}

}  // namespace dmoe::closed_loop
