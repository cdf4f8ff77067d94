// SceneRenderer: visibility per camera, agreement with project_world_point,
// near-plane clipping, determinism / thread-safety, traffic-light state,
// emergency vehicles, JPEG round trip; plus a contact sheet to look at.
#include "dmoe/synth/scene_renderer.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "dmoe/core/error.h"
#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/image/image_file.h"
#include "dmoe/image/jpeg_codec.h"

namespace dmoe::synth {
namespace {

using dataset::Camera;
using dataset::Sensor;

GroundPolygon rect(SurfaceKind kind, double x0, double x1, double y0, double y1, double h = 0.0) {
  GroundPolygon g;
  g.kind = kind;
  g.outline = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  g.height = h;
  return g;
}

LaneMarking line(MarkingStyle style, double y, double x0, double x1, double width = 0.15) {
  LaneMarking m;
  m.style = style;
  m.width = width;
  for (double x = x0; x <= x1 + 1e-9; x += 10.0) m.polyline.emplace_back(x, y, 0.0);
  return m;
}

// A straight two-way road along world x with sidewalks, grass, lane markings,
// a stop line and a stop sign at x = 40.
StaticScene test_world() {
  StaticScene w;
  w.ground.push_back(rect(SurfaceKind::kGrass, -300, 300, -300, 300));
  w.ground.push_back(rect(SurfaceKind::kRoad, -150, 250, -7, 7));
  w.ground.push_back(rect(SurfaceKind::kSidewalk, -150, 250, 7, 10, 0.15));
  w.ground.push_back(rect(SurfaceKind::kSidewalk, -150, 250, -10, -7, 0.15));
  w.ground.push_back(rect(SurfaceKind::kJunction, 42, 56, -7, 7, 0.0));
  w.ground.push_back(rect(SurfaceKind::kParking, -40, -10, 10, 16, 0.0));
  w.markings.push_back(line(MarkingStyle::kDoubleYellow, 0.0, -150, 40));
  w.markings.push_back(line(MarkingStyle::kBrokenWhite, 3.5, -150, 40));
  w.markings.push_back(line(MarkingStyle::kBrokenWhite, -3.5, -150, 40));
  w.markings.push_back(line(MarkingStyle::kSolidWhite, 6.85, -150, 250));
  w.markings.push_back(line(MarkingStyle::kSolidWhite, -6.85, -150, 250));
  LaneMarking stop;
  stop.style = MarkingStyle::kStopLine;
  stop.width = 0.4;
  stop.polyline = {{40, 0.2, 0}, {40, 6.8, 0}};
  w.markings.push_back(stop);
  StopSignPost sign;
  sign.position = {41, 8.5, 0.15};
  sign.yaw_deg = 180.0;  // faces the traffic coming along +x
  w.stop_signs.push_back(sign);
  return w;
}

// The ego at the world origin, heading +x: ego frame == world frame.
std::array<Sensor, dataset::kCameraCount> rig(int w = 400, int h = 225) {
  std::array<Sensor, dataset::kCameraCount> cams;
  for (const auto& m : dataset::bench2drive_cameras())
    cams[static_cast<std::size_t>(m.id)] = dataset::make_camera_sensor(m, dataset::Mat4::Identity(), w, h);
  return cams;
}
const Sensor& cam(const std::array<Sensor, dataset::kCameraCount>& c, Camera id) {
  return c[static_cast<std::size_t>(id)];
}

ActorBox car(double x, double y, ActorKind kind = ActorKind::kCar, double yaw = 0.0) {
  ActorBox a;
  a.id = "car";
  a.kind = kind;
  a.center = {x, y, 0.78};
  a.extent = {2.3, 1.0, 0.78};
  a.yaw_deg = yaw;
  a.b = 200;  // a blue car
  a.g = 60;
  a.r = 40;
  return a;
}

int changed_pixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(gray);
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

TEST(SceneRenderer, CarBackLeftOnlyInBackLeftCamera) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto cams = rig();
  DynamicScene empty, with_car;
  with_car.actors.push_back(car(-6, -4));
  const auto bl = cam(cams, Camera::kBackLeft);
  EXPECT_GT(changed_pixels(r.render(empty, bl), r.render(with_car, bl)), 400 * 225 / 20);
  for (Camera id : {Camera::kFront, Camera::kFrontRight}) {
    const auto& c = cam(cams, id);
    EXPECT_EQ(changed_pixels(r.render(empty, c), r.render(with_car, c)), 0) << c.name;
  }
}

// The body colour is visible around where project_world_point puts the centre.
void expect_car_at_projection(int w, int h) {
  const SceneRenderer r(test_world(), RenderOptions{w, h});
  const auto cams = rig(w, h);
  const auto& front = cam(cams, Camera::kFront);
  DynamicScene empty, scene;
  scene.actors.push_back(car(15, 0));
  const cv::Mat a = r.render(empty, front), b = r.render(scene, front);
  const auto ip = dataset::project_world_point(front, scene.actors[0].center);
  ASSERT_TRUE(ip && ip->inside);
  const int u = static_cast<int>(ip->uv.x()), v = static_cast<int>(ip->uv.y());
  const int rad = std::max(3, w / 100);
  int differ = 0, blue = 0, total = 0;
  for (int y = v - rad; y <= v + rad; ++y)
    for (int x = u - rad; x <= u + rad; ++x) {
      const auto pa = a.at<cv::Vec3b>(y, x), pb = b.at<cv::Vec3b>(y, x);
      ++total;
      differ += pa != pb;
      blue += pb[0] > pb[2] + 40 && pb[0] > pb[1] + 40;
    }
  EXPECT_EQ(differ, total);
  EXPECT_GE(blue * 3, total) << "blue body expected around (" << u << ", " << v << ")";
  // Nothing changes far from the car (left and right quarters of the image).
  cv::Mat diff, g;
  cv::absdiff(a, b, diff);
  cv::cvtColor(diff, g, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(g.colRange(0, w / 4)), 0);
  EXPECT_EQ(cv::countNonZero(g.colRange(3 * w / 4, w)), 0);
}

TEST(SceneRenderer, CarAheadAppearsAtItsProjection) { expect_car_at_projection(400, 225); }
TEST(SceneRenderer, CarAheadAppearsAtItsProjectionFullResolution) { expect_car_at_projection(1600, 900); }

TEST(SceneRenderer, BoxStraddlingTheCameraPlaneDoesNotWrapAround) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto cams = rig();
  DynamicScene empty, scene;
  ActorBox truck = car(0.8, 3.2, ActorKind::kTruck);  // from 5 m behind to 5 m ahead of CAM_FRONT
  truck.extent = {5.0, 1.2, 1.6};
  truck.center.z() = 1.6;
  scene.actors.push_back(truck);
  for (Camera id : {Camera::kFront, Camera::kBack}) {
    const auto& c = cam(cams, id);
    const cv::Mat a = r.render(empty, c), b = r.render(scene, c);
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    const int w = a.cols;
    // The truck is on the right of the front camera and on the left of the back one.
    const cv::Rect near_side =
        id == Camera::kFront ? cv::Rect(w / 2, 0, w / 2, a.rows) : cv::Rect(0, 0, w / 2, a.rows);
    const cv::Rect far_side =
        id == Camera::kFront ? cv::Rect(0, 0, w / 2, a.rows) : cv::Rect(w / 2, 0, w / 2, a.rows);
    cv::Mat g;
    cv::cvtColor(diff, g, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(g(near_side)), 500) << c.name;
    EXPECT_EQ(cv::countNonZero(g(far_side)), 0) << c.name;
  }
}

TEST(SceneRenderer, CameraInsideABoxAndPointsBehindAreSafe) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto cams = rig();
  DynamicScene empty, scene;
  ActorBox around = car(0, 0, ActorKind::kBus);
  around.extent = {6, 3, 2};
  scene.actors.push_back(around);  // the cameras are inside it: every face is seen from behind
  // Only its contact shadow on the ground (below the horizon) may show.
  for (const auto& c : cams) {
    const cv::Rect sky(0, 0, 400, 100);
    EXPECT_EQ(changed_pixels(r.render(empty, c)(sky), r.render(scene, c)(sky)), 0) << c.name;
  }
}

TEST(SceneRenderer, GroundAndMarkingsAreDrawnWhereTheyProject) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto cams = rig();
  const auto& front = cam(cams, Camera::kFront);
  const cv::Mat img = r.render(DynamicScene{}, front);
  auto near = [&](const dataset::Vec3& p, auto pred) {
    const auto ip = dataset::project_world_point(front, p);
    if (!ip || !ip->inside) return false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = std::clamp(static_cast<int>(ip->uv.x()) + dx, 0, img.cols - 1);
        const int y = std::clamp(static_cast<int>(ip->uv.y()) + dy, 0, img.rows - 1);
        if (pred(img.at<cv::Vec3b>(y, x))) return true;
      }
    return false;
  };
  auto white = [](cv::Vec3b c) { return c[0] > 170 && c[1] > 170 && c[2] > 170; };
  auto yellow = [](cv::Vec3b c) { return c[2] > 150 && c[1] > 120 && c[0] < 100; };
  auto road = [](cv::Vec3b c) { return c[0] < 110 && c[1] < 110 && c[2] < 110 && std::abs(c[0] - c[2]) < 12; };
  auto grass = [](cv::Vec3b c) { return c[1] > c[0] + 20 && c[1] > c[2] + 20; };
  EXPECT_TRUE(near({20, 6.85, 0}, white));    // solid edge line
  EXPECT_TRUE(near({20, 0.135, 0}, yellow));  // one of the double yellow lines
  EXPECT_TRUE(near({20, -0.135, 0}, yellow));
  EXPECT_TRUE(near({12, 2.0, 0}, road));
  EXPECT_TRUE(near({30, 14.0, 0}, grass));
  EXPECT_FALSE(near({12, 2.0, 0}, white));
  // Broken line: a dash (arc length 162..165 from x = -150) and a gap (166..171).
  EXPECT_TRUE(near({13.5, 3.5, 0}, white));
  EXPECT_FALSE(near({18.5, 3.5, 0}, white));
}

DynamicScene busy_frame() {
  DynamicScene f;
  f.time_s = 1.3;
  f.actors.push_back(car(15, 1.75));
  f.actors.push_back(car(-6, -4));
  ActorBox amb = car(-14, 1.75, ActorKind::kAmbulance);
  amb.extent = {2.9, 1.2, 1.3};
  amb.center.z() = 1.3;
  amb.siren_on = true;
  f.actors.push_back(amb);
  ActorBox police = car(9, -4.5, ActorKind::kPolice, 180.0);
  f.actors.push_back(police);
  ActorBox fire = car(38, -5.25, ActorKind::kFiretruck, 180.0);
  fire.extent = {4.5, 1.3, 1.7};
  fire.center.z() = 1.7;
  fire.siren_on = true;
  f.actors.push_back(fire);
  ActorBox bus = car(-30, -5.25, ActorKind::kBus, 180.0);
  bus.extent = {6.0, 1.45, 1.6};
  bus.center.z() = 1.6;
  bus.r = 230, bus.g = 190, bus.b = 30;
  f.actors.push_back(bus);
  ActorBox truck = car(4, 5.25, ActorKind::kTruck, 0.0);
  truck.extent = {4.0, 1.3, 1.8};
  truck.center.z() = 1.8;
  truck.r = 180, truck.g = 40, truck.b = 40;
  truck.brake_lights = true;
  f.actors.push_back(truck);
  ActorBox parked = car(-25, 13, ActorKind::kParkedCar, 90.0);
  parked.r = 200, parked.g = 200, parked.b = 200;
  f.actors.push_back(parked);
  ActorBox van = car(28, 1.75, ActorKind::kVan);
  van.extent = {2.6, 1.05, 1.1};
  van.center.z() = 1.1;
  van.r = 240, van.g = 240, van.b = 240;
  f.actors.push_back(van);
  for (int i = 0; i < 4; ++i) {
    ActorBox w;
    w.kind = ActorKind::kWalker;
    w.center = {20.0 + 1.5 * i, 8.5 + 0.3 * i, 0.15 + 0.9};
    w.extent = {0.25, 0.3, 0.9};
    w.r = static_cast<std::uint8_t>(60 * i), w.g = 120, w.b = 200;
    f.actors.push_back(w);
  }
  for (int i = 0; i < 5; ++i) {
    ActorBox c;
    c.kind = ActorKind::kCone;
    c.center = {12.0 + 1.5 * i, -1.0 - 0.5 * i, 0.35};
    c.extent = {0.18, 0.18, 0.35};
    f.actors.push_back(c);
  }
  ActorBox bike = car(7, 6.3, ActorKind::kMotorcycle);
  bike.extent = {1.1, 0.4, 0.8};
  bike.center.z() = 0.8;
  bike.r = 220, bike.g = 30, bike.b = 30;
  f.actors.push_back(bike);
  TrafficLightHead tl;
  tl.position = {41, -8.5, 4.5};
  tl.yaw_deg = 180.0;
  tl.state = dataset::TrafficLightState::kGreen;
  f.lights.push_back(tl);
  return f;
}

TEST(SceneRenderer, DeterministicAndThreadSafe) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const SceneRenderer r2(test_world(), RenderOptions{});
  const auto cams = rig();
  const DynamicScene f = busy_frame();
  std::array<cv::Mat, dataset::kCameraCount> seq, par;
  for (std::size_t i = 0; i < cams.size(); ++i) seq[i] = r.render(f, cams[i]);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < cams.size(); ++i) threads.emplace_back([&, i] { par[i] = r.render(f, cams[i]); });
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < cams.size(); ++i) {
    EXPECT_TRUE(identical(seq[i], par[i])) << cams[i].name;
    EXPECT_TRUE(identical(seq[i], r2.render(f, cams[i]))) << cams[i].name;
    EXPECT_EQ(r.encode_jpeg(seq[i]), r2.encode_jpeg(par[i])) << cams[i].name;
  }
}

TEST(SceneRenderer, TrafficLightShowsItsState) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto cams = rig();
  const auto& front = cam(cams, Camera::kFront);
  TrafficLightHead tl;
  tl.position = {20, -3, 4.5};
  tl.yaw_deg = 180.0;  // lamps face -x, towards the ego
  // Lamp centres: local x = +0.2 (front face), z = +0.35 (red), -0.35 (green).
  const auto red_px = dataset::project_world_point(front, {19.8, -3, 4.85});
  const auto green_px = dataset::project_world_point(front, {19.8, -3, 4.15});
  ASSERT_TRUE(red_px && red_px->inside && green_px && green_px->inside);
  auto at = [](const cv::Mat& img, const dataset::ImagePoint& p) {
    return img.at<cv::Vec3b>(static_cast<int>(p.uv.y()), static_cast<int>(p.uv.x()));
  };
  auto is_red = [](cv::Vec3b c) { return c[2] > 180 && c[2] > c[1] + 100 && c[2] > c[0] + 100; };
  auto is_green = [](cv::Vec3b c) { return c[1] > 180 && c[1] > c[2] + 100 && c[1] > c[0] + 80; };
  DynamicScene f;
  f.lights.push_back(tl);
  f.lights[0].state = dataset::TrafficLightState::kRed;
  const cv::Mat red = r.render(f, front);
  f.lights[0].state = dataset::TrafficLightState::kGreen;
  const cv::Mat green = r.render(f, front);
  EXPECT_TRUE(is_red(at(red, *red_px))) << at(red, *red_px);
  EXPECT_FALSE(is_green(at(red, *green_px))) << at(red, *green_px);
  EXPECT_TRUE(is_green(at(green, *green_px))) << at(green, *green_px);
  EXPECT_FALSE(is_red(at(green, *red_px))) << at(green, *red_px);
  // Seen from behind (the cross-street's light), no lit lamp is visible.
  f.lights[0].yaw_deg = 0.0;
  const cv::Mat back = r.render(f, front);
  EXPECT_FALSE(is_green(at(back, *green_px)));
}

TEST(SceneRenderer, EmergencyVehiclesDifferFromAPlainCar) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto cams = rig();
  const auto& front = cam(cams, Camera::kFront);
  DynamicScene plain;
  plain.actors.push_back(car(12, 0));
  plain.actors[0].r = plain.actors[0].g = plain.actors[0].b = 235;  // a white car
  const cv::Mat base = r.render(plain, front);
  for (ActorKind k : {ActorKind::kAmbulance, ActorKind::kPolice, ActorKind::kFiretruck}) {
    DynamicScene e = plain;
    e.actors[0].kind = k;
    e.actors[0].siren_on = true;
    const cv::Mat img = r.render(e, front);
    EXPECT_GT(changed_pixels(base, img), 300) << static_cast<int>(k);
    // The light bar flashes: two instants a quarter second apart differ.
    DynamicScene later = e;
    later.time_s = 0.25;
    EXPECT_GT(changed_pixels(img, r.render(later, front)), 0) << static_cast<int>(k);
    DynamicScene off = e;
    off.actors[0].siren_on = false;
    EXPECT_GT(changed_pixels(img, r.render(off, front)), 0) << static_cast<int>(k);
  }
}

TEST(SceneRenderer, JpegRoundTrip) {
  for (auto [w, h] : {std::pair{400, 225}, std::pair{1600, 900}}) {
    const SceneRenderer r(test_world(), RenderOptions{w, h});
    const auto cams = rig(w, h);
    const cv::Mat img = r.render(busy_frame(), cam(cams, Camera::kFront));
    ASSERT_EQ(img.type(), CV_8UC3);
    const std::string jpg = r.encode_jpeg(img);
    ASSERT_GT(jpg.size(), 100u);
    EXPECT_EQ(static_cast<unsigned char>(jpg[0]), 0xFF);
    EXPECT_EQ(static_cast<unsigned char>(jpg[1]), 0xD8);
    image::JpegCodec codec;
    const cv::Mat dec = codec.decode(jpg, "render");
    ASSERT_FALSE(dec.empty());
    EXPECT_EQ(dec.cols, w);
    EXPECT_EQ(dec.rows, h);
    // Quality 20 is lossy but close.
    EXPECT_LT(cv::norm(dec, img, cv::NORM_L1) / (w * h * 3.0), 12.0);
  }
}

TEST(SceneRenderer, RejectsMismatchedCameraAndBadOptions) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto big = rig(1600, 900);
  try {
    (void)r.render(DynamicScene{}, cam(big, Camera::kFront));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_EQ(e.field(), "image_width");
    EXPECT_EQ(e.file(), "CAM_FRONT");
  }
  EXPECT_THROW(SceneRenderer(StaticScene{}, RenderOptions{0, 0}), Error);
  EXPECT_THROW(SceneRenderer(StaticScene{}, RenderOptions{400, 225, 0}), Error);
}

TEST(SceneRenderer, WeatherChangesTheSkyAndNonFiniteInputIsIgnored) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto cams = rig();
  const auto& front = cam(cams, Camera::kFront);
  DynamicScene day = busy_frame(), night = day, fog = day;
  night.sky.sun_altitude_deg = -30;
  fog.sky.fog_density = 90;
  const cv::Mat d = r.render(day, front), n = r.render(night, front), g = r.render(fog, front);
  EXPECT_GT(cv::mean(d)[0], cv::mean(n)[0] + 40);  // night is darker
  // Dense fog: the far road (just below the horizon, ~300 m) is close to the
  // sky at the horizon, the near road is not.
  DynamicScene fog_only;
  fog_only.sky = fog.sky;
  const cv::Mat fo = r.render(fog_only, front);
  const cv::Vec3d horizon_sky(fo.at<cv::Vec3b>(110, 200)), far(fo.at<cv::Vec3b>(114, 200)),
      near(fo.at<cv::Vec3b>(220, 200));
  EXPECT_LT(cv::norm(horizon_sky - far), 12.0);
  EXPECT_GT(cv::norm(horizon_sky - near), 40.0);
  EXPECT_GT(changed_pixels(d, g), 400 * 225 / 2);
  DynamicScene bad = day;
  bad.actors[0].center.x() = std::numeric_limits<double>::quiet_NaN();
  bad.actors[1].extent.y() = std::numeric_limits<double>::infinity();
  DynamicScene without = day;
  without.actors.erase(without.actors.begin(), without.actors.begin() + 2);
  EXPECT_TRUE(identical(r.render(bad, front), r.render(without, front)));
}

TEST(SceneRenderer, OutOfRangeInputsAreSafe) {
  StaticScene w = test_world();
  w.markings[0].width = 1e300;
  w.markings[1].polyline.emplace_back(1e200, 0.0, 0.0);
  w.ground.push_back(rect(SurfaceKind::kRoad, -1e9, 1e9, -1e9, 1e9));  // ignored: beyond 10,000 km
  const SceneRenderer r(w, RenderOptions{});
  const auto cams = rig();
  DynamicScene f = busy_frame();
  f.time_s = 1e15;
  f.actors[0].center.x() = 1e8;
  f.actors[1].extent = {1e6, 1e6, 1e6};  // an absurd box around everything: drawn, not a crash
  for (const auto& c : cams) EXPECT_EQ(r.render(f, c).size(), cv::Size(400, 225));
  Sensor far = cam(cams, Camera::kFront);
  far.world2sensor(0, 3) = 1e200;
  EXPECT_THROW((void)r.render(f, far), Error);
}

// Not asserted beyond the size: a contact sheet to look at (build/tests/).
TEST(SceneRenderer, WritesContactSheet) {
  const SceneRenderer r(test_world(), RenderOptions{});
  const auto cams = rig();
  const std::array<Camera, 6> layout = {Camera::kFrontLeft, Camera::kFront, Camera::kFrontRight,
                                        Camera::kBackLeft,  Camera::kBack,  Camera::kBackRight};
  std::vector<cv::Mat> sheets;
  image::JpegCodec codec;
  for (int weather = 0; weather < 3; ++weather) {
    DynamicScene f = busy_frame();
    if (weather == 1) f.sky = {8.0, 70.0, 35.0, 40.0};
    if (weather == 2) f.sky.sun_altitude_deg = -40.0;
    cv::Mat sheet(2 * 225, 3 * 400, CV_8UC3);
    for (int i = 0; i < 6; ++i) {
      const auto& c = cam(cams, layout[static_cast<std::size_t>(i)]);
      // Decode the JPEG so the sheet shows what a clip stores.
      const std::string jpg = r.encode_jpeg(r.render(f, c));
      cv::Mat view = codec.decode(jpg, c.name);
      cv::putText(view, c.name, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 2);
      cv::putText(view, c.name, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1);
      view.copyTo(sheet(cv::Rect((i % 3) * 400, (i / 3) * 225, 400, 225)));
    }
    sheets.push_back(sheet);
  }
  cv::Mat all;
  cv::vconcat(sheets, all);
  image::write_image("render_contact_sheet.jpg", all, 92);
  image::write_image("render_contact_sheet.png", all);
  // Emergency vehicles (sirens on) next to a plain car, seen from the front and the back.
  DynamicScene em;
  const ActorKind kinds[] = {ActorKind::kAmbulance, ActorKind::kPolice, ActorKind::kFiretruck, ActorKind::kCar};
  for (int i = 0; i < 4; ++i) {
    ActorBox a = car(14, -5.25 + 3.5 * i, kinds[i], 180.0);
    if (kinds[i] == ActorKind::kFiretruck) a.extent = {4.5, 1.3, 1.7};
    if (kinds[i] == ActorKind::kAmbulance) a.extent = {2.9, 1.2, 1.3};
    a.center.z() = a.extent.z();
    a.siren_on = true;
    em.actors.push_back(a);
    a.center.x() = -16;
    a.yaw_deg = 0.0;
    em.actors.push_back(a);
  }
  cv::Mat em_sheet;
  cv::vconcat(r.render(em, cam(cams, Camera::kFront)), r.render(em, cam(cams, Camera::kBack)), em_sheet);
  image::write_image("render_emergency.png", em_sheet);
  const SceneRenderer big(test_world(), RenderOptions{1600, 900});
  image::write_image("render_front_1600x900.png",
                     big.render(busy_frame(), cam(rig(1600, 900), Camera::kFront)));
}

}  // namespace
}  // namespace dmoe::synth
