// The agent seam of the closed loop: what an agent sees each 20 Hz tick and
// the control it answers, a registry of agents by name, and the built-ins.
//
// A model agent (the LibTorch Planner, plugged in by dmoe-train's side) is a
// WaypointPlanner wrapped in a DriveMoeAgent: the agent keeps the DriveMoE
// clock (agent_timing.h) and the PID (pid.h) and asks the planner for
// waypoints on inference ticks only, with the cameras re-encoded at JPEG q20,
// the proprio queue and the front history image. The Observation also
// carries this tick's Bench2Drive anno frame (dataset/anno_frame.h) so that
// the planner can build its sample exactly as `dmoe dataset build` does from
// a clip frame.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "dmoe/closed_loop/agent_timing.h"
#include "dmoe/closed_loop/config.h"
#include "dmoe/closed_loop/pid.h"
#include "dmoe/dataset/anno_frame.h"
#include "dmoe/dataset/camera_rig.h"

namespace dmoe::closed_loop {

// The ego's sensors as the anno frame has them (bench2drive-format.md §2.2):
// GNSS position (1.4 m behind the ego origin, no noise), compass theta
// (radians(yaw + 90)), speedometer, IMU (vehicle frame, gravity included).
struct EgoMeasurement {
  Vec2 gps = Vec2::Zero();
  double compass = 0.0;
  double speed = 0.0;
  dataset::Vec3 acceleration = dataset::Vec3::Zero();
  dataset::Vec3 angular_velocity = dataset::Vec3::Zero();
};

struct Observation {
  int tick = 0;       // 0 at the route's start, 20 Hz
  double time = 0.0;  // seconds since the start
  EgoMeasurement ego;
  // The route: far node of RoutePlanner(7.5 m, 25 m) on the sparse plan (the
  // target point, §6.2) with its command, and the near node of
  // RoutePlanner(4 m, 50 m) on the dense 1 m plan, all world x, y.
  Vec2 target_point = Vec2::Zero();
  dataset::Command command = dataset::Command::kLaneFollow;
  Vec2 near_point = Vec2::Zero();
  dataset::Command near_command = dataset::Command::kLaneFollow;
  // Only on ticks where the agent's needs_cameras() holds: the six cameras
  // (dataset::kAllCameras order, BGR, as rendered: not yet re-encoded) and
  // this tick's anno frame (its sensors give the cameras' calibration).
  std::vector<cv::Mat> cameras;
  std::optional<dataset::AnnoFrame> anno;

  bool has_cameras() const { return !cameras.empty(); }
  // A world point in the ego frame of this tick (x forward, y right).
  Vec2 to_ego(const Vec2& world) const;
};

class DrivingAgent {
 public:
  virtual ~DrivingAgent() = default;
  virtual std::string name() const = 0;
  virtual Control act(const Observation& obs) = 0;
  // Whether the harness must render the six cameras (and build the anno frame) at this tick.
  virtual bool needs_cameras(int /*tick*/) const { return false; }
  // True for the `expert`: the world's own ExpertDriver keeps driving the ego
  // and act() is not asked.
  virtual bool uses_world_expert() const { return false; }
  // The trajectory the agent last planned (ego frame of that tick), for the contact sheet.
  virtual std::optional<std::vector<Vec2>> predicted_trajectory() const { return std::nullopt; }
};

// The model seam: waypoints from one inference step's inputs.
struct PlannerInput {
  const Observation* obs = nullptr;
  std::vector<cv::Mat> cameras;       // the six cameras after the JPEG q20 round trip
  cv::Mat history_front;              // queue[-3]'s front image (re-encoded)
  std::vector<ProprioFrame> proprio;  // queue[1, 3, 5, 7, 9] in the current ego frame
};
class WaypointPlanner {
 public:
  virtual ~WaypointPlanner() = default;
  // 10 waypoints 0.1 s apart, ego frame (x forward, y right), de-normalized.
  virtual std::vector<Vec2> plan(const PlannerInput& in) = 0;
};

// DriveMoE's agent around a planner: the clock of agent_timing.h and the
// DriveMoeController of pid.h (the PID steps on inference ticks only).
class DriveMoeAgent : public DrivingAgent {
 public:
  DriveMoeAgent(std::string name, std::unique_ptr<WaypointPlanner> planner, const ClosedLoopConfig& cfg);
  std::string name() const override { return name_; }
  Control act(const Observation& obs) override;
  bool needs_cameras(int tick) const override { return timing_.needs_cameras(tick); }
  std::optional<std::vector<Vec2>> predicted_trajectory() const override;
  const AgentTiming& timing() const { return timing_; }

 private:
  std::string name_;
  std::unique_ptr<WaypointPlanner> planner_;
  AgentTiming timing_;
  DriveMoeController controller_;
  Control last_ = Control::full_brake();
  std::vector<Vec2> last_plan_;
};

// What a factory gets.
struct AgentContext {
  const ClosedLoopConfig* config = nullptr;
  std::string spec;  // the AGENT argument as given (a name, a checkpoint path ...)
};
using AgentMaker = std::function<std::unique_ptr<DrivingAgent>(const AgentContext&)>;

// Agents by name or by a predicate on the AGENT argument (e.g. "is a
// checkpoint file"). Built-ins: expert, constant-velocity, do-nothing.
class AgentFactory {
 public:
  // The built-ins registered.
  AgentFactory();
  void register_agent(std::string name, AgentMaker make, std::string help = "");
  void register_agent(std::function<bool(const std::string&)> matches, AgentMaker make, std::string help);
  bool knows(const std::string& spec) const;
  // Error(kUsage, "", "AGENT") naming the known agents for an unknown spec.
  std::unique_ptr<DrivingAgent> make(const AgentContext& ctx) const;
  std::vector<std::string> names() const;

 private:
  struct Entry {
    std::string name;
    std::function<bool(const std::string&)> matches;
    AgentMaker make;
    std::string help;
  };
  std::vector<Entry> entries_;
};

// The process-wide registry the CLI uses (executables add their agents at start-up).
AgentFactory& agent_registry();
inline void register_agent(std::string name, AgentMaker make, std::string help = "") {
  agent_registry().register_agent(std::move(name), std::move(make), std::move(help));
}

}  // namespace dmoe::closed_loop
