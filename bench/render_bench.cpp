// SceneRenderer throughput: camera renders per second at 400x225 and 1600x900
// on one core for a town-like scene (~200 ground polygons, ~300 marking
// segments, ~30 actors), and JPEG encoding time (quality 20).
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <vector>

#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/image/jpeg_codec.h"
#include "dmoe/synth/scene_renderer.h"

namespace {

using namespace dmoe;
using namespace dmoe::synth;

GroundPolygon rect(SurfaceKind kind, double x0, double x1, double y0, double y1, double h = 0.0) {
  GroundPolygon g;
  g.kind = kind;
  g.outline = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  g.height = h;
  return g;
}

LaneMarking polyline(MarkingStyle style, Vec3 a, Vec3 b, int segments, double width = 0.15) {
  LaneMarking m;
  m.style = style;
  m.width = width;
  for (int i = 0; i <= segments; ++i) m.polyline.push_back(a + (b - a) * (static_cast<double>(i) / segments));
  return m;
}

// A 6x6 grid of junctions 80 m apart: 60 road pieces, 36 junctions, 120
// sidewalks, 1 grass = 217 polygons; 60 centre lines x 4 segments + 60 stop
// lines = 300 marking segments.
StaticScene grid_town() {
  StaticScene w;
  constexpr int n = 6;
  constexpr double pitch = 80.0, half = 7.0, walk = 3.0;
  w.ground.push_back(rect(SurfaceKind::kGrass, -100, n * pitch + 100, -100, n * pitch + 100));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double cx = i * pitch, cy = j * pitch;
      w.ground.push_back(rect(SurfaceKind::kJunction, cx - half, cx + half, cy - half, cy + half));
      if (i + 1 < n) {  // road along x
        const double x0 = cx + half, x1 = cx + pitch - half;
        w.ground.push_back(rect(SurfaceKind::kRoad, x0, x1, cy - half, cy + half));
        w.ground.push_back(rect(SurfaceKind::kSidewalk, x0, x1, cy + half, cy + half + walk, 0.15));
        w.ground.push_back(rect(SurfaceKind::kSidewalk, x0, x1, cy - half - walk, cy - half, 0.15));
        w.markings.push_back(polyline(MarkingStyle::kDoubleYellow, {x0, cy, 0}, {x1, cy, 0}, 4));
        w.markings.push_back(polyline(MarkingStyle::kStopLine, {x1 - 0.5, cy + 0.2, 0}, {x1 - 0.5, cy + half, 0}, 1, 0.4));
      }
      if (j + 1 < n) {  // road along y
        const double y0 = cy + half, y1 = cy + pitch - half;
        w.ground.push_back(rect(SurfaceKind::kRoad, cx - half, cx + half, y0, y1));
        w.ground.push_back(rect(SurfaceKind::kSidewalk, cx + half, cx + half + walk, y0, y1, 0.15));
        w.ground.push_back(rect(SurfaceKind::kSidewalk, cx - half - walk, cx - half, y0, y1, 0.15));
        w.markings.push_back(polyline(MarkingStyle::kBrokenWhite, {cx, y0, 0}, {cx, y1, 0}, 4));
        w.markings.push_back(polyline(MarkingStyle::kStopLine, {cx - 0.2, y1 - 0.5, 0}, {cx - half, y1 - 0.5, 0}, 1, 0.4));
      }
    }
  for (int i = 0; i < n; ++i) {
    StopSignPost s;
    s.position = {i * pitch + half + 1.0, 2 * pitch + half + 1.0, 0.15};
    w.stop_signs.push_back(s);
  }
  return w;
}

// ~30 actors around the ego (at (160, 158) heading +x), deterministic.
DynamicScene traffic() {
  DynamicScene f;
  std::uint32_t seed = 12345;
  auto rnd = [&] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<double>(seed >> 8) / (1u << 24);
  };
  const ActorKind kinds[] = {ActorKind::kCar, ActorKind::kCar, ActorKind::kVan, ActorKind::kTruck, ActorKind::kBus,
                             ActorKind::kAmbulance, ActorKind::kPolice, ActorKind::kCar, ActorKind::kMotorcycle};
  for (int i = 0; i < 24; ++i) {
    ActorBox a;
    a.kind = kinds[i % 9];
    const bool along_x = i % 3 != 0;
    const double off = (rnd() - 0.5) * 120.0;
    const double lane = (i % 2 ? 1.75 : -1.75) + (rnd() > 0.5 ? 3.5 : 0.0) * (i % 2 ? 1 : -1);
    a.center = along_x ? Vec3{160 + off, 160 + lane, 0.8} : Vec3{160 + lane, 160 + off, 0.8};
    a.extent = a.kind == ActorKind::kBus ? Vec3{6, 1.4, 1.6} : a.kind == ActorKind::kTruck ? Vec3{4, 1.3, 1.8}
                                                                                           : Vec3{2.3, 1.0, 0.8};
    a.center.z() = a.extent.z();
    a.yaw_deg = along_x ? (lane > 0 ? 0 : 180) : (lane > 0 ? 90 : 270);
    a.r = static_cast<std::uint8_t>(rnd() * 255), a.g = static_cast<std::uint8_t>(rnd() * 255);
    a.b = static_cast<std::uint8_t>(rnd() * 255);
    a.siren_on = true;
    f.actors.push_back(a);
  }
  for (int i = 0; i < 6; ++i) {
    ActorBox w;
    w.kind = ActorKind::kWalker;
    w.center = {150.0 + 6 * i, 168.5, 1.05};
    w.extent = {0.25, 0.3, 0.9};
    f.actors.push_back(w);
  }
  for (int i = 0; i < 4; ++i) {
    TrafficLightHead tl;
    tl.position = {233.0, 150.0 + 5 * i, 4.5};
    tl.yaw_deg = 180;
    tl.state = static_cast<dataset::TrafficLightState>(i % 3);
    f.lights.push_back(tl);
  }
  f.time_s = 3.2;
  return f;
}

std::array<dataset::Sensor, dataset::kCameraCount> rig(int w, int h) {
  dataset::Mat4 ego = dataset::Mat4::Identity();
  ego(0, 3) = 160.0;
  ego(1, 3) = 158.25;
  std::array<dataset::Sensor, dataset::kCameraCount> cams;
  for (const auto& m : dataset::bench2drive_cameras())
    cams[static_cast<std::size_t>(m.id)] = dataset::make_camera_sensor(m, ego, w, h);
  return cams;
}

void BM_Render(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const SceneRenderer r(grid_town(), RenderOptions{w, h});
  const auto cams = rig(w, h);
  const DynamicScene f = traffic();
  std::size_t i = 0;
  for (auto _ : state) {
    cv::Mat img = r.render(f, cams[i++ % cams.size()]);
    benchmark::DoNotOptimize(img.data);
  }
  state.SetItemsProcessed(state.iterations());  // items/s = camera renders per second
}
BENCHMARK(BM_Render)->Args({400, 225})->Args({1600, 900})->Unit(benchmark::kMillisecond);

// The same into a reused image (render(frame, camera, out)).
void BM_RenderInto(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const SceneRenderer r(grid_town(), RenderOptions{w, h});
  const auto cams = rig(w, h);
  const DynamicScene f = traffic();
  cv::Mat img;
  std::size_t i = 0;
  for (auto _ : state) {
    r.render(f, cams[i++ % cams.size()], img);
    benchmark::DoNotOptimize(img.data);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderInto)->Args({400, 225})->Args({1600, 900})->Unit(benchmark::kMillisecond);

void BM_EncodeJpeg(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const SceneRenderer r(grid_town(), RenderOptions{w, h});
  const cv::Mat img = r.render(traffic(), rig(w, h)[0]);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string jpg = r.encode_jpeg(img);
    bytes = jpg.size();
    benchmark::DoNotOptimize(jpg.data());
  }
  state.counters["jpeg_bytes"] = static_cast<double>(bytes);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeJpeg)->Args({400, 225})->Args({1600, 900})->Unit(benchmark::kMillisecond);

// For comparison: the accurate DCT at the same quality (cv::imencode's bytes).
void BM_EncodeAccurateDct(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const SceneRenderer r(grid_town(), RenderOptions{w, h});
  const cv::Mat img = r.render(traffic(), rig(w, h)[0]);
  image::JpegCodec codec;
  for (auto _ : state) {
    const std::string buf = codec.encode(img, {image::PixelOrder::kBgr, 20, false});
    benchmark::DoNotOptimize(buf.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeAccurateDct)->Args({400, 225})->Args({1600, 900})->Unit(benchmark::kMillisecond);

void BM_Prepare(benchmark::State& state) {
  const StaticScene town = grid_town();
  for (auto _ : state) {
    SceneRenderer r(town, RenderOptions{});
    benchmark::DoNotOptimize(&r);
  }
}
BENCHMARK(BM_Prepare)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
