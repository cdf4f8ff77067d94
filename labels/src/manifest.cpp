#include "dmoe/labels/manifest.h"

#include <algorithm>
#include <map>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/labels/layout.h"
#include "record_fields.h"

namespace dmoe::labels {
using detail::Json;

namespace {

// dst += src by name; names new to dst are appended in src's order.
void add_counts(Counts& dst, const Counts& src) {
  for (const auto& kv : src) {
    // not a structured binding: clang 14 cannot capture one in a lambda
    const auto& k = kv.first;
    const auto& v = kv.second;
    const auto it = std::find_if(dst.begin(), dst.end(), [&](const auto& e) { return e.first == k; });
    if (it == dst.end())
      dst.emplace_back(k, v);
    else
      it->second += v;
  }
}

template <typename T>
Json sorted_counts(const std::map<std::string, T>& m) {
  Json j = Json::object();
  for (const auto& [k, v] : m) j[k] = v;
  return j;
}

}  // namespace

std::string format_manifest(Manifest man) {
  auto by_clip = [](const auto& a, const auto& b) { return a.clip < b.clip; };
  std::sort(man.clips.begin(), man.clips.end(), by_clip);
  std::sort(man.skipped.begin(), man.skipped.end(), by_clip);
  Json m = Json::object();
  m["format"] = kManifestFormat;
  m["version"] = kManifestVersion;
  m["tool"] = "dmoe annotate";
  m["tool_version"] = man.tool_version;
  detail::JsonWriter w(m);
  w("config", man.config);
  w("schemes", man.schemes);
  m["outputs"] = {{kCameraLabelsDir, camera_label_path("<clip>")},
                  {kScenarioLabelsDir, scenario_label_path("<clip>") + " (drivemoe7)"},
                  {kSkillLabelsDir, skill_label_path("<scheme>", "<clip>")},
                  {kProvenanceDir, provenance_path("<clip>")}};
  w("shard", man.shard);

  std::uint64_t frames = 0, with_map = 0, without_map = 0;
  std::map<std::string, std::uint64_t> map_status, scenario_status;
  Counts cam, skill, rule;
  for (const ClipRecord& r : man.clips) {
    frames += r.frames;
    ++map_status[r.map.status];
    (r.map.status == "loaded" ? with_map : without_map) += 1;
    ++scenario_status[r.scenario_status];
    add_counts(cam, r.camera);
    add_counts(skill, r.drivemoe7);
    add_counts(rule, r.rules);
  }
  m["clips_labelled"] = man.clips.size();
  m["clips_skipped"] = man.skipped.size();
  m["frames"] = frames;
  m["counts"] = {{"camera", detail::JsonWriter::to_json(cam)},
                 {"drivemoe7", detail::JsonWriter::to_json(skill)},
                 {"rules", detail::JsonWriter::to_json(rule)}};
  m["maps"] = {{"clips_with_map", with_map},
               {"clips_without_map", without_map},
               {"status", sorted_counts(map_status)}};
  m["scenarios"] = sorted_counts(scenario_status);
  w("skipped", man.skipped);
  w("clips", man.clips);
  return m.dump(2) + "\n";
}

Manifest parse_manifest(std::string_view text, const std::string& source) {
  const Json j = detail::parse_object(text, source);
  detail::check_format(j, kManifestFormat, source);
  detail::JsonReader r(j, source);
  Manifest m;
  r("tool_version", m.tool_version);
  r("config", m.config);
  r("schemes", m.schemes);
  r("shard", m.shard);
  r("skipped", m.skipped);
  r("clips", m.clips);
  return m;
}

Manifest read_manifest(const std::filesystem::path& file) {
  return parse_manifest(read_file(file), file.string());
}

}  // namespace dmoe::labels
