#include "clip_generator.h"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "dmoe/core/error.h"
#include "dmoe/core/gzip.h"
#include "dmoe/dataset/anno_writer.h"
#include "dmoe/dataset/camera_rig.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/labels/truth.h"
#include "dmoe/synth/anno_builder.h"
#include "dmoe/synth/clip_world.h"
#include "dmoe/synth/route_planner.h"
#include "dmoe/synth/scenario.h"
#include "dmoe/synth/weather_presets.h"
#include "dmoe/synth/world_scene.h"
#include "synth_math.h"

namespace dmoe::synth {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kStep = 0.05;  // internal step; two per 10 Hz frame (§1.3)

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Plain write inside the clip's staging folder (the folder is renamed into place when complete).
void write_plain(const fs::path& p, std::string_view data) {
  const std::string name = p.string();
  const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw Error(ExitCode::kCantCreate, name, "", std::string("cannot create: ") + std::strerror(errno));
  std::size_t put = 0;
  while (put < data.size()) {
    const ssize_t n = ::write(fd, data.data() + put, data.size() - put);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw Error(ExitCode::kIoErr, name, "", std::string("write failed: ") + std::strerror(e));
    }
    put += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0)
    throw Error(ExitCode::kIoErr, name, "", std::string("close failed: ") + std::strerror(errno));
}

// Footprints of two boxes overlap (2D separating axes), each shrunk by `margin`.
bool footprints_overlap(const dataset::BoundingBox& a, const dataset::BoundingBox& b, double margin) {
  auto corners = [&](const dataset::BoundingBox& x) {
    const double yaw = x.rotation.z() * kRadPerDeg;
    const Vec2 f = heading_vec(yaw), r = right_vec(yaw), c = x.center.head<2>();
    const double ex = x.extent.x() - margin, ey = x.extent.y() - margin;
    return std::array<Vec2, 4>{c + ex * f + ey * r, c + ex * f - ey * r, c - ex * f - ey * r,
                               c - ex * f + ey * r};
  };
  const auto ca = corners(a), cb = corners(b);
  for (const auto* poly : {&ca, &cb}) {
    for (int i = 0; i < 4; ++i) {
      const Vec2 e = (*poly)[static_cast<std::size_t>((i + 1) % 4)] - (*poly)[static_cast<std::size_t>(i)];
      const Vec2 n(-e.y(), e.x());
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const auto& p : ca) amin = std::min(amin, n.dot(p)), amax = std::max(amax, n.dot(p));
      for (const auto& p : cb) bmin = std::min(bmin, n.dot(p)), bmax = std::max(bmax, n.dot(p));
      if (amax < bmin || bmax < amin) return false;
    }
  }
  return true;
}

bool ego_collides(const dataset::AnnoFrame& f) {
  for (std::size_t i = 1; i < f.boxes.size(); ++i) {
    const auto& b = f.boxes[i];
    if (b.cls == dataset::BoxClass::kTrafficLight ||
        (b.cls == dataset::BoxClass::kTrafficSign && b.has_trigger_volume))
      continue;
    if (b.distance < 12.0 && footprints_overlap(f.boxes[0], b, 0.05)) return true;
  }
  return false;
}

std::string frame_name(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%05d", i);  // f'{frame:05}' (§1.1)
  return buf;
}

// The critical view of the frame as DriveMoE's camera rules define it
// (drivemoe-implementation.md §2.2, with the segment patterns of the released
// labels in §2.3), decided from what the world knows (the maneuver the expert
// is executing, the true actors), never from the Bench2Drive files:
//  1. turning in a junction: the front-side camera toward the exit;
//  2. a lane change into a same-direction lane: the rear-side camera of that
//     side; occupying the opposing lane (going out, passing, coming back): the
//     front-side camera of that side (AccidentTwoWays: FL while out, FR back);
//     passing beside an obstacle in a same-direction lane is no lane change
//     (NULL, the gap between BL and BR in the released Accident labels);
//  3. merging / exiting / a cut-in: the side camera facing the merge point;
//  4. an emergency vehicle: the camera that sees it best;
//  5. anything else (following, stopping, braking, yielding): NULL.
labels::CameraLabel critical_camera(const World& w, const Activity& act,
                                    const std::vector<dataset::Sensor>& sensors) {
  using labels::CameraLabel;
  auto by_actor = [&](const Vec3& p) -> CameraLabel {
    std::optional<dataset::Camera> best;
    double best_score = 1e9;
    for (dataset::Camera c : dataset::kAllCameras) {
      const dataset::Sensor& s = sensors[static_cast<std::size_t>(c)];
      const double b = std::abs(dataset::bearing_deg(s, p));
      const double score = b - s.fov / 2.0;  // < 0 inside the view; most central wins
      if (score < best_score) {
        best_score = score;
        best = c;
      }
    }
    // The front view is always an input, never the pick.
    return best ? labels::camera_label_of(*best).value_or(CameraLabel::kNull) : CameraLabel::kNull;
  };
  const std::string& m = act.maneuver;
  if (m == "turn_left_in_junction" || m == "merge_into_highway" || m == "cut_in_from_left" ||
      m == "lane_change_left_opposite_direction" || (m == "pass_obstacle" && act.opposite_lane))
    return CameraLabel::kFrontLeft;
  if (m == "turn_right_in_junction" || m == "exit_highway" || m == "cut_in_from_right" ||
      (m == "return_right" && act.opposite_lane))
    return CameraLabel::kFrontRight;
  if (m == "lane_change_left_same_direction" || m == "parking_exit") return CameraLabel::kBackLeft;
  if (m == "lane_change_right_same_direction" || m == "return_right") return CameraLabel::kBackRight;
  if (m == "yield_emergency_from_back_left" || m == "yield_emergency_from_back_right") {
    for (int idx : act.actors) {
      if (idx <= 0 || idx >= static_cast<int>(w.actors().size())) continue;
      const Actor& a = w.actor(idx);
      if (a.alive) return by_actor(Vec3(a.pos.x(), a.pos.y(), a.z + a.bbx_loc.z()));
    }
  }
  return CameraLabel::kNull;
}

}  // namespace

ClipResult generate_clip(const Town& town, const CameraRenderer& renderer, const ClipSpec& spec,
                         const fs::path& out_dir, int width, int height) {
  ClipResult res;
  res.spec = spec;
  StageTimes& t = res.times;
  auto t0 = Clock::now();

  ClipWorld cw(town, spec, width, height);
  World& world = cw.world;
  const dataset::Weather& weather = cw.weather;
  const std::unique_ptr<Scenario>& scenario = cw.scenario;
  const ExpertDriver& ego = *cw.ego;
  res.intended = scenario->intended();
  TcpRoutePlanner near_planner(4.0, 50.0), far_planner(7.5, 25.0);
  near_planner.set_route(cw.dense);
  far_planner.set_route(cw.sparse);
  const AnnoBuilder& anno = cw.anno;

  // Staging folder.
  const std::string name = spec.name();
  const fs::path final_dir = out_dir / name;
  const fs::path stage = out_dir / ("." + name + ".partial");
  std::error_code ec;
  fs::remove_all(stage, ec);
  fs::create_directories(stage / "anno", ec);
  for (dataset::Camera c : dataset::kAllCameras)
    fs::create_directories(stage / "camera" / dataset::camera_folder(c), ec);
  if (ec)
    throw Error(ExitCode::kCantCreate, stage.string(), "", "cannot create the clip folder: " + ec.message());

  labels::SynthTruth truth;
  std::map<std::string, int> seen;
  t.simulate += since(t0);

  world.prime(kStep);
  ImuSample imu;
  imu.accel = world.ego().accel;
  imu.yaw_rate = world.ego().yaw_rate;
  for (int frame = 0; frame < spec.frames; ++frame) {
    t0 = Clock::now();
    if (frame > 0) {
      const double yaw0 = world.ego().yaw, v0 = world.ego().speed;
      world.step(kStep);
      world.step(kStep);
      imu.accel = (world.ego().speed - v0) / (2.0 * kStep);
      imu.yaw_rate = (world.ego().yaw - yaw0) / (2.0 * kStep);
    }
    const Actor& e = world.ego();
    const Vec2 gps = gnss_position(e);
    PlannerOutput plan;
    plan.near = near_planner.run_step(gps);
    plan.far = far_planner.run_step(gps);
    plan.next_command = plan.far.cmd;
    dataset::AnnoFrame f = anno.build(world, ego, plan, imu, frame);

    Activity act = ego.activity();
    if (auto o = scenario->override_label(world, ego)) act = *o;
    labels::TruthFrame& tf = truth.labels.emplace_back();
    tf.frame = frame;
    tf.maneuver = act.maneuver;
    for (int idx : act.actors)
      if (idx > 0 && idx < static_cast<int>(world.actors().size()))
        tf.actors.push_back(std::to_string(world.actor(idx).id));
    for (int l : act.lights) tf.actors.push_back(std::to_string(anno.light_id(l)));
    for (int s : act.signs) tf.actors.push_back(std::to_string(anno.sign_id(s)));
    tf.critical_camera = labels::camera_label_name(critical_camera(world, act, f.sensors));
    tf.opposite_lane = act.opposite_lane;
    ++seen[act.maneuver];
    if (ego_collides(f)) ++res.collision_frames;
    const DynamicScene scene = snapshot_scene(world, weather);
    t.simulate += since(t0);

    t0 = Clock::now();
    const std::string gz = gzip_compress(dataset::write_anno_json(f), 6);
    t.encode += since(t0);
    std::string jpgs[dataset::kCameraCount];
    for (std::size_t c = 0; c < dataset::kCameraCount; ++c)
      jpgs[c] = renderer.render_jpeg(scene, f.sensors[c], t.render, t.encode);

    t0 = Clock::now();
    const std::string fn = frame_name(frame);
    write_plain(stage / "anno" / (fn + ".json.gz"), gz);
    for (std::size_t c = 0; c < dataset::kCameraCount; ++c)
      write_plain(stage / "camera" / dataset::camera_folder(dataset::kAllCameras[c]) / (fn + ".jpg"),
                  jpgs[c]);
    t.write += since(t0);
  }

  t0 = Clock::now();
  res.frames = spec.frames;
  res.maneuver_frames = seen;
  res.intended_ok = true;
  for (const auto& m : res.intended) res.intended_ok &= seen.count(m) > 0;

  truth.clip = name;
  truth.scenario = spec.scenario;
  truth.town = spec.town;
  truth.route_id = spec.route_id;
  truth.weather_id = spec.weather_id;
  truth.seed = spec.seed;
  truth.fps = 10;
  truth.frames = spec.frames;
  truth.ego_id = std::to_string(world.ego().id);
  truth.intended_maneuvers = res.intended;
  for (const auto& [role, idx] : scenario->roles) {
    std::vector<std::string>& ids = truth.roles.emplace_back(role, std::vector<std::string>{}).second;
    for (int i : idx) ids.push_back(std::to_string(world.actor(i).id));
  }
  for (const auto& [m, n] : seen) truth.maneuver_frames.emplace_back(m, static_cast<std::uint64_t>(n));
  truth.collision_frames = res.collision_frames;
  write_plain(stage / labels::kTruthFile, labels::format_truth(truth));
  fs::remove_all(final_dir, ec);
  fs::rename(stage, final_dir, ec);
  if (ec)
    throw Error(ExitCode::kIoErr, final_dir.string(), "", "cannot move the clip into place: " + ec.message());
  t.write += since(t0);
  return res;
}

}  // namespace dmoe::synth
