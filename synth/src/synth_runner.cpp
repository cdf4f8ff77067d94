#include "dmoe/synth/synth_runner.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "clip_generator.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/option_check.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/progress.h"
#include "dmoe/core/random.h"
#include "dmoe/synth/hd_map_writer.h"
#include "dmoe/synth/scenario.h"
#include "dmoe/synth/weather_presets.h"

namespace dmoe::synth {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string ClipSpec::name() const {
  return scenario + "_" + town + "_Route" + std::to_string(route_id) + "_Weather" +
         std::to_string(weather_id);
}

const PresetInfo& preset_info(const std::string& name) {
  static const std::map<std::string, PresetInfo> kPresets = {
      {"mini", {20, 150, {"Town12", "Town13"}}},
      {"small", {60, 150, {"Town03", "Town04", "Town05", "Town12", "Town13"}}},
      {"base", {209, 200, town_names()}},
  };
  auto it = kPresets.find(name);
  if (it == kPresets.end())
    throw Error(ExitCode::kUsage, "", "preset", "unknown preset '" + name + "' (mini, small, base)");
  return it->second;
}

std::vector<ClipSpec> plan_clips(const SynthOptions& opt) {
  const PresetInfo& p = preset_info(opt.preset);
  std::vector<std::string> types = opt.scenarios;
  if (types.empty())
    for (const auto& s : scenario_catalog()) types.push_back(s.name);
  for (const auto& t : types)
    if (!is_known_scenario(t)) throw Error(ExitCode::kUsage, "", "scenarios", "unknown scenario '" + t + "'");
  const int n = opt.clips > 0
                    ? opt.clips
                    : (opt.scenarios.empty() ? p.clips
                                             : std::max<int>(static_cast<int>(types.size()),
                                                             p.clips * static_cast<int>(types.size()) / 19));
  const int frames = opt.frames > 0 ? opt.frames : p.frames;
  Xoshiro256ss rng(seed_from_pair(opt.seed, 0xC11F5EEDULL));
  std::vector<ClipSpec> out;
  for (int i = 0; i < n; ++i) {
    ClipSpec c;
    c.index = i;
    c.scenario = types[static_cast<std::size_t>(i) % types.size()];
    std::vector<std::string> towns;
    for (const auto& info : scenario_catalog())
      if (info.name == c.scenario)
        for (const auto& t : info.towns)
          if (std::find(p.towns.begin(), p.towns.end(), t) != p.towns.end()) towns.push_back(t);
    c.town = towns.empty() ? rng.pick_modulo(p.towns) : rng.pick_modulo(towns);
    c.route_id = 100 + 13 * i + static_cast<int>(rng.below_modulo(13));
    c.weather_id = rng.pick_modulo(weather_ids());
    c.seed = seed_from_pair(opt.seed, static_cast<std::uint64_t>(i) + 1);
    c.frames = frames;
    out.push_back(c);
  }
  return out;
}

namespace {

struct TownAssets {
  std::unique_ptr<Town> town;
  std::unique_ptr<CameraRenderer> renderer;
};

}  // namespace

void SynthOptions::validate() const {
  options::require(!out.empty(), "--out", "an output folder is required");
  (void)preset_info(preset);  // Error(kUsage, "preset") for an unknown one
  options::int_range("--resolution", width, 16, 4096);
  options::int_range("--resolution", height, 16, 4096);
  options::at_least("--workers", workers, 0);
  options::at_least("--frames", frames, 0);
  options::at_least("--clips", clips, 0);
  options::positive("--map-step", map_step, 1.0);
  options::int_range("--jpeg-quality", jpeg_quality, 1, 100);
}

Json run_synth(const SynthOptions& opt) {
  opt.validate();
  const auto wall0 = Clock::now();
  const std::vector<ClipSpec> clips = plan_clips(opt);
  const int workers = resolve_workers(opt.workers);
  std::error_code ec;
  fs::create_directories(opt.out, ec);
  if (ec)
    throw Error(ExitCode::kCantCreate, opt.out.string(), "",
                "cannot create the output folder: " + ec.message());

  // Towns (and their prepared renderers), in parallel.
  std::vector<std::string> town_list;
  for (const auto& c : clips)
    if (std::find(town_list.begin(), town_list.end(), c.town) == town_list.end()) town_list.push_back(c.town);
  std::sort(town_list.begin(), town_list.end());
  std::vector<TownAssets> assets(town_list.size());
  const auto t_towns = Clock::now();
  parallel_for(town_list.size(), workers, [&](std::size_t i) {
    auto& a = assets[static_cast<std::size_t>(i)];
    a.town = std::make_unique<Town>(build_town(town_list[static_cast<std::size_t>(i)], opt.map_step));
    a.renderer = std::make_unique<CameraRenderer>(a.town->scene, opt.width, opt.height, opt.jpeg_quality);
  });
  const double towns_s = std::chrono::duration<double>(Clock::now() - t_towns).count();
  auto town_index = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(town_list.begin(), town_list.end(), name) - town_list.begin());
  };

  // Tasks: the maps first (the longest), then the clips.
  const std::size_t n_maps = opt.write_maps ? town_list.size() : 0;
  std::vector<ClipResult> results(clips.size());
  std::vector<double> map_seconds(n_maps, 0.0);
  std::vector<std::string> map_paths(n_maps);
  long total_frames = 0;
  for (const auto& c : clips) total_frames += c.frames;
  Progress progress("synth", clips.size(), static_cast<std::size_t>(total_frames), "frames",
                    static_cast<ProgressMode>(opt.progress));
  parallel_for(n_maps + clips.size(), workers, [&](std::size_t i) {
    if (i < n_maps) {
      const auto t0 = Clock::now();
      const fs::path p = write_hd_map(*assets[i].town, opt.out / "maps", 1);
      map_paths[i] = p.string();
      map_seconds[i] = std::chrono::duration<double>(Clock::now() - t0).count();
      return;
    }
    const ClipSpec& c = clips[i - n_maps];
    const TownAssets& a = assets[town_index(c.town)];
    results[i - n_maps] = generate_clip(*a.town, *a.renderer, c, opt.out, opt.width, opt.height);
    progress.item_done(static_cast<std::size_t>(c.frames));
  });

  // Deterministic manifest (no timings) and the summary (with timings).
  StageTimes total;
  Json manifest = Json::object();
  manifest["format"] = "dmoe-synth-manifest";
  manifest["version"] = 1;
  manifest["preset"] = opt.preset;
  manifest["seed"] = opt.seed;
  manifest["resolution"] = std::to_string(opt.width) + "x" + std::to_string(opt.height);
  manifest["map_step"] = opt.map_step;
  Json mclips = Json::array();
  std::map<std::string, int> per_scenario;
  std::vector<std::string> failed, collided;
  for (const auto& r : results) {
    total += r.times;
    ++per_scenario[r.spec.scenario];
    if (!r.intended_ok) failed.push_back(r.spec.name());
    Json j = Json::object();
    j["clip"] = r.spec.name();
    j["scenario"] = r.spec.scenario;
    j["town"] = r.spec.town;
    j["frames"] = r.frames;
    j["intended_maneuvers"] = r.intended;
    j["intended_ok"] = r.intended_ok;
    j["collision_frames"] = r.collision_frames;
    if (r.collision_frames > 0) collided.push_back(r.spec.name());
    Json mf = Json::object();
    for (const auto& [m, n] : r.maneuver_frames) mf[m] = n;
    j["maneuver_frames"] = mf;
    mclips.push_back(std::move(j));
  }
  manifest["clips"] = mclips;
  write_file_atomic(opt.out / "synth_manifest.json", manifest.dump(1));

  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  double maps_s = 0;
  for (double s : map_seconds) maps_s += s;
  Json out = Json::object();
  out["out"] = opt.out.string();
  out["preset"] = opt.preset;
  out["seed"] = opt.seed;
  out["resolution"] = std::to_string(opt.width) + "x" + std::to_string(opt.height);
  out["workers"] = workers;
  out["renderer"] = "SceneRenderer";
  out["clips"] = clips.size();
  out["frames"] = total_frames;
  out["towns"] = town_list;
  out["maps"] = map_paths;
  Json ps = Json::object();
  for (const auto& [k, v] : per_scenario) ps[k] = v;
  out["scenarios"] = ps;
  out["intended_ok"] = failed.empty();
  out["intended_failed"] = failed;
  out["collisions"] = collided;
  out["wall_s"] = wall;
  out["frames_per_s"] = wall > 0 ? total_frames / wall : 0.0;
  Json ts = Json::object();  // seconds summed over the workers
  ts["towns"] = towns_s;
  ts["maps"] = maps_s;
  ts["simulate"] = total.simulate;
  ts["render"] = total.render;
  ts["encode"] = total.encode;
  ts["write"] = total.write;
  out["time_s"] = ts;
  return out;
}

}  // namespace dmoe::synth
