#include "dmoe/closed_loop/harness.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include "dmoe/closed_loop/recording.h"
#include "dmoe/closed_loop/vehicle.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/option_check.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/progress.h"
#include "dmoe/core/sha256.h"
#include "dmoe/eval/report.h"
#include "dmoe/synth/world_scene.h"

namespace dmoe::closed_loop {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The route: the ego path from its start, at most route_max_length long,
// ending route_end_margin before the path's end (and at least 10 m long).
RouteGeometry route_geometry(const synth::ExpertDriver& ego, const CriteriaConfig& c) {
  RouteGeometry g;
  g.path = *ego.path();
  g.s_start = ego.progress();
  g.s_end = std::min(g.path.length() - c.route_end_margin, g.s_start + c.route_max_length);
  if (g.s_end < g.s_start + 10.0) g.s_end = std::min(g.path.length(), g.s_start + 10.0);
  return g;
}

EgoMeasurement measure(const synth::Actor& e) {
  EgoMeasurement m;
  m.gps = synth::gnss_position(e);
  m.compass = synth::compass_from_yaw(e.yaw);
  m.speed = e.speed;
  m.acceleration = dataset::Vec3(e.accel, e.speed * e.yaw_rate, 9.81);  // as the anno's IMU (anno_builder.h)
  m.angular_velocity = dataset::Vec3(0.0, 0.0, e.yaw_rate);
  return m;
}

}  // namespace

void ClosedLoopOptions::validate() const {
  options::require(!agent.empty(), "AGENT",
                   "an agent is required (expert, constant-velocity, do-nothing, ...)");
  options::require(!out.empty(), "--out", "an output folder is required");
  if (routes.empty()) (void)synth::preset_info(preset);
  options::at_least("--routes-limit", routes_limit, 0);
  options::at_least("--workers", workers, 0);
  options::at_least("--record-every", record_every, 0);
  options::part("--num-shards", num_shards, "--shard-index", shard_index);
  options::positive("--timeout-scale", timeout_scale, 100.0);
}

RouteRun run_route(const synth::Town& town, const synth::SceneRenderer* renderer, const RouteSpec& spec,
                   DrivingAgent& agent, const ClosedLoopConfig& cfg, const RouteSettings& settings) {
  RouteRun run;
  StageSeconds& sec = run.seconds;
  auto t0 = Clock::now();
  synth::ClipWorld cw(town, spec.clip, cfg.render.width, cfg.render.height);
  if (settings.edit_world) settings.edit_world(cw);
  synth::World& world = cw.world;
  const synth::ExpertDriver& expert = *cw.ego;
  const RouteGeometry geo = route_geometry(expert, cfg.criteria);

  // The global plan up to the route's end (ClipWorld's dense plan starts 2 m behind the ego, 1 m apart).
  const double s_from = std::max(0.0, expert.progress() - 2.0);
  std::vector<synth::RouteNode> dense;
  for (std::size_t k = 0; k < cw.dense.size() && s_from + static_cast<double>(k) <= geo.s_end; ++k)
    dense.push_back(cw.dense[k]);
  if (dense.empty()) dense = cw.dense;
  const std::vector<synth::RouteNode> sparse = synth::downsample_plan(dense, 50.0);
  synth::TcpRoutePlanner near_planner(4.0, 50.0), far_planner(7.5, 25.0);  // impl §6.2, route_planner.h
  near_planner.set_route(dense);
  far_planner.set_route(sparse);

  run.xml.spec = spec;
  for (const auto& n : sparse) run.xml.waypoints.push_back({n.p.x(), n.p.y(), 0.0});
  {
    const synth::Actor& e = world.ego();
    run.xml.trigger_x = e.pos.x();
    run.xml.trigger_y = e.pos.y();
    run.xml.trigger_z = e.z;
    run.xml.trigger_yaw_deg = e.yaw * 180.0 / std::numbers::pi;
  }

  const bool expert_drives = agent.uses_world_expert();
  KinematicEgo* kinematic = nullptr;
  std::unique_ptr<synth::Agent> replaced;
  if (!expert_drives) {
    auto k = std::make_unique<KinematicEgo>(cfg.vehicle, geo.path, geo.s_start);
    kinematic = k.get();
    replaced = world.replace_agent(0, std::move(k));
  }
  InfractionMonitor monitor(world, geo, cfg.criteria, settings.timeout_scale, cw.anno);
  const double dt = 1.0 / cfg.timing.world_hz;
  world.prime(dt);
  std::optional<ReplayWriter> replay;
  if (settings.record) replay.emplace(spec, agent.name(), world);
  ContactSheet sheet(cfg.render);
  sec.world += since(t0);

  for (int tick = 0; !monitor.done(); ++tick) {
    t0 = Clock::now();
    const synth::Actor& e = world.ego();
    Observation obs;
    obs.tick = tick;
    obs.time = tick * dt;
    obs.ego = measure(e);
    synth::PlannerOutput plan;
    plan.near = near_planner.run_step(obs.ego.gps);
    plan.far = far_planner.run_step(obs.ego.gps);
    plan.next_command = plan.far.cmd;
    obs.target_point = plan.far.p;
    obs.command = plan.far.cmd;
    obs.near_point = plan.near.p;
    obs.near_command = plan.near.cmd;
    const bool cams = !expert_drives && agent.needs_cameras(tick);
    const bool sheet_tick = settings.record && settings.record_every > 0 &&
                            tick % settings.record_every == 0 && renderer != nullptr;
    if (cams && !renderer)
      throw Error(ExitCode::kSoftware, "", "renderer", "the agent needs cameras but no renderer was given");
    std::optional<synth::DynamicScene> scene;
    std::vector<dataset::Sensor> sensors;
    sec.world += since(t0);
    t0 = Clock::now();
    if (cams || sheet_tick) {
      scene = synth::snapshot_scene(world, cw.weather);
      sensors = cw.anno.sensors(e);
    }
    if (cams) {
      synth::ImuSample imu{e.accel, e.yaw_rate};
      obs.anno = cw.anno.build(world, *world.agent_of(0), false, false, plan, imu, tick);
      for (dataset::Camera c : dataset::kAllCameras)
        obs.cameras.push_back(renderer->render(*scene, sensors[static_cast<std::size_t>(c)]));
    }
    sec.render += since(t0);

    t0 = Clock::now();
    Control control;
    if (!expert_drives) {
      control = agent.act(obs);
      kinematic->set_control(control);
    }
    sec.agent += since(t0);

    t0 = Clock::now();
    const double v0 = e.speed, yaw0 = e.yaw;
    world.step(dt);
    monitor.update(world, tick + 1, world.time());
    const synth::Actor& e1 = world.ego();
    if (expert_drives) control = {e1.steer, e1.throttle, e1.brake};
    MetricTick m;
    m.ax = (e1.speed * std::cos(e1.yaw) - v0 * std::cos(yaw0)) / dt;
    m.ay = (e1.speed * std::sin(e1.yaw) - v0 * std::sin(yaw0)) / dt;
    m.wz_deg = e1.yaw_rate * 180.0 / std::numbers::pi;
    m.x = e1.pos.x();
    m.y = e1.pos.y();
    m.z = e1.z;
    m.yaw = e1.yaw;
    run.metrics.push_back(m);
    sec.world += since(t0);

    t0 = Clock::now();
    if (replay) replay->tick(tick, world, control);
    sec.record += since(t0);
    if (sheet_tick) {
      t0 = Clock::now();
      const dataset::Sensor& front = sensors[static_cast<std::size_t>(dataset::Camera::kFront)];
      cv::Mat img = cams ? obs.cameras[static_cast<std::size_t>(dataset::Camera::kFront)]
                         : renderer->render(*scene, front);
      sec.render += since(t0);
      t0 = Clock::now();
      sheet.add(tick, img, front, agent.predicted_trajectory(), obs.ego.gps, obs.ego.compass, e.z);
      sec.record += since(t0);
    }
  }
  t0 = Clock::now();
  run.outcome = monitor.outcome();
  if (replay) run.replay_gz = replay->finish(run.outcome);
  run.sheet_png = sheet.png();
  sec.record += since(t0);
  return run;
}

namespace {

std::string route_hash(const ClosedLoopOptions& o, const RouteSpec& r, const Json& config) {
  Json j = Json::object();
  j["format"] = "dmoe-closed-loop-route";
  j["version"] = 1;
  j["agent"] = o.agent;
  j["route"] = r.id;
  j["scenario_name"] = r.scenario_name;
  j["scenario"] = r.clip.scenario;
  j["town"] = r.clip.town;
  j["seed"] = r.clip.seed;
  j["weather_id"] = r.clip.weather_id;
  j["record_every"] = o.record_every;
  j["timeout_scale"] = o.timeout_scale;
  j["config"] = config;
  return sha256_hex(dump_json(j, false));
}

Json xml_entry_json(const RouteXmlEntry& e) {
  Json j = Json::object();
  Json wp = Json::array();
  for (const auto& p : e.waypoints) wp.push_back({p[0], p[1], p[2]});
  j["waypoints"] = wp;
  j["trigger"] = {e.trigger_x, e.trigger_y, e.trigger_z, e.trigger_yaw_deg};
  return j;
}

RouteXmlEntry xml_entry_from(const RouteSpec& r, const Json& j) {
  RouteXmlEntry e;
  e.spec = r;
  for (const auto& p : j.at("waypoints"))
    e.waypoints.push_back({p[0].get<double>(), p[1].get<double>(), p[2].get<double>()});
  const auto& t = j.at("trigger");
  e.trigger_x = t[0].get<double>();
  e.trigger_y = t[1].get<double>();
  e.trigger_z = t[2].get<double>();
  e.trigger_yaw_deg = t[3].get<double>();
  return e;
}

// The state file of a finished route, or nullopt when absent / unreadable.
std::optional<Json> read_state(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  try {
    return Json::parse(read_file(p));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void make_dir(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw Error(ExitCode::kCantCreate, p.string(), "--out", "cannot create folder: " + ec.message());
}

}  // namespace

Json run_closed_loop(const ClosedLoopOptions& o, const AgentFactory& agents) {
  o.validate();
  const auto wall0 = Clock::now();
  if (!agents.knows(o.agent)) (void)agents.make({nullptr, o.agent});  // Error(kUsage) naming the known agents
  ClosedLoopConfig cfg;
  if (!o.config.empty()) cfg = load_closed_loop_config(o.config);
  const Json cfg_json = config_json(cfg);
  std::vector<RouteSpec> routes =
      o.routes.empty() ? routes_from_preset(o.preset, o.seed) : routes_from_file(o.routes);
  if (o.routes_limit > 0 && static_cast<std::size_t>(o.routes_limit) < routes.size())
    routes.resize(static_cast<std::size_t>(o.routes_limit));

  const fs::path results = o.out / "results", state = o.out / "state", metric = o.out / "metric_info",
                 replays = o.out / "replays", sheets = o.out / "sheets";
  for (const fs::path& d : {results, state, metric, replays, sheets}) make_dir(d);

  // This part's routes, and those already done with the same inputs.
  std::vector<std::size_t> mine, todo;
  std::vector<std::string> hashes(routes.size());
  for (std::size_t i = 0; i < routes.size(); ++i) {
    hashes[i] = route_hash(o, routes[i], cfg_json);
    if (static_cast<int>(i % static_cast<std::size_t>(o.num_shards)) != o.shard_index) continue;
    mine.push_back(i);
    const auto st = read_state(state / (routes[i].record_id() + ".json"));
    std::error_code ec;
    const bool done = st && st->value("hash", "") == hashes[i] &&
                      fs::exists(results / (routes[i].record_id() + ".json"), ec);
    if (!done) todo.push_back(i);
  }

  // Towns (and renderers) of the routes to run.
  std::vector<std::string> town_names;
  for (std::size_t i : todo)
    if (std::find(town_names.begin(), town_names.end(), routes[i].clip.town) == town_names.end())
      town_names.push_back(routes[i].clip.town);
  std::sort(town_names.begin(), town_names.end());
  const int workers = resolve_workers(o.workers);
  std::vector<std::unique_ptr<synth::Town>> towns(town_names.size());
  std::vector<std::unique_ptr<synth::SceneRenderer>> renderers(town_names.size());
  const auto t_towns = Clock::now();
  parallel_for(town_names.size(), workers, [&](std::size_t i) {
    towns[i] = std::make_unique<synth::Town>(synth::build_town(town_names[i]));
    synth::RenderOptions ro;
    ro.width = cfg.render.width;
    ro.height = cfg.render.height;
    ro.jpeg_quality = cfg.timing.jpeg_quality;
    renderers[i] = std::make_unique<synth::SceneRenderer>(towns[i]->scene, ro);
  });
  const double towns_s = since(t_towns);

  std::vector<StageSeconds> seconds(todo.size());
  std::vector<int> ticks(todo.size(), 0);
  Progress progress("closed-loop", todo.size(), todo.size(), "routes", static_cast<ProgressMode>(o.progress));
  parallel_for(todo.size(), workers, [&](std::size_t k) {
    const RouteSpec& r = routes[todo[k]];
    const std::size_t ti = static_cast<std::size_t>(
        std::find(town_names.begin(), town_names.end(), r.clip.town) - town_names.begin());
    std::unique_ptr<DrivingAgent> agent = agents.make({&cfg, o.agent});
    RouteSettings s;
    s.record_every = o.record_every;
    s.timeout_scale = o.timeout_scale;
    const RouteRun run = run_route(*towns[ti], renderers[ti].get(), r, *agent, cfg, s);
    const std::string id = r.record_id();
    make_dir(metric / save_name(r));
    write_file_atomic(metric / save_name(r) / "metric_info.json", metric_info_json(run.metrics));
    write_file_atomic(replays / (id + ".jsonl.gz"), run.replay_gz);
    if (!run.sheet_png.empty()) write_file_atomic(sheets / (id + ".png"), run.sheet_png);
    write_file_atomic(results / (id + ".json"), checkpoint_json(r, static_cast<int>(todo[k]), run.outcome));
    Json st = Json::object();
    st["hash"] = hashes[todo[k]];
    st["status"] = run.outcome.status;
    st["ticks"] = run.outcome.ticks;
    st["route"] = xml_entry_json(run.xml);
    write_file_atomic(state / (id + ".json"), dump_json(st) + "\n");
    seconds[k] = run.seconds;
    ticks[k] = run.outcome.ticks;
    spdlog::debug("{}: {} ({} ticks)", id, run.outcome.status, run.outcome.ticks);
    progress.item_done(1);
  });

  // routes.xml: every route of the plan with a finished state (all parts so far), in plan order.
  std::vector<RouteXmlEntry> entries;
  for (std::size_t i = 0; i < routes.size(); ++i) {
    const auto st = read_state(state / (routes[i].record_id() + ".json"));
    if (st && st->value("hash", "") == hashes[i])
      entries.push_back(xml_entry_from(routes[i], st->at("route")));
  }
  write_file_atomic(o.out / "routes.xml", routes_xml(entries));

  Json out = Json::object();
  out["out"] = o.out.string();
  out["agent"] = o.agent;
  out["routes_source"] =
      o.routes.empty() ? "preset " + o.preset + " seed " + std::to_string(o.seed) : o.routes.string();
  out["routes"] = routes.size();
  out["part_routes"] = mine.size();
  out["ran"] = todo.size();
  out["skipped"] = mine.size() - todo.size();
  out["workers"] = workers;
  out["config"] = cfg.source;

  // The eval library on the results folder, as `dmoe eval bench2drive` would run it.
  if (!entries.empty()) {
    eval::EvalOptions eo;
    eo.input = results;
    eo.routes = o.out / "routes.xml";
    eo.metric_info = metric;
    const eval::EvalReport rep = eval::evaluate(eo);
    write_file_atomic(results / "merged.json", eval::merged_json(rep.results, rep.driving));
    Json ev = Json::object();
    ev["records"] = rep.driving.eval_num;
    ev["driving_score_220"] = rep.driving.driving_score;
    ev["success_rate_220"] = rep.driving.success_rate;
    const double n = static_cast<double>(std::max<std::size_t>(rep.driving.eval_num, 1));
    ev["driving_score"] = rep.driving.score_sum / n;
    ev["success_rate"] = static_cast<double>(rep.driving.success_count) / n;
    ev["successes"] = rep.driving.success_count;
    ev["efficiency"] = rep.efficiency.value ? Json(*rep.efficiency.value) : Json(nullptr);
    ev["smoothness"] = rep.smoothness && rep.smoothness->value ? Json(*rep.smoothness->value) : Json(nullptr);
    if (rep.abilities) {
      Json ab = Json::object();
      for (dataset::Ability a : dataset::kAllAbilities) {
        const auto& c = (*rep.abilities)[a];
        ab[dataset::ability_name(a)] = c.rate ? Json(*c.rate) : Json(c.reason);
      }
      ev["abilities"] = ab;
    }
    Json statuses = Json::object();
    std::map<std::string, int> by_status;
    for (const auto& r : rep.routes) ++by_status[std::string(r.record->status)];
    for (const auto& [k, v] : by_status) statuses[k] = v;
    ev["status"] = statuses;
    ev["warnings"] = rep.warnings.size();
    out["eval"] = ev;
  }

  StageSeconds total;
  long total_ticks = 0;
  for (std::size_t k = 0; k < todo.size(); ++k) {
    total.world += seconds[k].world;
    total.render += seconds[k].render;
    total.agent += seconds[k].agent;
    total.record += seconds[k].record;
    total_ticks += ticks[k];
  }
  const double wall = since(wall0);
  const double busy = total.world + total.render + total.agent + total.record;
  out["ticks"] = total_ticks;
  out["wall_s"] = wall;
  out["ticks_per_s"] = wall > 0 ? total_ticks / wall : 0.0;
  Json ts = Json::object();  // thread-seconds summed over the workers
  ts["towns"] = towns_s;
  ts["world"] = total.world;
  ts["render"] = total.render;
  ts["agent"] = total.agent;
  ts["record"] = total.record;
  out["time_s"] = ts;
  Json share = Json::object();
  share["world"] = busy > 0 ? total.world / busy : 0.0;
  share["render"] = busy > 0 ? total.render / busy : 0.0;
  share["agent"] = busy > 0 ? total.agent / busy : 0.0;
  share["record"] = busy > 0 ? total.record / busy : 0.0;
  out["time_share"] = share;
  return out;
}

}  // namespace dmoe::closed_loop
