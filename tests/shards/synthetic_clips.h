// Small Bench2Drive-format clips for the shard tests (and the shard benchmarks):
// the real anno frame of the fixtures, copied N times with the ego moved along
// its heading, one actor driving beside it, one that disappears, one walker;
// tiny per-camera JPEGs (OpenCV) and DriveMoE-format label files.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <cctype>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "dmoe/core/file_io.h"
#include "dmoe/core/gzip.h"
#include "dmoe/image/jpeg_codec.h"

namespace dmoe::test {

struct SynthClip {
  std::string name;               // Bench2Drive clip name
  int frames = 20;
  double theta0 = 1.0;            // compass rad at frame 0
  double turn = 0.02;             // compass change per frame (rad)
  double step = 0.5;              // metres per frame
  int nan_theta_frame = -1;       // this frame gets "theta": null (read as NaN)
  int image_width = 64, image_height = 36, jpeg_quality = 80;
  bool textured = false;          // busy image content (benchmarks)
  bool camera_labels = true, scenario_labels = true, extra_scheme = true;
  // When set, frame k of camera c gets image_pool[(7 k + c) % size] instead of
  // a freshly encoded image (fast generation of big benchmark clips).
  const std::vector<std::string>* image_pool = nullptr;
};

// A busy 8-bit BGR image (noise + rectangles) encoded as JPEG.
inline std::string synth_textured_jpeg(int width, int height, int quality, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat img(height, width, CV_8UC3);
  rng.fill(img, cv::RNG::UNIFORM, 0, 60);
  for (int r = 0; r < 40; ++r)
    cv::rectangle(img, cv::Rect(rng.uniform(0, width), rng.uniform(0, height), rng.uniform(10, width / 4),
                                rng.uniform(10, height / 4)),
                  cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), cv::FILLED);
  cv::GaussianBlur(img, img, cv::Size(5, 5), 0);
  dmoe::image::JpegCodec codec;
  return codec.encode(img, {dmoe::image::PixelOrder::kBgr, quality, false});
}

inline const char* const kSynthCameraFolders[6] = {"rgb_front", "rgb_front_left", "rgb_front_right",
                                                   "rgb_back", "rgb_back_left", "rgb_back_right"};
inline const char* const kSynthCameraLabels[6] = {"NULL", "CAM_FRONT_LEFT", "CAM_FRONT_RIGHT",
                                                  "CAM_BACK", "CAM_BACK_LEFT", "CAM_BACK_RIGHT"};
inline const char* const kSynthScenarioLabels[10] = {"MERGING", "MERGING_HIGHWAY", "PARKING_EXIT", "OVERTAKING",
                                                     "EMERGENCY_BRAKE", "GIVEWAY", "GIVEWAY_HIGHWAY", "TRAFFIC_SIGN",
                                                     "TRAFFIC_LIGHT", "NORMAL"};

inline std::string synth_stem(int k) {
  char b[16];
  std::snprintf(b, sizeof b, "%05d", k);
  return b;
}

// The real frame as nlohmann JSON (its bare NaN tokens replaced by 0.0).
inline nlohmann::json synth_base_frame(const std::filesystem::path& real_frame) {
  std::string text = dmoe::read_file(real_frame);
  auto ident = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '"'; };
  for (std::size_t p = text.find("NaN"); p != std::string::npos; p = text.find("NaN", p + 1))
    if ((p == 0 || !ident(text[p - 1])) && (p + 3 >= text.size() || !ident(text[p + 3]))) text.replace(p, 3, "0.0");
  return nlohmann::json::parse(text);
}

inline void write_text(const std::filesystem::path& p, const std::string& s) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

// Ego world position of frame k (bounding_boxes[0].location x, y).
inline std::pair<double, double> synth_ego_xy(const SynthClip& c, const nlohmann::json& base, int k) {
  double x = base["bounding_boxes"][0]["location"][0].get<double>();
  double y = base["bounding_boxes"][0]["location"][1].get<double>();
  for (int j = 1; j <= k; ++j) {
    const double yaw = c.theta0 + c.turn * j - std::numbers::pi / 2;  // CARLA yaw = theta - 90 deg
    x += c.step * std::cos(yaw);
    y += c.step * std::sin(yaw);
  }
  return {x, y};
}

inline void write_synth_clip(const std::filesystem::path& data_root, const std::filesystem::path& labels_root,
                             const nlohmann::json& base, const SynthClip& c, int clip_index) {
  namespace fs = std::filesystem;
  const fs::path dir = data_root / c.name;
  fs::create_directories(dir / "anno");
  nlohmann::json cam = nlohmann::json::object(), scen = nlohmann::json::object(), coarse = nlohmann::json::object();
  const auto [x0, y0] = synth_ego_xy(c, base, 0);
  const double far_x = x0 + 100.0 * std::cos(c.theta0 - std::numbers::pi / 2);
  const double far_y = y0 + 100.0 * std::sin(c.theta0 - std::numbers::pi / 2);
  cv::RNG rng(static_cast<std::uint64_t>(clip_index + 1));
  for (int k = 0; k < c.frames; ++k) {
    nlohmann::json f = base;
    const double theta = c.theta0 + c.turn * k;
    const auto [x, y] = synth_ego_xy(c, base, k);
    f["x"] = x;
    f["y"] = y;
    f["theta"] = k == c.nan_theta_frame ? nlohmann::json(nullptr) : nlohmann::json(theta);
    f["speed"] = c.step / 0.1 + 0.01 * k;
    f["acceleration"] = {0.1 * k, -0.2 + 0.01 * clip_index, 9.81};
    f["angular_velocity"] = {0.001 * k, -0.002, c.turn / 0.1};
    f["x_command_far"] = k < c.frames / 2 ? far_x : far_x + 30.0;
    f["y_command_far"] = k < c.frames / 2 ? far_y : far_y - 20.0;
    auto& boxes = f["bounding_boxes"];
    auto& ego = boxes[0];
    ego["location"][0] = x;
    ego["location"][1] = y;
    ego["center"][0] = x + 0.01;
    ego["center"][1] = y - 0.02;
    ego["rotation"][2] = (theta - std::numbers::pi / 2) * 180.0 / std::numbers::pi;
    // Actor 1 drives beside the ego (4 m to its right, same heading).
    const double yaw = theta - std::numbers::pi / 2;
    const double ax = x - 4.0 * std::sin(yaw), ay = y + 4.0 * std::cos(yaw);
    boxes[1]["location"][0] = ax;
    boxes[1]["location"][1] = ay;
    boxes[1]["center"][0] = ax;
    boxes[1]["center"][1] = ay;
    boxes[1]["rotation"][2] = yaw * 180.0 / std::numbers::pi + 3.0;
    // Actor 4 becomes a walker 6 m ahead.
    nlohmann::json w = boxes[4];
    for (const char* key : {"state", "light_state", "color", "base_type", "brake", "world2vehicle"}) w.erase(key);
    w["class"] = "walker";
    w["gender"] = "female";
    w["age"] = "adult";
    w["bone"] = nlohmann::json::array();
    w["world2ped"] = boxes[4]["world2vehicle"];
    const double wx = x + 6.0 * std::cos(yaw), wy = y + 6.0 * std::sin(yaw);
    w["location"][0] = wx;
    w["location"][1] = wy;
    w["center"][0] = wx;
    w["center"][1] = wy;
    w["extent"] = {0.3, 0.25, 0.9};
    boxes[4] = w;
    // Actor 3 leaves the scene for the last 5 frames.
    if (k >= c.frames - 5) boxes.erase(boxes.begin() + 3);
    dmoe::write_file_atomic(dir / "anno" / (synth_stem(k) + ".json.gz"), dmoe::gzip_compress(f.dump(4), 1));

    for (int ci = 0; ci < 6; ++ci) {
      if (c.image_pool && !c.image_pool->empty()) {
        write_text(dir / "camera" / kSynthCameraFolders[ci] / (synth_stem(k) + ".jpg"),
                   (*c.image_pool)[static_cast<std::size_t>(7 * k + ci) % c.image_pool->size()]);
        continue;
      }
      cv::Mat img(c.image_height, c.image_width, CV_8UC3,
                  cv::Scalar((k * 9 + clip_index * 50) % 256, ci * 40, (255 - k * 5) % 256));
      if (c.textured) {
        cv::Mat noise(img.size(), img.type());
        rng.fill(noise, cv::RNG::UNIFORM, 0, 60);
        img += noise;
        for (int r = 0; r < 12; ++r)
          cv::rectangle(img, cv::Rect(rng.uniform(0, c.image_width), rng.uniform(0, c.image_height),
                                      rng.uniform(10, c.image_width / 4), rng.uniform(10, c.image_height / 4)),
                        cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), cv::FILLED);
      }
      cv::putText(img, std::to_string(k), {2, c.image_height - 4}, cv::FONT_HERSHEY_PLAIN, 1.0, {255, 255, 255});
      dmoe::image::JpegCodec codec;
      write_text(dir / "camera" / kSynthCameraFolders[ci] / (synth_stem(k) + ".jpg"),
                 codec.encode(img, {dmoe::image::PixelOrder::kBgr, c.jpeg_quality, false}));
    }
    cam[std::to_string(k)] = kSynthCameraLabels[(k + clip_index) % 6];
    scen[std::to_string(k)] = kSynthScenarioLabels[(k / 2 + clip_index) % 10];
    coarse[std::to_string(k)] = (k % 3 == 0) ? "slow" : "fast";
  }
  if (c.camera_labels) write_text(labels_root / "camera_labels" / (c.name + ".json"), cam.dump(4));
  if (c.scenario_labels) write_text(labels_root / "scenario_labels" / (c.name + ".json"), scen.dump(4));
  if (c.extra_scheme) write_text(labels_root / "skill_labels" / "coarse" / (c.name + ".json"), coarse.dump(4));
}

}  // namespace dmoe::test
