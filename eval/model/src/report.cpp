#include "dmoe/eval_model/report.h"

#include <fmt/format.h>

#include <cmath>
#include <initializer_list>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "dmoe/core/base64.h"
#include "dmoe/core/markup.h"
#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/eval_model/collision.h"
#include "dmoe/image/jpeg_codec.h"
#include "dmoe/image/png.h"

namespace dmoe::eval_model {

namespace {

constexpr const char* kViewNames[5] = {"FL", "FR", "B", "BL", "BR"};
const cv::Scalar kTruth(60, 180, 60), kPred(40, 40, 230), kChosen(60, 200, 60), kLabel(0, 215, 255);

// BEV geometry: x forward up, y right; 8 px/m, 50 m x 50 m, the ego 15 m above the bottom.
constexpr int kBevSize = 400;
constexpr double kPxPerM = 8.0, kEgoBelowTop = 35.0;
cv::Point bev_px(double x, double y) {
  return {static_cast<int>(std::lround(kBevSize / 2.0 + y * kPxPerM)),
          static_cast<int>(std::lround((kEgoBelowTop - x) * kPxPerM))};
}

void draw_box(cv::Mat& img, const OrientedBox& b, const cv::Scalar& colour, int thickness) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  std::vector<cv::Point> pts;
  for (const auto& [l, w] : {std::pair{1, 1}, {1, -1}, {-1, -1}, {-1, 1}}) {
    const double lx = l * b.half_length, ly = w * b.half_width;
    pts.push_back(bev_px(b.x + c * lx - s * ly, b.y + s * lx + c * ly));
  }
  cv::polylines(img, pts, true, colour, thickness, cv::LINE_AA);
}

std::vector<cv::Point> bev_line(const std::vector<float>& t) {
  std::vector<cv::Point> p;
  for (std::size_t i = 0; i + 1 < t.size(); i += 2) p.push_back(bev_px(t[i], t[i + 1]));
  return p;
}

std::string data_uri(const std::string& png) { return "data:image/png;base64," + base64_encode(png); }

// j[a][b]... or null where a level is missing (a Drive-pi0 report has no routers).
const Json& at(const Json& j, std::initializer_list<const char*> path) {
  static const Json kNull;
  const Json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return kNull;
    p = &(*p)[k];
  }
  return *p;
}

std::string num(const Json& v, int digits = 3) {
  if (!v.is_number()) return "–";
  return fmt::format("{:.{}f}", v.get<double>(), digits);
}

}  // namespace

std::string draw_bev(const FramePicture& f) {
  cv::Mat img(kBevSize, kBevSize, CV_8UC3, cv::Scalar(250, 250, 250));
  for (int m = -25; m <= 25; m += 5) {  // 5 m grid
    cv::line(img, bev_px(-15, m), bev_px(35, m), cv::Scalar(230, 230, 230));
    cv::line(img, bev_px(m + 10, -25), bev_px(m + 10, 25), cv::Scalar(230, 230, 230));
  }
  const auto h = static_cast<std::size_t>(f.horizon);
  for (std::size_t k = 0; k < f.box_count; ++k) {
    std::vector<cv::Point> trail;
    for (std::size_t s = 0; s < h; ++s) {
      const float* b = f.boxes.data() + (k * h + s) * kBoxFields;
      if (b[5] <= 0.5f) continue;
      trail.push_back(bev_px(b[0], b[1]));
      if (s == 0) draw_box(img, {b[0], b[1], b[2], b[3], b[4]}, cv::Scalar(90, 90, 90), 1);
    }
    cv::polylines(img, trail, false, cv::Scalar(170, 170, 170), 1, cv::LINE_AA);
  }
  const std::vector<double> yaw = trajectory_headings(f.pred);
  for (std::size_t s = 0; s < yaw.size(); ++s) {
    const bool hit = s < f.collisions.size() && f.collisions[s];
    if (s % 5 != 0 && !hit) continue;
    draw_box(img, {f.pred[2 * s], f.pred[2 * s + 1], f.ego_half_length, f.ego_half_width, yaw[s]},
             hit ? cv::Scalar(0, 0, 255) : cv::Scalar(200, 170, 170), hit ? 2 : 1);
  }
  draw_box(img, {0, 0, f.ego_half_length, f.ego_half_width, 0}, cv::Scalar(0, 0, 0), 2);
  cv::polylines(img, bev_line(f.truth), false, kTruth, 2, cv::LINE_AA);
  cv::polylines(img, bev_line(f.pred), false, kPred, 2, cv::LINE_AA);
  cv::putText(img, "true", {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kTruth, 1, cv::LINE_AA);
  cv::putText(img, "predicted", {60, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kPred, 1, cv::LINE_AA);
  return image::encode_png(img);
}

std::string draw_cameras(const FramePicture& f) {
  image::JpegCodec codec;
  cv::Mat front = f.front_jpeg.empty() ? cv::Mat(225, 400, CV_8UC3, cv::Scalar(0, 0, 0))
                                       : codec.decode(f.front_jpeg, f.key + "/rgb_front.jpg").clone();
  // Too small to draw on (shards built with --resize): enlarge first.
  if (front.cols < 400)
    cv::resize(front, front, {400, front.rows * 400 / std::max(front.cols, 1)}, 0, 0, cv::INTER_LINEAR);
  // Ground points (z = 0 at the ego origin) through the rig's front camera at the
  // native 1600x900, then scaled to the picture (any resize of the shards).
  const dataset::Sensor cam =
      dataset::make_camera_sensor(dataset::camera_mount(dataset::Camera::kFront), dataset::Mat4::Identity());
  const double sx = front.cols / static_cast<double>(cam.image_width);
  const double sy = front.rows / static_cast<double>(cam.image_height);
  const auto project = [&](const std::vector<float>& t) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i + 1 < t.size(); i += 2) {
      const auto p = dataset::project_world_point(cam, dataset::Vec3(t[i], t[i + 1], 0.0), 1.0);
      if (!p) continue;
      pts.emplace_back(static_cast<int>(std::lround(p->uv.x() * sx)),
                       static_cast<int>(std::lround(p->uv.y() * sy)));
    }
    return pts;
  };
  cv::polylines(front, project(f.truth), false, kTruth, 2, cv::LINE_AA);
  cv::polylines(front, project(f.pred), false, kPred, 2, cv::LINE_AA);
  cv::putText(front, "CAM_FRONT", {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  // The five candidates below, each a fifth of the width.
  const int tw = front.cols / 5, th = std::max(1, tw * front.rows / std::max(front.cols, 1));
  cv::Mat strip(th + 18, front.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int c = 0; c < 5; ++c) {
    const std::string& jpeg = f.candidate_jpegs[static_cast<std::size_t>(c)];
    cv::Mat t = jpeg.empty() ? cv::Mat(th, tw, CV_8UC3, cv::Scalar(0, 0, 0))
                             : codec.decode(jpeg, f.key).clone();  // the codec reuses its buffer
    cv::resize(t, t, {tw, th}, 0, 0, cv::INTER_AREA);
    t.copyTo(strip(cv::Rect(c * tw, 18, tw, th)));
    if (c == f.gt_view) cv::rectangle(strip, cv::Rect(c * tw + 1, 19, tw - 2, th - 2), kLabel, 2);
    if (c == f.view) cv::rectangle(strip, cv::Rect(c * tw + 4, 22, tw - 8, th - 8), kChosen, 3);
    const std::string name =
        std::string(kViewNames[c]) + (c == f.view ? " router" : "") + (c == f.gt_view ? " label" : "");
    cv::putText(strip, name, {c * tw + 3, 13}, cv::FONT_HERSHEY_SIMPLEX, 0.3, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  cv::Mat out;
  cv::vconcat(front, strip, out);
  return image::encode_png(out);
}

std::string open_loop_table(const Json& r) {
  std::ostringstream o;
  const Json& t = r["trajectory"];
  const Json& c = r["collision"];
  const Json& ro = r["routers"];
  o << "| metric | value |\n| --- | --- |\n";
  o << "| samples | " << r["samples"] << " |\n";
  o << "| ADE / FDE (" << t["units"].get<std::string>() << ") | " << num(t["ade"]) << " / " << num(t["fde"])
    << " |\n";
  for (const char* s : {"1s", "2s", "3s"})
    o << "| L2@" << s << " UniAD / VAD | " << num(t["l2"]["uniad"][s]) << " / " << num(t["l2"]["vad"][s])
      << " |\n";
  o << "| upstream l1 / l2 (mse) | " << num(t["l1"]) << " / " << num(t["l2_mse"]) << " |\n";
  std::string acc;
  for (const auto& [k, v] : t["acc_thres"].items()) acc += (acc.empty() ? "" : " / ") + num(v);
  o << "| acc thres 0.05/0.1/0.2/0.3/0.5 | " << acc << " |\n";
  o << "| collision rate (pred / true) | " << num(c["rate"], 4) << " / " << num(c["gt_rate"], 4) << " |\n";
  for (const char* router : {"camera", "skill"})
    o << "| " << router << " router acc / macro F1 | " << num(at(ro, {router, "accuracy"})) << " / "
      << num(at(ro, {router, "macro_avg", "f1"})) << " |\n";
  return o.str();
}

namespace {

void table_html(std::ostringstream& h, const Json& rows, const std::vector<std::string>& cols) {
  h << "<table><tr><th></th>";
  for (const auto& c : cols) h << "<th>" << xml_escape(c) << "</th>";
  h << "</tr>";
  for (const auto& [name, row] : rows.items()) {
    h << "<tr><th>" << xml_escape(name) << "</th>";
    for (const auto& c : cols) {
      const Json& v = row.contains(c) ? row[c] : Json(nullptr);
      h << "<td>" << (v.is_number_integer() ? std::to_string(v.get<long long>()) : num(v)) << "</td>";
    }
    h << "</tr>";
  }
  h << "</table>";
}

void confusion_html(std::ostringstream& h, const Json& rep, const std::string& title) {
  h << "<h3>" << xml_escape(title) << "</h3><p>accuracy " << num(rep["accuracy"]) << ", macro F1 "
    << num(rep["macro_avg"]["f1"]) << ", " << rep["samples"] << " labelled samples</p>";
  table_html(h, rep["per_class"], {"precision", "recall", "f1", "support", "predicted"});
  const auto& cls = rep["classes"];
  h << "<table class=\"cm\"><tr><th>truth \\ predicted</th>";
  for (const auto& c : cls) h << "<th>" << xml_escape(c.get<std::string>()) << "</th>";
  h << "</tr>";
  for (std::size_t i = 0; i < cls.size(); ++i) {
    h << "<tr><th>" << xml_escape(cls[i].get<std::string>()) << "</th>";
    for (std::size_t j = 0; j < cls.size(); ++j)
      h << "<td" << (i == j ? " class=\"d\"" : "") << ">" << rep["confusion"][i][j] << "</td>";
    h << "</tr>";
  }
  h << "</table>";
}

}  // namespace

std::string open_loop_html(const Json& r, const std::vector<FramePicture>& frames) {
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>dmoe eval-open-loop</title><style>"
       "body{font:14px sans-serif;margin:20px;max-width:1300px}table{border-collapse:collapse;margin:8px 0}"
       "td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}th{background:#f4f4f4}"
       "td.d{background:#dfd}.frame{display:flex;gap:12px;align-items:flex-start;margin:14px 0;"
       "border-top:1px solid #ddd;padding-top:10px}pre{background:#f8f8f8;padding:8px;font-size:12px}"
       "</style></head><body>";
  h << "<h1>Open-loop evaluation</h1><p>checkpoint <code>"
    << xml_escape(r["checkpoint"]["path"].get<std::string>()) << "</code> (stage "
    << xml_escape(r["checkpoint"]["stage"].get<std::string>()) << ", step " << r["checkpoint"]["step"]
    << "), split <code>" << xml_escape(r["config"]["split"].get<std::string>()) << "</code>, " << r["samples"]
    << " samples.</p>";
  for (const auto& w : r["warnings"])
    h << "<p><b>warning:</b> " << xml_escape(w.get<std::string>()) << "</p>";
  h << "<h2>Summary</h2><pre>" << xml_escape(open_loop_table(r)) << "</pre>";
  h << "<h2>Breakdowns</h2>";
  const std::vector<std::string> cols = {"samples", "ade", "fde", "l2_1s", "l2_2s", "collision_rate"};
  for (const char* by : {"skill", "scenario"}) {
    h << "<h3>per " << by << "</h3>";
    table_html(h, r["breakdowns"][by], cols);
  }
  h << "<h2>Routers</h2>";
  if (r["routers"]["camera"].is_object()) confusion_html(h, r["routers"]["camera"], "camera router (view)");
  if (r["routers"]["skill"].is_object())
    confusion_html(h, r["routers"]["skill"], "skill router (last Euler step)");
  if (!r["routers"]["camera"].is_object() && !r["routers"]["skill"].is_object())
    h << "<p>The model has no routers (Drive-π0).</p>";
  if (r["routers"]["expert_load"].is_object()) {
    h << "<h3>expert load per ground-truth skill (share of decisions choosing each expert)</h3>";
    const Json& el = r["routers"]["expert_load"];
    h << "<table><tr><th>class</th>";
    for (std::size_t e = 0; e < el["experts"].get<std::size_t>(); ++e) h << "<th>E" << e << "</th>";
    h << "</tr>";
    for (const auto& [name, row] : el["per_class"].items()) {
      h << "<tr><th>" << xml_escape(name) << "</th>";
      for (const auto& v : row) h << "<td>" << num(v, 2) << "</td>";
      h << "</tr>";
    }
    h << "</table>";
  }
  h << "<h2>Frames</h2><p>BEV: true trajectory green, predicted red, ego boxes along the prediction (red: "
       "overlap), actors grey at t with their future centres. Camera: both trajectories on the ground plane "
       "of CAM_FRONT; candidates below, the router's view green, the label's yellow.</p>";
  for (const FramePicture& f : frames) {
    h << "<div class=\"frame\"><div><b>" << xml_escape(f.key) << "</b><br>" << xml_escape(f.why) << "<pre>"
      << xml_escape(dump_json(f.facts)) << "</pre></div>";
    h << "<img alt=\"BEV\" src=\"" << data_uri(draw_bev(f)) << "\">";
    h << "<img alt=\"cameras\" style=\"max-width:640px\" src=\"" << data_uri(draw_cameras(f)) << "\"></div>";
  }
  h << "<h2>Configuration</h2><pre>" << xml_escape(dump_json(r["config"])) << "</pre>";
  h << "<pre>" << xml_escape(dump_json(r["checkpoint"])) << "</pre></body></html>\n";
  return h.str();
}

}  // namespace dmoe::eval_model
