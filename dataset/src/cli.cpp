#include "dmoe/dataset/cli.h"

#include <memory>

#include "dmoe/core/cli.h"
#include "dmoe/dataset/inspect.h"

namespace dmoe::dataset {

void register_cli(CLI::App& root) {
  auto* inspect = root.add_subcommand(
      "inspect", "Print a JSON summary of a clip, data root, anno frame, HD map, route/weather XML or split file");
  auto paths = std::make_shared<std::vector<std::string>>();
  auto compact = std::make_shared<bool>(false);
  inspect->add_option("PATH", *paths,
                      "clip folder, data root, anno frame (.json/.json.gz), TownXX_HD_map.npz, route .xml, "
                      "weather.xml, split or clip-list .json")
      ->required();
  inspect->add_flag("--compact", *compact, "one line of JSON per PATH instead of indented output");
  cli::add_examples(*inspect, {
                                  "dmoe inspect DATA/Accident_Town03_Route101_Weather23",
                                  "dmoe inspect DATA/Accident_Town03_Route101_Weather23/anno/00093.json.gz",
                                  "dmoe inspect DATA/maps/Town03_HD_map.npz",
                                  "dmoe inspect leaderboard/data/bench2drive220.xml",
                                  "dmoe inspect --compact a.json b.json | jq .kind",
                              });
  inspect->callback([paths, compact] {
    for (const auto& p : *paths) cli::print_json(inspect_path(p), !*compact);
  });
}

}  // namespace dmoe::dataset
