#include "dmoe/dataset/cli.h"

#include "dmoe/core/cli.h"
#include "dmoe/core/error.h"

namespace dmoe::dataset {

void register_cli(CLI::App& root) {
  auto* inspect = root.add_subcommand("inspect", "Print a JSON summary of a clip, frame, map or route file");
  auto path = std::make_shared<std::string>();
  inspect->add_option("PATH", *path, "clip folder, anno frame (.json/.json.gz), TownXX_HD_map.npz, route .xml or split .json")
      ->required();
  inspect->callback([path] {
    throw Error(ExitCode::kSoftware, *path, "", "inspect: not wired yet");
  });
}

}  // namespace dmoe::dataset
