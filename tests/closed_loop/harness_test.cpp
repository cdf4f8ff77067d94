// The closed loop on scripted routes: each infraction kind, completion, the
// sanity agents, the leaderboard round trip through eval, determinism over
// --workers and resume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>

#include "dmoe/closed_loop/harness.h"
#include "dmoe/closed_loop/leaderboard.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/eval/report.h"
#include "dmoe/synth/town.h"
#include "test_support.h"

namespace dmoe::closed_loop {
namespace {
namespace fs = std::filesystem;
using eval::Infraction;

const synth::Town& town(const std::string& name) {
  static std::map<std::string, std::unique_ptr<synth::Town>> towns;
  auto& t = towns[name];
  if (!t) t = std::make_unique<synth::Town>(synth::build_town(name));
  return *t;
}

RouteSpec spec_of(const std::string& scenario, const std::string& town_name, std::uint64_t seed = 5) {
  RouteSpec r;
  r.id = "900";
  r.scenario_name = scenario + "_0";
  r.clip.scenario = scenario;
  r.clip.town = town_name;
  r.clip.route_id = 900;
  r.clip.weather_id = 1;
  r.clip.seed = seed;
  return r;
}

// Follows the route (pure pursuit on the near node, optionally offset to the
// right) at a target speed, ignoring everything else; or holds a constant steer.
class Scripted : public DrivingAgent {
 public:
  double speed = 6.0, offset = 0.0;
  std::optional<double> fixed_steer;
  std::string name() const override { return "scripted"; }
  Control act(const Observation& o) override {
    Control c;
    Vec2 p = o.to_ego(o.near_point);
    p.y() += offset;
    const double alpha = std::atan2(p.y(), std::max(p.x(), 0.5));
    const double wheel = std::atan(2.0 * 2.85 * std::sin(alpha) / std::max(p.norm(), 3.0));
    c.steer = fixed_steer ? *fixed_steer : std::clamp(wheel / (70.0 * std::numbers::pi / 180.0), -1.0, 1.0);
    c.throttle = std::clamp(0.6 * (speed - o.ego.speed), 0.0, 1.0);
    c.brake = o.ego.speed > speed + 1.0 ? 0.3 : 0.0;
    return c;
  }
};

RouteSettings quiet(double timeout_scale = 1.0) {
  RouteSettings s;
  s.record = false;
  s.timeout_scale = timeout_scale;
  return s;
}

void clear_traffic(synth::ClipWorld& cw) {
  cw.builder.remove_vehicles([](const synth::Actor&) { return true; });
  for (std::size_t i = 1; i < cw.world.actors().size(); ++i)
    if (cw.world.actors()[i].cls == synth::ActorClass::kWalker) cw.world.actors()[i].alive = false;
}

// A pose on the ego's driven line `ahead` m past its start.
synth::Pose2 ahead_of_ego(const synth::ClipWorld& cw, double ahead) {
  return synth::offset_pose(*cw.ego->path(), cw.ego->profile(), cw.ego->progress() + ahead);
}

std::size_t count(const RouteOutcome& o, Infraction k) {
  return o.lists()[static_cast<std::size_t>(k)].size();
}

const ClosedLoopConfig& defaults() {
  static const ClosedLoopConfig c;
  return c;
}

RouteOutcome run(const RouteSpec& r, DrivingAgent& a, const RouteSettings& s,
                 const ClosedLoopConfig& cfg = defaults()) {
  return run_route(town(r.clip.town), nullptr, r, a, cfg, s).outcome;
}

TEST(ClosedLoop, FollowerCompletesWithMinSpeedMessagesOnly) {
  Scripted a;
  RouteSettings s = quiet();
  s.edit_world = clear_traffic;
  const RouteOutcome o = run(spec_of("NoScenario", "Town12"), a, s);
  EXPECT_EQ(o.status, "Completed");
  EXPECT_TRUE(o.completed);
  EXPECT_DOUBLE_EQ(o.score_route, 100.0);
  EXPECT_DOUBLE_EQ(o.score_penalty, 1.0);
  EXPECT_GE(count(o, Infraction::kMinSpeedInfractions), 20u);
  for (std::size_t k = 0; k < eval::kInfractionCount; ++k) {
    if (k != static_cast<std::size_t>(Infraction::kMinSpeedInfractions)) {
      EXPECT_TRUE(o.lists()[k].empty()) << k;
    }
  }
  EXPECT_EQ(o.lists()[static_cast<std::size_t>(Infraction::kMinSpeedInfractions)][0],
            "Average speed is 100% of the surrounding traffic's one");  // no traffic: 100
}

TEST(ClosedLoop, CollisionWithAVehicle) {
  Scripted a;
  RouteSettings s = quiet(0.1);
  s.edit_world = [](synth::ClipWorld& cw) {
    clear_traffic(cw);
    cw.builder.spawn_parked(cw.builder.random_vehicle(false, false), ahead_of_ego(cw, 30.0), 0);
  };
  const RouteOutcome o = run(spec_of("NoScenario", "Town12"), a, s);
  ASSERT_EQ(count(o, Infraction::kCollisionsVehicle), 1u);  // pushing on: the same actor once per 5 s
  EXPECT_NE(o.lists()[static_cast<std::size_t>(Infraction::kCollisionsVehicle)][0].find(
                "Agent collided against object with type=vehicle."),
            std::string::npos);
  EXPECT_NEAR(o.score_penalty, 0.6, 1e-9);
}

TEST(ClosedLoop, CollisionWithAPedestrian) {
  Scripted a;
  RouteSettings s = quiet(0.1);
  s.edit_world = [](synth::ClipWorld& cw) {
    clear_traffic(cw);
    cw.builder.spawn_walker({ahead_of_ego(cw, 25.0).p}, 0.0, [](const synth::World&) { return false; });
  };
  const RouteOutcome o = run(spec_of("NoScenario", "Town12"), a, s);
  EXPECT_GE(count(o, Infraction::kCollisionsPedestrian), 1u);
  EXPECT_LE(o.score_penalty, 0.5 + 1e-9);
}

TEST(ClosedLoop, CollisionWithLayout) {
  Scripted a;
  RouteSettings s = quiet(0.1);
  s.edit_world = [](synth::ClipWorld& cw) {
    clear_traffic(cw);
    cw.builder.spawn_static_vehicle(ahead_of_ego(cw, 25.0));
  };
  const RouteOutcome o = run(spec_of("NoScenario", "Town12"), a, s);
  EXPECT_GE(count(o, Infraction::kCollisionsLayout), 1u);
  EXPECT_EQ(count(o, Infraction::kCollisionsVehicle), 0u);
}

TEST(ClosedLoop, RedLight) {
  Scripted a;
  RouteSettings s = quiet();
  s.edit_world = [](synth::ClipWorld& cw) {
    clear_traffic(cw);
    // Keep the route's first light red: its group never gets the long green.
    const synth::RoutePath& p = *cw.ego->path();
    const int li = p.find_lane(p.lane_index_at(cw.ego->progress()),
                               [](const synth::Lane& l) { return l.light_id >= 0; });
    ASSERT_GE(li, 0);
    const synth::TrafficLightSpec& light =
        cw.world.town().lights[static_cast<std::size_t>(p.lane_ref(li).light_id)];
    for (auto& c : cw.world.controllers()) {
      if (c.junction_id != light.junction_id) continue;
      c.green = 1000.0;
      c.offset = ((light.group + 1) % c.groups) * (c.green + c.yellow + c.all_red);
    }
  };
  const RouteOutcome o = run(spec_of("VanillaSignalizedTurnEncounterRedLight", "Town12"), a, s);
  ASSERT_EQ(count(o, Infraction::kRedLight), 1u);
  EXPECT_NE(o.lists()[static_cast<std::size_t>(Infraction::kRedLight)][0].find("Agent ran a red light "),
            std::string::npos);
  EXPECT_NEAR(o.score_penalty, 0.7, 1e-9);
}

TEST(ClosedLoop, StopSign) {
  Scripted a;
  RouteSettings s = quiet();
  s.edit_world = clear_traffic;
  const RouteOutcome o = run(spec_of("VanillaNonSignalizedTurnEncounterStopsign", "Town12"), a, s);
  EXPECT_EQ(count(o, Infraction::kStopInfraction), 1u);
  EXPECT_NEAR(o.score_penalty, 0.8, 1e-9);
}

TEST(ClosedLoop, OutsideRouteLanes) {
  Scripted a;
  a.offset = 6.0;
  RouteSettings s = quiet(0.2);
  s.edit_world = clear_traffic;
  const RouteOutcome o = run(spec_of("NoScenario", "Town12"), a, s);
  ASSERT_EQ(count(o, Infraction::kOutsideRouteLanes), 1u);
  EXPECT_GT(o.outside_lanes, 5.0);
  EXPECT_LT(o.score_penalty, 1.0);
  const double pct = 100.0 * o.outside_lanes / o.driven;
  EXPECT_NEAR(o.score_penalty, round6(1.0 - pct / 100.0), 1e-6);
}

TEST(ClosedLoop, RouteDeviation) {
  Scripted a;
  a.fixed_steer = 0.08;
  RouteSettings s = quiet();
  s.edit_world = clear_traffic;
  const RouteOutcome o = run(spec_of("NoScenario", "Town12"), a, s);
  EXPECT_EQ(o.status, "Failed - Agent deviated from the route");
  EXPECT_EQ(count(o, Infraction::kRouteDev), 1u);
  EXPECT_LT(o.score_route, 100.0);
}

TEST(ClosedLoop, AgentBlocked) {
  auto dn = AgentFactory().make({nullptr, "do-nothing"});
  const RouteOutcome o = run(spec_of("NoScenario", "Town12"), *dn, quiet(0.05));  // blocked after 3 s
  EXPECT_EQ(o.status, "Failed - Agent got blocked");
  EXPECT_EQ(count(o, Infraction::kVehicleBlocked), 1u);
  EXPECT_GE(o.ticks, 60);  // braking to a stop, then 3 s below 0.1 m/s
  EXPECT_LT(o.ticks, 200);
  EXPECT_LT(o.score_route, 5.0);
}

TEST(ClosedLoop, RouteTimeoutAndTickLimit) {
  Scripted a;
  a.speed = 0.5;  // creeping: never blocked
  ClosedLoopConfig cfg = defaults();
  cfg.criteria.max_ticks = 1000000;
  RouteSettings s = quiet(0.02);  // 300 s -> 6 s
  s.edit_world = clear_traffic;
  RouteOutcome o = run(spec_of("NoScenario", "Town12"), a, s, cfg);
  EXPECT_EQ(o.status, "Failed - Agent timed out");
  EXPECT_EQ(o.lists()[static_cast<std::size_t>(Infraction::kRouteTimeout)],
            std::vector<std::string>{"Route timeout."});
  cfg.criteria.max_ticks = 50;
  o = run(spec_of("NoScenario", "Town12"), a, quiet(1.0), cfg);
  EXPECT_EQ(o.status, "Failed - TickRuntime");
  EXPECT_EQ(o.ticks, 50);
}

TEST(ClosedLoop, ExpertCompletesDoNothingDoesNot) {
  const std::vector<RouteSpec> routes = routes_from_preset("mini", 1);
  const auto it = std::find_if(routes.begin(), routes.end(),
                               [](const RouteSpec& r) { return r.clip.scenario == "NoScenario"; });
  ASSERT_NE(it, routes.end());
  AgentFactory f;
  const ClosedLoopConfig& cfg = defaults();
  auto expert = f.make({&cfg, "expert"});
  const RouteOutcome e = run(*it, *expert, quiet());
  EXPECT_EQ(e.status, "Completed");
  EXPECT_DOUBLE_EQ(e.score_composed, 100.0);
  for (std::size_t k = 0; k < eval::kInfractionCount; ++k) {
    if (k != static_cast<std::size_t>(Infraction::kMinSpeedInfractions)) {
      EXPECT_TRUE(e.lists()[k].empty()) << k;
    }
  }
  auto dn = f.make({&cfg, "do-nothing"});
  const RouteOutcome d = run(*it, *dn, quiet(0.05));
  EXPECT_FALSE(d.completed);
  EXPECT_LT(d.score_composed, 10.0);
}

TEST(ClosedLoop, LeaderboardFilesRoundTripThroughEval) {
  const test::TempDir tmp;
  const fs::path dir = tmp.path();
  fs::create_directories(dir / "results");
  RouteOutcome ok;
  ok.status = "Completed";
  ok.completed = true;
  ok.score_route = 100.0;
  ok.score_penalty = round6(0.6 * 0.7 * (1.0 - 2.5 / 100.0));
  ok.score_composed = round6(100.0 * 0.6 * 0.7 * (1.0 - 2.5 / 100.0));
  ok.route_length = 150.0;
  ok.duration_game = 20.0;
  ok.driven = 100.0;
  ok.events = {
      {Infraction::kCollisionsVehicle, 3,
       "Agent collided against object with type=vehicle.audi.tt and id=3 at (x=1.000, y=2.000, z=0.000)"},
      {Infraction::kRedLight, 5, "Agent ran a red light 21 at (x=1.000, y=2.000, z=0.000)"},
      {Infraction::kOutsideRouteLanes, 9,
       "Agent went outside its route lanes for about 2.5 meters (2.5% of the completed route)"},
      {Infraction::kMinSpeedInfractions, 9, "Average speed is 87.5% of the surrounding traffic's one"}};
  RouteOutcome bad;
  bad.status = "Failed - Agent got blocked";
  bad.score_route = 12.5;
  bad.score_penalty = 1.0;
  bad.score_composed = 12.5;
  bad.route_length = 100.0;
  bad.events = {{Infraction::kVehicleBlocked, 60, "Agent got blocked at (x=1.000, y=2.000, z=0.000)"}};
  RouteOutcome clean = bad;
  clean.status = "Completed";
  clean.completed = true;
  clean.score_route = clean.score_composed = 100.0;
  clean.events = {
      {Infraction::kMinSpeedInfractions, 9, "Average speed is 100% of the surrounding traffic's one"}};
  std::vector<RouteSpec> specs = {spec_of("Accident", "Town12"), spec_of("NoScenario", "Town12"),
                                  spec_of("PedestrianCrossing", "Town12")};
  specs[1].id = "901";
  specs[2].id = "902";
  const std::vector<const RouteOutcome*> outs = {&ok, &bad, &clean};
  std::vector<RouteXmlEntry> xml;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    write_file_atomic(dir / "results" / (specs[i].record_id() + ".json"),
                      checkpoint_json(specs[i], static_cast<int>(i), *outs[i]));
    RouteXmlEntry e;
    e.spec = specs[i];
    e.waypoints = {{0, 0, 0}, {10, 0, 0}};
    xml.push_back(e);
  }
  write_file_atomic(dir / "routes.xml", routes_xml(xml));
  // routes.xml reads back as the same routes.
  const auto back = routes_from_file(dir / "routes.xml");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[2].clip.scenario, "PedestrianCrossing");
  EXPECT_EQ(back[2].clip.seed, specs[2].clip.seed);
  EXPECT_EQ(back[1].scenario_name, specs[1].scenario_name);

  eval::EvalOptions eo;
  eo.input = dir / "results";
  eo.routes = dir / "routes.xml";
  const eval::EvalReport r = eval::evaluate(eo);
  ASSERT_EQ(r.driving.eval_num, 3u);
  EXPECT_NEAR(r.driving.driving_score, (ok.score_composed + 12.5 + 100.0) / 220.0, 1e-12);
  EXPECT_EQ(r.driving.success_count, 1u);  // only `clean`: min-speed messages do not count
  for (const auto& ro : r.routes) {
    EXPECT_TRUE(ro.penalty.penalty_ok) << ro.record->route_id << " " << ro.penalty.problem;
    EXPECT_TRUE(ro.penalty.composed_ok) << ro.record->route_id;
  }
  for (const std::string& w : r.warnings) EXPECT_EQ(w.find("num_infractions"), std::string::npos) << w;
  ASSERT_TRUE(r.efficiency.value);
  EXPECT_NEAR(*r.efficiency.value, (87.5 + 100.0) / 2.0, 1e-12);
  ASSERT_TRUE(r.abilities);
  EXPECT_EQ(r.abilities->routes_present, 3);
}

std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = read_file(e.path());
  return out;
}

TEST(ClosedLoop, RunIsIdenticalOverWorkersAndResumes) {
  const test::TempDir ta_dir, tb_dir;
  const fs::path a = ta_dir.path(), b = tb_dir.path();
  ClosedLoopOptions o;
  o.agent = "do-nothing";
  o.preset = "mini";
  o.seed = 1;
  o.routes_limit = 2;
  o.timeout_scale = 0.02;
  o.record_every = 8;
  o.progress = 0;
  o.out = a;
  o.workers = 1;
  const Json s1 = run_closed_loop(o);
  o.out = b;
  o.workers = 2;
  run_closed_loop(o);
  const auto ta = tree(a), tb = tree(b);
  EXPECT_EQ(ta, tb);
  EXPECT_TRUE(ta.count("results/merged.json"));
  EXPECT_TRUE(ta.count("routes.xml"));
  EXPECT_EQ(s1["ran"], 2);
  EXPECT_EQ(s1["eval"]["records"], 2);
  EXPECT_EQ(s1["eval"]["successes"], 0);
  // Resume: nothing reruns, nothing changes.
  o.out = a;
  const Json s2 = run_closed_loop(o);
  EXPECT_EQ(s2["ran"], 0);
  EXPECT_EQ(s2["skipped"], 2);
  EXPECT_EQ(tree(a), ta);
  // Other inputs: the routes run again.
  o.timeout_scale = 0.03;
  EXPECT_EQ(run_closed_loop(o)["ran"], 2);
}

TEST(ClosedLoop, OptionsAndAgents) {
  ClosedLoopOptions o;
  o.out = "x";
  EXPECT_THROW(o.validate(), Error);  // no agent
  o.agent = "expert";
  o.num_shards = 2;
  o.shard_index = 2;
  EXPECT_THROW(o.validate(), Error);
  AgentFactory f;
  EXPECT_TRUE(f.knows("expert"));
  EXPECT_FALSE(f.knows("model.ckpt"));
  f.register_agent([](const std::string& s) { return s.ends_with(".ckpt"); },
                   [](const AgentContext&) {
                     return AgentFactory().make({nullptr, "do-nothing"});
                   },
                   "checkpoints");
  EXPECT_TRUE(f.knows("model.ckpt"));
  EXPECT_EQ(f.make({nullptr, "model.ckpt"})->name(), "do-nothing");
  try {
    f.make({nullptr, "nope"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
  }
}

}  // namespace
}  // namespace dmoe::closed_loop
