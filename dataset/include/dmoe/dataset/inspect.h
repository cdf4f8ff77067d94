// `dmoe inspect`: one entry point that summarises any Bench2Drive input.
#pragma once

#include <filesystem>

#include "dmoe/core/ordered_json.h"

namespace dmoe::dataset {

// Summary of a clip folder, a data root, an anno frame (.json / .json.gz), a
// TownXX_HD_map.npz, a route or weather XML, a split file or a clip list.
// Throws Error(kNoInput) for a missing path and Error(kDataErr) for bad data.
Json inspect_path(const std::filesystem::path& path);

}  // namespace dmoe::dataset
