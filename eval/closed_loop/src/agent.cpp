#include "dmoe/closed_loop/agent.h"

#include <algorithm>
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/dataset/geometry.h"

namespace dmoe::closed_loop {

Vec2 Observation::to_ego(const Vec2& world) const {
  return dataset::world_to_ego_2d(world, ego.gps, ego.compass);
}

// ---- DriveMoeAgent ----

DriveMoeAgent::DriveMoeAgent(std::string name, std::unique_ptr<WaypointPlanner> planner,
                             const ClosedLoopConfig& cfg)
    : name_(std::move(name)), planner_(std::move(planner)), timing_(cfg.timing), controller_(cfg.drivemoe) {}

Control DriveMoeAgent::act(const Observation& obs) {
  TickRecord rec;
  rec.tick = obs.tick;
  rec.position = obs.ego.gps;
  rec.compass = obs.ego.compass;
  rec.speed = obs.ego.speed;
  std::vector<cv::Mat> cams;
  if (obs.has_cameras()) {
    for (const cv::Mat& m : obs.cameras) cams.push_back(reencode_jpeg(m, timing_.config().jpeg_quality));
    rec.front = cams[static_cast<std::size_t>(dataset::Camera::kFront)];
  }
  timing_.push(std::move(rec));
  if (timing_.in_warmup(obs.tick)) return last_ = Control::full_brake();
  if (!timing_.is_inference_tick(obs.tick)) return last_;
  PlannerInput in;
  in.obs = &obs;
  in.cameras = std::move(cams);
  in.history_front = timing_.history_front();
  in.proprio = timing_.proprio();
  last_plan_ = planner_->plan(in);
  last_ = controller_.control(last_plan_, obs.ego.speed);
  return last_;
}

std::optional<std::vector<Vec2>> DriveMoeAgent::predicted_trajectory() const {
  if (last_plan_.empty()) return std::nullopt;
  return last_plan_;
}

// ---- built-ins ----

namespace {

// The world's ExpertDriver drives; the harness never asks act().
class ExpertAgent : public DrivingAgent {
 public:
  std::string name() const override { return "expert"; }
  Control act(const Observation&) override { return {}; }
  bool uses_world_expert() const override { return true; }
};

// Full brake every tick.
class DoNothingAgent : public DrivingAgent {
 public:
  std::string name() const override { return "do-nothing"; }
  Control act(const Observation&) override { return Control::full_brake(); }
};

// Keeps the speed and heading of its first tick: waypoints along the line of
// the first tick's heading, spaced so that the DriveMoE controller's v_des is
// the first tick's speed, re-expressed in the current ego frame each 10 Hz step.
class ConstantVelocityAgent : public DrivingAgent {
 public:
  explicit ConstantVelocityAgent(const ClosedLoopConfig& cfg) : controller_(cfg.drivemoe) {}
  std::string name() const override { return "constant-velocity"; }
  Control act(const Observation& obs) override {
    if (obs.tick == 0) {
      origin_ = obs.ego.gps;
      compass_ = obs.ego.compass;
      v0_ = obs.ego.speed;
    }
    if (obs.tick % 2 != 0) return last_;
    // The line of the first tick, from the current position's foot point on.
    const Vec2 here = dataset::world_to_ego_2d(obs.ego.gps, origin_, compass_);
    // Spacing such that the controller's v_des = factor * |wp[to] - wp[from]| equals v0.
    const DriveMoeControllerConfig& c = controller_.config();
    const double spacing = std::max(v0_, 0.0) / (c.speed_factor * (c.speed_wp_to - c.speed_wp_from));
    plan_.clear();
    for (int i = 1; i <= 10; ++i) {
      const Vec2 p0(here.x() + spacing * i, 0.0);
      plan_.push_back(obs.to_ego(dataset::ego_to_world_2d(p0, origin_, compass_)));
    }
    last_ = controller_.control(plan_, obs.ego.speed);
    return last_;
  }
  std::optional<std::vector<Vec2>> predicted_trajectory() const override { return plan_; }

 private:
  DriveMoeController controller_;
  Vec2 origin_ = Vec2::Zero();
  double compass_ = 0.0, v0_ = 0.0;
  Control last_;
  std::vector<Vec2> plan_;
};

}  // namespace

AgentFactory::AgentFactory() {
  register_agent(
      "expert", [](const AgentContext&) { return std::make_unique<ExpertAgent>(); },
      "the world's expert driver drives the ego (expected DS near 100)");
  register_agent(
      "constant-velocity",
      [](const AgentContext& c) { return std::make_unique<ConstantVelocityAgent>(*c.config); },
      "keeps the initial speed and heading through the DriveMoE PID");
  register_agent(
      "do-nothing", [](const AgentContext&) { return std::make_unique<DoNothingAgent>(); }, "full brake");
}

void AgentFactory::register_agent(std::string name, AgentMaker make, std::string help) {
  const std::string n = name;
  entries_.push_back(
      {std::move(name), [n](const std::string& s) { return s == n; }, std::move(make), std::move(help)});
}

void AgentFactory::register_agent(std::function<bool(const std::string&)> matches, AgentMaker make,
                                  std::string help) {
  entries_.push_back({"", std::move(matches), std::move(make), std::move(help)});
}

bool AgentFactory::knows(const std::string& spec) const {
  return std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.matches(spec); });
}

std::unique_ptr<DrivingAgent> AgentFactory::make(const AgentContext& ctx) const {
  // Named entries first, then predicates, the latest registration winning.
  for (auto it = entries_.rbegin(); it != entries_.rend(); ++it)
    if (!it->name.empty() && it->matches(ctx.spec)) return it->make(ctx);
  for (auto it = entries_.rbegin(); it != entries_.rend(); ++it)
    if (it->name.empty() && it->matches(ctx.spec)) return it->make(ctx);
  std::string known;
  for (const std::string& n : names()) known += (known.empty() ? "" : ", ") + n;
  throw Error(ExitCode::kUsage, "", "AGENT", "unknown agent '" + ctx.spec + "' (known: " + known + ")");
}

std::vector<std::string> AgentFactory::names() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_)
    if (!e.name.empty()) out.push_back(e.name);
  return out;
}

AgentFactory& agent_registry() {
  static AgentFactory registry;
  return registry;
}

}  // namespace dmoe::closed_loop
