#include "dmoe/labels/truth.h"

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "json_fields.h"

namespace dmoe::labels {
using detail::Fields;
using detail::Json;

std::string format_truth(const SynthTruth& t) {
  Json j = Json::object();
  j["format"] = kTruthFormat;
  j["version"] = kTruthVersion;
  j["clip"] = t.clip;
  j["scenario"] = t.scenario;
  j["town"] = t.town;
  j["route_id"] = t.route_id;
  j["weather_id"] = t.weather_id;
  j["seed"] = t.seed;
  j["fps"] = t.fps;
  j["frames"] = t.frames;
  j["ego_id"] = t.ego_id;
  j["intended_maneuvers"] = t.intended_maneuvers;
  Json roles = Json::object();
  for (const auto& [role, ids] : t.roles) roles[role] = ids;
  j["roles"] = roles;
  Json counts = Json::object();
  for (const auto& [m, n] : t.maneuver_frames) counts[m] = n;
  j["maneuver_frames"] = counts;
  j["collision_frames"] = t.collision_frames;
  Json labels = Json::array();
  for (const TruthFrame& f : t.labels) {
    Json e = Json::object();
    e["frame"] = f.frame;
    e["maneuver"] = f.maneuver;
    e["actors"] = f.actors;
    e["critical_camera"] = f.critical_camera;
    e["opposite_lane"] = f.opposite_lane;
    labels.push_back(std::move(e));
  }
  j["labels"] = std::move(labels);
  return j.dump(1);
}

SynthTruth parse_truth(std::string_view text, const std::string& source) {
  const Json j = detail::parse_object(text, source);
  const Fields f(j, source);
  if (!f.has("format") || !f.at("format").is_string() || f.str("format") != kTruthFormat)
    f.fail("format", "expected \"" + std::string(kTruthFormat) + "\"");
  SynthTruth t;
  t.clip = f.str("clip");
  t.scenario = f.str("scenario");
  t.town = f.str("town");
  t.route_id = f.i64("route_id");
  t.weather_id = f.i64("weather_id");
  t.seed = f.u64("seed");
  t.fps = f.i64("fps");
  t.frames = f.i64("frames");
  t.ego_id = f.str("ego_id");
  t.intended_maneuvers = f.strings("intended_maneuvers");
  const Fields roles = f.object("roles");
  for (auto it = f.at("roles").begin(); it != f.at("roles").end(); ++it)
    t.roles.emplace_back(it.key(), roles.strings(it.key().c_str()));
  t.maneuver_frames = f.counts("maneuver_frames");
  t.collision_frames = f.i64("collision_frames");
  const Json& labels = f.at("labels");
  if (!labels.is_array()) f.fail("labels", "expected a list");
  t.labels.reserve(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string field = "labels[" + std::to_string(i) + "]";
    if (!labels[i].is_object()) throw_data_error(source, field, "expected an object");
    const Fields e(labels[i], source, field);
    TruthFrame tf;
    tf.frame = e.i64("frame");
    tf.maneuver = e.str("maneuver");
    tf.actors = e.strings("actors");
    tf.critical_camera = e.str("critical_camera");
    tf.opposite_lane = e.boolean("opposite_lane");
    t.labels.push_back(std::move(tf));
  }
  return t;
}

SynthTruth read_truth(const std::filesystem::path& file) {
  return parse_truth(read_file(file, std::uint64_t{1} << 28), file.string());
}

}  // namespace dmoe::labels
