// HD maps shared by the workers: each town's TownXX_HD_map.npz is loaded once
// (centre lines only), on first use; at most max_maps stay loaded when unused.
#pragma once

#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "dmoe/rules/map_context.h"

namespace dmoe::annotate {

struct MapEntry {
  std::string town;
  std::string file;                              // file name, e.g. "Town03_HD_map.npz"
  std::string status;                            // "loaded" | "missing" | "error" | "no_maps_dir"
  std::string error;                             // for "error"
  std::shared_ptr<const rules::MapContext> map;  // set when loaded
};

class MapCache {
 public:
  MapCache(std::filesystem::path dir, int max_maps);
  // Thread-safe; concurrent callers for one town wait for a single load.
  std::shared_ptr<const MapEntry> get(const std::string& town);

 private:
  struct Slot {
    std::shared_ptr<const MapEntry> entry;
    bool loading = false;
    std::uint64_t last_use = 0;
  };
  std::shared_ptr<const MapEntry> load(const std::string& town) const;
  void evict_locked();

  std::filesystem::path dir_;
  int max_maps_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, Slot> slots_;
  std::uint64_t tick_ = 0;
};

}  // namespace dmoe::annotate
