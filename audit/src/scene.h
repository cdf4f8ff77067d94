// One frame of a clip with its future ego path, and the HD maps by town (private to audit/src):
// what the sample pictures and the glTF scene are drawn from.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "audit_data.h"
#include "dmoe/audit/pictures.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/clip.h"

namespace dmoe::audit {

class MapCache {
 public:
  explicit MapCache(std::filesystem::path dir) : dir_(std::move(dir)) {}
  // nullptr when the town has no map (or it cannot be read; the note says why).
  const BevMap* get(const std::string& town, std::string& note);

 private:
  std::filesystem::path dir_;
  std::map<std::string, std::unique_ptr<BevMap>> maps_;
  std::map<std::string, std::string> notes_;
};

struct FrameScene {
  dataset::Clip clip;
  dataset::AnnoFrame frame;
  std::vector<dataset::Vec3> future;
};

FrameScene read_scene(const ClipInfo& ci, std::size_t pos, int future_frames);

}  // namespace dmoe::audit
