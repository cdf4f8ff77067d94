// `dmoe inspect PATH`: a JSON summary of whatever Bench2Drive file or folder
// PATH is. The kind is decided from the path, then (for .json) the content.
#include "dmoe/dataset/inspect.h"

#include <filesystem>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/hd_map.h"
#include "dmoe/dataset/route_file.h"
#include "dmoe/dataset/split_file.h"
#include "dmoe/dataset/weather_presets.h"

namespace dmoe::dataset {
namespace fs = std::filesystem;

namespace {

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Json inspect_data_root(const fs::path& root) {
  const auto clips = discover_clips(root);
  if (clips.empty()) throw_no_input(root.string(), "no clip folders (folders with anno/) found");
  Json j;
  j["kind"] = "data_root";
  j["path"] = root.string();
  j["clips"] = clips.size();
  Json names = Json::array();
  for (const auto& c : clips) names.push_back(fs::relative(c, root).string());
  j["clip_paths"] = std::move(names);
  return j;
}

// A .json that is not named like an anno frame: look at its top-level keys.
Json inspect_json_file(const fs::path& p) {
  const std::string name = p.string();
  json::Document doc = json::Document::parse(read_file(p), name);
  const json::Value root = doc.root();
  if (!root.is_object()) throw_data_error(name, "", "expected a JSON object at the top level");
  if (root.find("bounding_boxes").valid()) {
    return json_summary(anno_frame_from_json(root, name, anno_index_from_filename(p.filename().string())));
  }
  // Split files map split names to lists; clip lists map "<clip>.tar.gz" to {sha256, size}.
  bool all_arrays = root.size() > 0, all_objects = root.size() > 0;
  for (std::size_t i = 0; i < root.size(); ++i) {
    all_arrays = all_arrays && root.value_at(i).is_array();
    all_objects = all_objects && root.value_at(i).is_object();
  }
  if (all_arrays) return json_summary(SplitFile::load(p));
  if (all_objects) return json_summary(ClipList::load(p, ParseMode::kTolerant));
  throw_data_error(name, "", "not a recognised Bench2Drive JSON file (anno frame, split file or clip list)");
}

}  // namespace

Json inspect_path(const fs::path& path) {
  std::error_code ec;
  const std::string name = path.string();
  if (!fs::exists(path, ec)) throw_no_input(name, "no such file or directory");
  if (fs::is_directory(path, ec)) {
    if (fs::is_directory(path / "anno", ec)) return json_summary(open_clip(path));
    return inspect_data_root(path);
  }
  const std::string file = path.filename().string();
  if (ends_with(file, ".npz")) return json_summary(load_hd_map(path));
  if (ends_with(file, ".xml")) {
    // weather.xml holds presets (<weathers> root, no routes); everything else is a route file.
    const std::string head = read_file(path).substr(0, 4096);
    if (head.find("<routes") == std::string::npos && head.find("<weather") != std::string::npos)
      return json_summary(WeatherPresets::load(path));
    return json_summary(RouteFile::load(path));
  }
  if (ends_with(file, ".json.gz") || anno_index_from_filename(file) >= 0) return json_summary(read_anno_frame(path));
  if (ends_with(file, ".json")) return inspect_json_file(path);
  throw Error(ExitCode::kDataErr, name, "", "unknown kind of file (expected a clip folder, .json, .json.gz, .npz or .xml)");
}

}  // namespace dmoe::dataset
