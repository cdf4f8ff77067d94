#include "dmoe/synth/cli.h"

#include <memory>
#include <sstream>
#include <tuple>

#include "dmoe/core/cli.h"
#include "dmoe/core/error.h"
#include "dmoe/synth/scenario.h"
#include "dmoe/synth/synth_runner.h"

namespace dmoe::synth {

void register_cli(CLI::App& root) {
  auto* cmd = root.add_subcommand("synth", "Synthesize a small Bench2Drive-format world (clips + HD maps)");
  // Defaults: SynthOptions'; bounds: SynthOptions::validate(), called by run_synth.
  auto opt = std::make_shared<SynthOptions>();
  auto out = std::make_shared<std::string>();
  auto resolution =
      std::make_shared<std::string>(std::to_string(opt->width) + "x" + std::to_string(opt->height));
  auto scenarios = std::make_shared<std::string>();
  auto no_maps = std::make_shared<bool>(false);
  auto common = std::make_shared<cli::CommonOptions>();
  cmd->add_option("--out", *out, "output folder: DIR/<clip>/ and DIR/maps/TownXX_HD_map.npz")->required();
  cmd->add_option("--preset", opt->preset,
                  "mini (20 clips x 150 frames, every scenario), small (60), base (209 x 200)")
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "seed; the output is byte-identical for a seed")
      ->capture_default_str();
  cmd->add_option("--resolution", *resolution, "camera image size WxH (Bench2Drive: 1600x900)")
      ->capture_default_str();
  std::string names;
  for (const auto& s : scenario_catalog()) names += (names.empty() ? "" : ",") + s.name;
  cmd->add_option("--scenarios", *scenarios, "comma-separated scenario types (default: all): " + names);
  cli::add_workers_option(*cmd, *common, "clips written in parallel");
  cmd->add_option("--frames", opt->frames, "frames per clip (default: the preset's)");
  cmd->add_option("--clips", opt->clips, "number of clips (default: the preset's)");
  cmd->add_option("--map-step", opt->map_step, "HD-map centre-line sampling in m (Bench2Drive: 0.05)")
      ->capture_default_str();
  cmd->add_flag("--no-maps", *no_maps, "do not write DIR/maps/");
  cmd->add_option("--jpeg-quality", opt->jpeg_quality, "JPEG quality (Bench2Drive: 20)")
      ->capture_default_str();
  cli::add_progress_options(*cmd, *common);
  cli::add_examples(*cmd,
                    {"dmoe synth --out out/synth --preset mini --seed 1",
                     "dmoe synth --out out/hd --preset mini --resolution 1600x900 --workers 2",
                     "dmoe synth --out out/sub --preset small --scenarios Accident,HighwayExit --seed 7",
                     "dmoe synth --out out/quick --frames 40 --clips 5 --no-maps"});
  cmd->callback([opt, out, resolution, scenarios, no_maps, common] {
    SynthOptions o = *opt;
    o.out = *out;
    o.write_maps = !*no_maps;
    o.progress = common->progress;
    o.workers = common->workers;
    std::tie(o.width, o.height) = cli::parse_resolution(*resolution, "--resolution");
    if (!scenarios->empty()) {
      std::stringstream ss(*scenarios);
      std::string item;
      while (std::getline(ss, item, ','))
        if (!item.empty()) o.scenarios.push_back(item);
    }
    cli::print_json(run_synth(o));
  });
}

}  // namespace dmoe::synth
