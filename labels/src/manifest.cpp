#include "dmoe/labels/manifest.h"

#include <algorithm>
#include <map>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/labels/layout.h"
#include "json_fields.h"

namespace dmoe::labels {
using detail::Fields;
using detail::Json;

namespace {

Json counts_json(const Counts& c) {
  Json j = Json::object();
  for (const auto& [k, v] : c) j[k] = v;
  return j;
}

// dst += src by name; names new to dst are appended in src's order.
void add_counts(Counts& dst, const Counts& src) {
  for (const auto& [k, v] : src) {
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

Json to_json(const ClipRecord& r) {
  Json rec = Json::object();
  rec["clip"] = r.clip;
  rec["scenario"] = r.scenario;
  rec["scenario_type"] = r.scenario_type ? Json(*r.scenario_type) : Json();
  rec["scenario_status"] = r.scenario_status;
  rec["town"] = r.town;
  rec["frames"] = r.frames;
  rec["first_frame"] = r.first_frame;
  rec["frame_gaps"] = r.frame_gaps;
  Json mp = Json::object();
  mp["town"] = r.map.town;
  mp["file"] = r.map.file ? Json(*r.map.file) : Json();
  mp["status"] = r.map.status;
  if (r.map.error) mp["error"] = *r.map.error;
  mp["frames_on_lane"] = r.map.frames_on_lane;
  rec["map"] = mp;
  rec["camera"] = counts_json(r.camera);
  rec["rules"] = counts_json(r.rules);
  rec["drivemoe7"] = counts_json(r.drivemoe7);
  Json ap = Json::object();
  ap["class"] = r.active_part.cls;
  ap["how"] = r.active_part.how;
  if (r.active_part.first) ap["first"] = *r.active_part.first;
  if (r.active_part.last) ap["last"] = *r.active_part.last;
  if (r.active_part.trigger_frames) ap["trigger_frames"] = *r.active_part.trigger_frames;
  rec["active_part"] = ap;
  rec["rig_fallback_frames"] = r.rig_fallback_frames;
  rec["notes"] = r.notes;
  return rec;
}

ClipRecord clip_record_from_json(const Json& j, const std::string& source, const std::string& field) {
  if (!j.is_object()) throw_data_error(source, field, "expected an object");
  const Fields f(j, source, field);
  ClipRecord r;
  r.clip = f.str("clip");
  r.scenario = f.str("scenario");
  r.scenario_type = f.str_or_null("scenario_type");
  r.scenario_status = f.str("scenario_status");
  r.town = f.str("town");
  r.frames = f.u64("frames");
  r.first_frame = f.i64("first_frame");
  r.frame_gaps = f.u64("frame_gaps");
  const Fields m = f.object("map");
  r.map.town = m.str("town");
  r.map.file = m.str_or_null("file");
  r.map.status = m.str("status");
  r.map.error = m.str_or_null("error");
  r.map.frames_on_lane = m.u64("frames_on_lane");
  r.camera = f.counts("camera");
  r.rules = f.counts("rules");
  r.drivemoe7 = f.counts("drivemoe7");
  const Fields a = f.object("active_part");
  r.active_part.cls = a.str("class");
  r.active_part.how = a.str("how");
  r.active_part.first = a.opt_u64("first");
  r.active_part.last = a.opt_u64("last");
  r.active_part.trigger_frames = a.opt_u64("trigger_frames");
  r.rig_fallback_frames = f.u64("rig_fallback_frames");
  r.notes = f.strings("notes");
  return r;
}

std::string format_manifest(Manifest man) {
  auto by_clip = [](const auto& a, const auto& b) { return a.clip < b.clip; };
  std::sort(man.clips.begin(), man.clips.end(), by_clip);
  std::sort(man.skipped.begin(), man.skipped.end(), by_clip);
  Json m = Json::object();
  m["format"] = kManifestFormat;
  m["version"] = kManifestVersion;
  m["tool"] = "dmoe annotate";
  m["tool_version"] = man.tool_version;
  m["config"] = {{"name", man.config.name},
                 {"schema_version", man.config.schema_version},
                 {"hash", man.config.hash},
                 {"values", man.config.values}};
  m["schemes"] = man.schemes;
  m["outputs"] = {{kCameraLabelsDir, camera_label_path("<clip>")},
                  {kScenarioLabelsDir, scenario_label_path("<clip>") + " (drivemoe7)"},
                  {kSkillLabelsDir, skill_label_path("<scheme>", "<clip>")},
                  {kProvenanceDir, provenance_path("<clip>")}};
  if (man.shard)
    m["shard"] = {{"index", man.shard->index}, {"count", man.shard->count}, {"clips_total", man.shard->clips_total}};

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
  m["counts"] = {{"camera", counts_json(cam)}, {"drivemoe7", counts_json(skill)}, {"rules", counts_json(rule)}};
  m["maps"] = {{"clips_with_map", with_map}, {"clips_without_map", without_map}, {"status", sorted_counts(map_status)}};
  m["scenarios"] = sorted_counts(scenario_status);
  Json skipped = Json::array();
  for (const SkippedClip& s : man.skipped) skipped.push_back({{"clip", s.clip}, {"reason", s.reason}});
  m["skipped"] = skipped;
  Json clips = Json::array();
  for (const ClipRecord& r : man.clips) clips.push_back(to_json(r));
  m["clips"] = clips;
  return m.dump(2) + "\n";
}

Manifest parse_manifest(std::string_view text, const std::string& source) {
  const Json j = detail::parse_object(text, source);
  const Fields f(j, source);
  if (!f.has("format") || !f.at("format").is_string() || f.str("format") != kManifestFormat)
    f.fail("format", "expected \"" + std::string(kManifestFormat) + "\"");
  Manifest m;
  m.tool_version = f.str("tool_version");
  const Fields c = f.object("config");
  m.config.name = c.str("name");
  m.config.schema_version = c.i64("schema_version");
  m.config.hash = c.str("hash");
  m.config.values = c.at("values");
  m.schemes = f.strings("schemes");
  if (f.has("shard")) {
    const Fields s = f.object("shard");
    m.shard = ShardRef{static_cast<int>(s.i64("index")), static_cast<int>(s.i64("count")), s.u64("clips_total")};
  }
  const Json& skipped = f.at("skipped");
  if (!skipped.is_array()) f.fail("skipped", "expected a list");
  for (std::size_t i = 0; i < skipped.size(); ++i) {
    const std::string field = "skipped[" + std::to_string(i) + "]";
    if (!skipped[i].is_object()) throw_data_error(source, field, "expected an object");
    const Fields s(skipped[i], source, field);
    m.skipped.push_back({s.str("clip"), s.str("reason")});
  }
  const Json& clips = f.at("clips");
  if (!clips.is_array()) f.fail("clips", "expected a list");
  for (std::size_t i = 0; i < clips.size(); ++i)
    m.clips.push_back(clip_record_from_json(clips[i], source, "clips[" + std::to_string(i) + "]"));
  return m;
}

Manifest read_manifest(const std::filesystem::path& file) { return parse_manifest(read_file(file), file.string()); }

}  // namespace dmoe::labels
