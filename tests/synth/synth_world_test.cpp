// End-to-end checks of a mini-like synthetic world: every scenario type once
// (150 frames each, small images and a coarse map to stay fast). The clips
// are read back with the dataset reader and checked for layout, physical
// consistency, geometry, commands, collisions and the truth sidecar.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "dmoe/core/file_io.h"
#include "dmoe/core/gzip.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/clip_name.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/dataset/hd_map.h"
#include "dmoe/synth/scenario.h"
#include "dmoe/synth/synth_runner.h"
#include "test_support.h"

namespace dmoe::synth {
namespace {
namespace fs = std::filesystem;
using dataset::AnnoFrame;
using dataset::BoxClass;

constexpr int kFrames = 150;

class SynthWorld : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>();
    SynthOptions o;
    o.out = dir_->path();
    o.preset = "mini";
    o.seed = 3;
    o.width = 96;
    o.height = 54;
    o.frames = kFrames;
    o.clips = static_cast<int>(scenario_catalog().size());
    o.map_step = 0.5;
    o.workers = 2;
    o.progress = 0;
    summary_ = new Json(run_synth(o));
    for (const auto& e : fs::directory_iterator(dir_->path()))
      if (e.is_directory() && e.path().filename() != "maps") clips_.push_back(e.path());
    std::sort(clips_.begin(), clips_.end());
  }
  static void TearDownTestSuite() {
    delete summary_;
    summary_ = nullptr;
    clips_.clear();
    dir_.reset();
  }
  static std::vector<AnnoFrame> read_clip(const fs::path& clip) {
    std::vector<AnnoFrame> out;
    dataset::AnnoReader reader;
    for (int i = 0; i < kFrames; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%05d.json.gz", i);
      out.push_back(reader.read(clip / "anno" / name));
    }
    return out;
  }
  static nlohmann::json truth(const fs::path& clip) {
    return nlohmann::json::parse(read_file(clip / "synth_truth.json"));
  }

  static std::unique_ptr<test::TempDir> dir_;
  static Json* summary_;
  static std::vector<fs::path> clips_;
};
std::unique_ptr<test::TempDir> SynthWorld::dir_;
Json* SynthWorld::summary_ = nullptr;
std::vector<fs::path> SynthWorld::clips_;

double wrap180(double a) {
  a = std::remainder(a, 360.0);
  return a;
}

TEST_F(SynthWorld, EveryScenarioTypeHasAClipWithTheBench2DriveLayout) {
  ASSERT_EQ(clips_.size(), scenario_catalog().size());
  std::set<std::string> types;
  for (const auto& c : clips_) {
    const std::string name = c.filename().string();
    ASSERT_NE(name.front(), '.') << "a staging folder was left behind: " << name;
    const auto parsed = dataset::try_parse_clip_name(name);
    ASSERT_TRUE(parsed.has_value()) << name;
    types.insert(parsed->scenario);
    for (int i = 0; i < kFrames; ++i) {
      char fn[32];
      std::snprintf(fn, sizeof fn, "%05d", i);
      ASSERT_TRUE(fs::is_regular_file(c / "anno" / (std::string(fn) + ".json.gz"))) << name << " " << fn;
      for (const auto& m : dataset::bench2drive_cameras())
        ASSERT_TRUE(
            fs::is_regular_file(c / "camera" / dataset::camera_folder(m.id) / (std::string(fn) + ".jpg")))
            << name << " " << dataset::camera_folder(m.id) << " " << fn;
    }
    EXPECT_FALSE(fs::exists(c / "anno" / "00150.json.gz"));
    EXPECT_TRUE(fs::is_regular_file(c / "synth_truth.json"));
    // JPEG magic.
    const std::string jpg = read_file(c / "camera" / "rgb_back_left" / "00010.jpg");
    ASSERT_GE(jpg.size(), 4u);
    EXPECT_EQ(static_cast<unsigned char>(jpg[0]), 0xFF);
    EXPECT_EQ(static_cast<unsigned char>(jpg[1]), 0xD8);
  }
  for (const auto& s : scenario_catalog()) EXPECT_TRUE(types.count(s.name)) << s.name;
  EXPECT_TRUE(fs::is_regular_file(dir_->path() / "synth_manifest.json"));
  for (const auto& t : (*summary_)["towns"]) {
    EXPECT_TRUE(fs::is_regular_file(dir_->path() / "maps" / (t.get<std::string>() + "_HD_map.npz")));
  }
}

TEST_F(SynthWorld, TheDatasetReaderReadsEveryFrame) {
  for (const auto& c : clips_) {
    const auto frames = read_clip(c);
    ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
    for (const auto& f : frames) {
      ASSERT_FALSE(f.boxes.empty());
      EXPECT_EQ(f.boxes[0].cls, BoxClass::kEgoVehicle);
      EXPECT_EQ(f.sensors.size(), 13u);
      for (const auto& m : dataset::bench2drive_cameras()) {
        const auto* s = f.find_sensor(dataset::camera_sensor(m.id));
        ASSERT_NE(s, nullptr);
        EXPECT_EQ(s->image_width, 96);
        EXPECT_EQ(s->image_height, 54);
        EXPECT_DOUBLE_EQ(s->fov, m.fov_deg);
      }
      EXPECT_NE(f.find_sensor("TOP_DOWN"), nullptr);
      EXPECT_NE(f.find_sensor("LIDAR_TOP"), nullptr);
      EXPECT_NE(f.find_sensor("RADAR_BACK_RIGHT"), nullptr);
    }
  }
}

TEST_F(SynthWorld, NoNaNAndTheRealFramesKeyOrderAndTypes) {
  // Python compares the key order of every box class and sensor kind with the
  // real Bench2Drive frame of the fixtures, and the value types.
  const std::string py = R"PY(
import gzip, json, sys, math
real = json.load(open(sys.argv[1]))
def sig(b):
    return (b['class'], b.get('state'), 'trigger_volume_location' in b)
ref = {}
for b in real['bounding_boxes']:
    ref.setdefault(sig(b), list(b.keys()))
seen = set()
for path in sys.argv[2:]:
    text = gzip.open(path, 'rt').read()
    assert 'NaN' not in text and 'Infinity' not in text, path
    d = json.loads(text)
    assert list(d.keys()) == list(real.keys()), (path, list(d.keys()))
    assert list(d['weather'].keys()) == list(real['weather'].keys())
    assert list(d['sensors'].keys()) == list(real['sensors'].keys()), list(d['sensors'].keys())
    for n, s in d['sensors'].items():
        assert list(s.keys()) == list(real['sensors'][n].keys()), n
        if 'image_size_x' in s:
            assert isinstance(s['image_size_x'], int) and isinstance(s['fov'], float)
    for k in ('command_near', 'command_far', 'next_command'):
        assert isinstance(d[k], int) and d[k] in (1, 2, 3, 4, 5, 6), (k, d[k])
    for k in ('x', 'y', 'theta', 'speed', 'throttle', 'steer', 'brake'):
        assert isinstance(d[k], float), k
    assert isinstance(d['should_brake'], bool) and isinstance(d['reverse'], bool)
    for b in d['bounding_boxes']:
        s = sig(b)
        seen.add(s)
        assert isinstance(b['id'], str)
        if s in ref:
            assert list(b.keys()) == ref[s], (s, list(b.keys()), ref[s])
        if b['class'] == 'ego_vehicle':
            assert b['semantic_tags'] == [[14]], b['semantic_tags']
        if b['class'] == 'traffic_light':
            assert isinstance(b['state'], int) and b['state'] in (0, 1, 2, 3, 4)
        if b['class'] == 'vehicle':
            assert isinstance(b['light_state'], str) and isinstance(b['num_points'], int)
            if b['state'] == 'static':
                assert 'color' not in b and 'base_type' not in b and b['type_id'].startswith('/Game/')
        if b['class'] == 'walker':
            assert list(b.keys()) == ['class', 'id', 'location', 'rotation', 'bbx_loc', 'center', 'extent',
                'world_cord', 'semantic_tags', 'type_id', 'gender', 'age', 'num_points', 'distance', 'speed',
                'bone', 'road_id', 'lane_id', 'section_id', 'world2ped'], list(b.keys())
            assert all(len(seg) == 2 and len(seg[0]) == 3 for seg in b['bone'])
        for k in ('road_id', 'lane_id', 'section_id'):
            assert isinstance(b[k], int)
# Every class of the real frame also occurs in the synthetic frames.
missing = set(ref) - seen
assert not missing, missing
assert ('walker', None, False) in seen
print('ok')
)PY";
  std::string args = "'" + test::real_frame_json().string() + "'";
  // A sample of frames from every clip.
  for (const auto& c : clips_)
    for (int i : {0, 37, 74, 111, 149}) {
      char fn[32];
      std::snprintf(fn, sizeof fn, "%05d.json.gz", i);
      args += " '" + (c / "anno" / fn).string() + "'";
    }
  const auto r = test::run_python(py, args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "ok\n");
}

TEST_F(SynthWorld, EgoMotionIsPhysicallyConsistent) {
  for (const auto& c : clips_) {
    const auto fr = read_clip(c);
    const std::string clip = c.filename().string();
    for (int k = 0; k < kFrames; ++k) {
      const AnnoFrame& f = fr[static_cast<std::size_t>(k)];
      const auto& e = f.ego();
      // theta matches the heading: CARLA yaw = degrees(theta) - 90, theta in [0, 2 pi).
      ASSERT_GE(f.theta, 0.0);
      ASSERT_LT(f.theta, 2.0 * M_PI);
      EXPECT_NEAR(wrap180(f.theta * 180.0 / M_PI - 90.0 - e.rotation.z()), 0.0, 1e-6) << clip << " " << k;
      // x/y: the GNSS, 1.4 m behind the origin.
      const double yaw = e.rotation.z() * M_PI / 180.0;
      EXPECT_NEAR(f.x, e.location.x() - 1.4 * std::cos(yaw), 1e-6);
      EXPECT_NEAR(f.y, e.location.y() - 1.4 * std::sin(yaw), 1e-6);
      EXPECT_NEAR(e.speed, f.speed, 1e-12);
      EXPECT_NEAR(f.acceleration.z(), 9.81, 1e-9);
      // Lateral acceleration = v * yaw rate.
      EXPECT_NEAR(f.acceleration.y(), f.speed * f.angular_velocity.z(), 1e-6);
      EXPECT_GE(f.throttle, 0.0);
      EXPECT_LE(f.throttle, 1.0);
      EXPECT_GE(f.brake, 0.0);
      EXPECT_LE(f.brake, 1.0);
      EXPECT_LE(std::abs(f.steer), 1.0);
      if (k == 0) continue;
      const AnnoFrame& p = fr[static_cast<std::size_t>(k - 1)];
      const double dist = (e.location - p.ego().location).head<2>().norm();
      // speed = |d position| / dt (dt = 0.1 s, 10 Hz), up to the speed change within the frame.
      EXPECT_NEAR(dist / 0.1, 0.5 * (f.speed + p.speed), 0.03 + 0.01 * f.speed + 0.02 * std::abs(f.acceleration.x()))
          << clip << " frame " << k;
      EXPECT_NEAR(f.speed, dist / 0.1, 0.05 + 0.06 * std::abs(f.acceleration.x()) + 0.01 * f.speed)
          << clip << " frame " << k;
      // The IMU (means over the frame interval): heading change = yaw rate (rad/s, + = right),
      // speed change = longitudinal acceleration.
      const double dyaw = wrap180(e.rotation.z() - p.ego().rotation.z()) * M_PI / 180.0;
      EXPECT_NEAR(dyaw / 0.1, f.angular_velocity.z(), 1e-6) << clip << " " << k;
      EXPECT_NEAR((f.speed - p.speed) / 0.1, f.acceleration.x(), 1e-6) << clip << " " << k;
      EXPECT_LT(std::abs(f.angular_velocity.z()), 1.2);  // plausible for a car
      EXPECT_LT(std::abs(f.acceleration.x()), 8.5);
    }
  }
}

TEST_F(SynthWorld, BoxesAndSensorsHaveConsistentGeometry) {
  for (const auto& c : clips_) {
    const auto fr = read_clip(c);
    for (int k = 0; k < kFrames; k += 7) {
      const AnnoFrame& f = fr[static_cast<std::size_t>(k)];
      const auto& ego = f.ego();
      const dataset::Mat4 e2w = dataset::carla_transform(ego.location, ego.rotation);
      for (const auto& b : f.boxes) {
        EXPECT_GT(b.extent.minCoeff(), 0.0);
        if (&b != &f.boxes[0]) {
          EXPECT_NEAR(b.distance, (b.location - ego.location).head<2>().norm(), 1e-6);
          EXPECT_LE(b.distance, 100.0);
        }
        if (b.has_world2local && b.cls != BoxClass::kTrafficLight) {
          const dataset::Mat4 tw = dataset::carla_transform(b.location, b.rotation);
          EXPECT_LT((b.world2local * tw - dataset::Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-9);
        }
        if (!b.world_cord.empty()) {
          ASSERT_EQ(b.world_cord.size(), 8u);
          dataset::Vec3 mean = dataset::Vec3::Zero();
          for (const auto& v : b.world_cord) mean += v / 8.0;
          EXPECT_LT((mean - b.center).norm(), 1e-9);
          // Corner 0 is (+x,+y,+z), corner 7 (-x,-y,-z): their distance is the box diagonal.
          EXPECT_NEAR((b.world_cord[0] - b.world_cord[7]).norm(), 2.0 * b.extent.norm(), 1e-9);
          const dataset::Vec3 local0 = dataset::transform_point(b.world2local, b.world_cord[0]) - b.bbx_loc;
          EXPECT_LT((local0 - b.extent).norm(), 1e-9);
        }
      }
      for (const auto& s : f.sensors) {
        // world2sensor = inv(sensor2ego) * world2ego (§2.1).
        const dataset::Mat4 expect = dataset::rigid_inverse(s.sensor2ego) * ego.world2local;
        EXPECT_LT((s.world2sensor - expect).cwiseAbs().maxCoeff(), 1e-9) << s.name;
        EXPECT_LT((ego.world2local * e2w - dataset::Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-9);
        if (s.kind == dataset::SensorKind::kCamera) {
          EXPECT_NEAR(s.intrinsic(0, 0), 96.0 / (2.0 * std::tan(s.fov * M_PI / 360.0)), 1e-9);
          EXPECT_DOUBLE_EQ(s.intrinsic(0, 2), 48.0);
          EXPECT_DOUBLE_EQ(s.intrinsic(1, 2), 27.0);
        }
      }
      const auto* back = f.find_sensor("CAM_BACK");
      ASSERT_NE(back, nullptr);
      EXPECT_DOUBLE_EQ(back->fov, 110.0);
      EXPECT_NEAR(f.find_sensor("LIDAR_TOP")->sensor2ego(0, 3), -0.39, 1e-12);
    }
  }
}

// 2D oriented boxes overlap (separating axis test), each shrunk by `margin`.
bool boxes_overlap(const dataset::BoundingBox& a, const dataset::BoundingBox& b, double margin) {
  auto corners = [&](const dataset::BoundingBox& x) {
    const double yaw = x.rotation.z() * M_PI / 180.0;
    const Eigen::Vector2d f(std::cos(yaw), std::sin(yaw)), r(-std::sin(yaw), std::cos(yaw));
    const Eigen::Vector2d c = x.center.head<2>();
    const double ex = x.extent.x() - margin, ey = x.extent.y() - margin;
    return std::array<Eigen::Vector2d, 4>{c + ex * f + ey * r, c + ex * f - ey * r, c - ex * f - ey * r,
                                          c - ex * f + ey * r};
  };
  const auto ca = corners(a), cb = corners(b);
  for (const auto* poly : {&ca, &cb}) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d e = (*poly)[(i + 1) % 4] - (*poly)[i];
      const Eigen::Vector2d n(-e.y(), e.x());
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const auto& p : ca) amin = std::min(amin, n.dot(p)), amax = std::max(amax, n.dot(p));
      for (const auto& p : cb) bmin = std::min(bmin, n.dot(p)), bmax = std::max(bmax, n.dot(p));
      if (amax < bmin || bmax < amin) return false;
    }
  }
  return true;
}

TEST_F(SynthWorld, TheExpertNeverCollides) {
  for (const auto& c : clips_) {
    const auto fr = read_clip(c);
    for (int k = 0; k < kFrames; ++k) {
      const AnnoFrame& f = fr[static_cast<std::size_t>(k)];
      for (std::size_t i = 1; i < f.boxes.size(); ++i) {
        const auto& b = f.boxes[i];
        if (b.cls == BoxClass::kTrafficLight || (b.cls == BoxClass::kTrafficSign && b.has_trigger_volume)) continue;
        EXPECT_FALSE(boxes_overlap(f.ego(), b, 0.05))
            << c.filename().string() << " frame " << k << " ego overlaps " << b.type_id << " id " << b.id;
      }
    }
  }
}

TEST_F(SynthWorld, RouteCommandsAndTargets) {
  for (const auto& c : clips_) {
    const auto fr = read_clip(c);
    std::set<int> seen;
    for (const auto& f : fr) {
      const Eigen::Vector2d gps(f.x, f.y);
      const double near = (Eigen::Vector2d(f.x_command_near, f.y_command_near) - gps).norm();
      const double far = (Eigen::Vector2d(f.x_command_far, f.y_command_far) - gps).norm();
      EXPECT_LT(near, 12.0) << c.filename().string();
      EXPECT_LT(far, 80.0) << c.filename().string();
      EXPECT_DOUBLE_EQ(f.x_target, f.x_command_far);
      EXPECT_DOUBLE_EQ(f.y_target, f.y_command_far);
      seen.insert(static_cast<int>(f.command_near));
    }
    const std::string name = c.filename().string();
    auto starts = [&](const char* p) { return name.rfind(p, 0) == 0; };
    if (starts("SignalizedJunctionLeftTurn") || starts("NonSignalizedJunctionLeftTurn")) {
      EXPECT_TRUE(seen.count(1)) << name << ": LEFT expected";
    }
    if (starts("SignalizedJunctionRightTurn")) {
      EXPECT_TRUE(seen.count(2)) << name << ": RIGHT expected";
    }
    if (starts("HighwayExit")) {
      EXPECT_TRUE(seen.count(6)) << name << ": CHANGELANERIGHT expected";
    }
    if (starts("LaneChange")) {
      EXPECT_TRUE(seen.count(5) || seen.count(6)) << name;
    }
    if (starts("NoScenario") || starts("Accident_")) {
      EXPECT_TRUE(seen.count(4)) << name;
    }
  }
}

TEST_F(SynthWorld, EachScenarioShowsItsIntendedManeuverInTheTruth) {
  EXPECT_TRUE((*summary_)["intended_ok"].get<bool>()) << (*summary_)["intended_failed"].dump();
  static const std::set<std::string> kCameras = {"NULL", "CAM_FRONT_LEFT", "CAM_FRONT_RIGHT",
                                                 "CAM_BACK",  "CAM_BACK_LEFT",  "CAM_BACK_RIGHT"};
  for (const auto& c : clips_) {
    const auto t = truth(c);
    const auto fr = read_clip(c);
    EXPECT_EQ(t["clip"], c.filename().string());
    EXPECT_EQ(t["ego_id"], fr[0].ego().id);
    ASSERT_EQ(t["labels"].size(), static_cast<std::size_t>(kFrames));
    std::set<std::string> seen;
    for (std::size_t k = 0; k < t["labels"].size(); ++k) {
      const auto& l = t["labels"][k];
      EXPECT_EQ(l["frame"].get<std::size_t>(), k);
      seen.insert(l["maneuver"].get<std::string>());
      EXPECT_TRUE(kCameras.count(l["critical_camera"].get<std::string>()));
      for (const auto& id : l["actors"]) EXPECT_TRUE(id.is_string());
    }
    ASSERT_FALSE(t["intended_maneuvers"].empty());
    for (const auto& m : t["intended_maneuvers"])
      EXPECT_TRUE(seen.count(m.get<std::string>())) << c.filename().string() << " lacks " << m;
  }
}

TEST_F(SynthWorld, EmergencyVehiclesHaveSirensAndTrafficLightsCycle) {
  bool saw_ev = false, saw_red = false, saw_green = false, saw_affecting = false;
  for (const auto& c : clips_) {
    const std::string name = c.filename().string();
    const auto fr = read_clip(c);
    for (const auto& f : fr) {
      for (const auto& b : f.boxes) {
        if (b.cls == BoxClass::kVehicle && dataset::is_emergency_vehicle(b.type_id) && !b.is_static_vehicle()) {
          saw_ev = true;
          const std::uint32_t m = static_cast<std::uint32_t>(std::stoul(b.light_state));
          EXPECT_EQ(m & (512u | 1024u), 512u | 1024u) << b.light_state;  // Special1 | Special2 (sirens)
        }
        if (b.cls == BoxClass::kTrafficLight) {
          saw_red |= b.light == dataset::TrafficLightState::kRed;
          saw_green |= b.light == dataset::TrafficLightState::kGreen;
          saw_affecting |= b.affects_ego;
        }
      }
    }
  }
  EXPECT_TRUE(saw_ev);
  EXPECT_TRUE(saw_red);
  EXPECT_TRUE(saw_green);
  EXPECT_TRUE(saw_affecting);
}

TEST_F(SynthWorld, TheWrittenMapLoadsWithTheDatasetReader) {
  for (const auto& t : (*summary_)["towns"]) {
    const auto p = dir_->path() / "maps" / (t.get<std::string>() + "_HD_map.npz");
    const dataset::HdMap m = dataset::load_hd_map(p);
    EXPECT_GT(m.roads.size(), 40u);
    std::size_t centers = 0, junction_centers = 0;
    for (const auto& r : m.roads)
      for (const auto& l : r.lanes)
        for (const auto& s : l.segments)
          if (s.is_center()) {
            ++centers;
            junction_centers += s.topology_type == dataset::TopologyType::kJunction;
          }
    EXPECT_GT(centers, 60u);
    EXPECT_GT(junction_centers, 20u);
  }
}

}  // namespace
}  // namespace dmoe::synth
