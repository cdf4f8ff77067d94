#include "map_cache.h"

#include <vector>

#include "dmoe/core/error.h"
#include "dmoe/dataset/hd_map.h"

namespace dmoe::annotate {

MapCache::MapCache(std::filesystem::path dir, int max_maps)
    : dir_(std::move(dir)), max_maps_(std::max(1, max_maps)) {}

std::shared_ptr<const MapEntry> MapCache::load(const std::string& town) const {
  auto e = std::make_shared<MapEntry>();
  e->town = town;
  e->file = town + "_HD_map.npz";  // bench2drive-format.md §4
  if (dir_.empty()) {
    e->status = "no_maps_dir";
    return e;
  }
  const std::filesystem::path p = dir_ / e->file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) {
    e->status = "missing";
    return e;
  }
  try {
    dataset::MapLoadOptions o;
    o.marking_points = false;  // the rules need centre lines only
    e->map = std::make_shared<rules::MapContext>(dataset::load_hd_map(p, o));
    e->status = "loaded";
  } catch (const Error& err) {
    e->status = "error";
    e->error = err.what();
  } catch (const std::exception& err) {
    e->status = "error";
    e->error = err.what();
  }
  return e;
}

std::shared_ptr<const MapEntry> MapCache::get(const std::string& town) {
  std::unique_lock<std::mutex> lock(mu_);
  Slot& s = slots_[town];
  s.last_use = ++tick_;
  while (s.loading) cv_.wait(lock);
  if (s.entry) return s.entry;
  s.loading = true;
  lock.unlock();
  std::shared_ptr<const MapEntry> e = load(town);
  lock.lock();
  Slot& s2 = slots_[town];
  s2.entry = e;
  s2.loading = false;
  evict_locked();
  cv_.notify_all();
  return e;
}

void MapCache::evict_locked() {
  // Drop the least recently used loaded maps nobody holds, above max_maps.
  for (;;) {
    int loaded = 0;
    Slot* oldest = nullptr;
    for (auto& [town, s] : slots_) {
      if (!s.entry || !s.entry->map) continue;
      ++loaded;
      if (s.entry.use_count() == 1 && (!oldest || s.last_use < oldest->last_use)) oldest = &s;
    }
    if (loaded <= max_maps_ || !oldest) return;
    oldest->entry.reset();
  }
}

}  // namespace dmoe::annotate
