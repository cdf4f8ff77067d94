#include "dmoe/eval/result_file.h"

#include <fmt/format.h>
#include <cmath>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"

namespace dmoe::eval {
namespace {

constexpr std::array<const char*, kInfractionCount> kInfractionKeys = {
    "collisions_layout",     "collisions_pedestrian",
    "collisions_vehicle",    "red_light",
    "stop_infraction",       "outside_route_lanes",
    "min_speed_infractions", "yield_emergency_vehicle_infractions",
    "scenario_timeouts",     "route_dev",
    "vehicle_blocked",       "route_timeout",
};

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

}  // namespace

const char* infraction_key(Infraction i) { return kInfractionKeys[static_cast<std::size_t>(i)]; }

std::optional<Infraction> infraction_from_key(std::string_view key) {
  for (std::size_t i = 0; i < kInfractionCount; ++i)
    if (key == kInfractionKeys[i]) return static_cast<Infraction>(i);
  return std::nullopt;
}

std::span<const std::string_view> RouteRecord::list(Infraction i) const {
  const int k = known[static_cast<std::size_t>(i)];
  if (k < 0) return {};
  return infractions[static_cast<std::size_t>(k)].messages;
}

std::size_t RouteRecord::infraction_total() const {
  std::size_t n = 0;
  for (const auto& l : infractions) n += l.messages.size();
  return n;
}

const char* result_kind_name(ResultKind k) { return k == ResultKind::kMerged ? "merged" : "checkpoint"; }

bool ResultFile::looks_like_result(json::Value root) {
  return root.is_object() && root.find("_checkpoint").is_object();
}

ResultFile ResultFile::load(const std::filesystem::path& path) {
  return parse(read_file(path), path.string());
}

ResultFile ResultFile::parse(std::string text, std::string source) {
  ResultFile f;
  f.doc_ = json::Document::parse(std::move(text), source);
  f.read();
  return f;
}

std::optional<ResultFile> ResultFile::parse_if_result(std::string text, std::string source) {
  ResultFile f;
  f.doc_ = json::Document::parse(std::move(text), source);
  if (!looks_like_result(f.doc_.root())) return std::nullopt;
  f.read();
  return f;
}

void ResultFile::read() {
  const std::string& file = doc_.source();
  const json::Value root = doc_.root();
  if (!root.is_object()) throw_data_error(file, "", "not a JSON object (expected a leaderboard result file)");
  const json::Value cp = root.find("_checkpoint");
  if (!cp.is_object())
    throw_data_error(file, "_checkpoint",
                     "missing or not an object (not a leaderboard checkpoint / merged.json file)");
  const json::Value recs = cp.find("records");
  if (!recs.is_array()) throw_data_error(file, "_checkpoint.records", "missing or not an array");

  // Merged files (§6.2) carry the summary keys; checkpoints carry entry_status.
  const json::Value ds = root.find("driving score"), sr = root.find("success rate"),
                    num = root.find("eval num");
  kind_ = (ds.valid() || num.valid()) && !root.find("entry_status").valid() ? ResultKind::kMerged
                                                                            : ResultKind::kCheckpoint;
  if (ds.is_number()) stated_ds_ = ds.as_double();
  if (sr.is_number()) stated_sr_ = sr.as_double();
  if (num.is_number()) stated_num_ = num.as_int64();
  if (const json::Value es = root.find("entry_status"); es.is_string())
    entry_status_ = std::string(es.as_string());
  if (const json::Value pr = cp.find("progress");
      pr.is_array() && pr.size() == 2 && pr.at(0).is_number() && pr.at(1).is_number())
    progress_ = std::array<std::int64_t, 2>{pr.at(0).as_int64(), pr.at(1).as_int64()};

  records_.reserve(recs.size());
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const json::Value r = recs.at(i);
    const std::string base = fmt::format("_checkpoint.records[{}]", i);
    if (!r.is_object()) throw_data_error(file, base, "not an object");
    RouteRecord rec;
    rec.source = file;
    rec.position = i;
    rec.raw = r;
    auto need_string = [&](const char* key) -> std::string_view {
      const json::Value v = r.find(key);
      if (!v.is_string()) throw_data_error(file, base + "." + key, v.valid() ? "not a string" : "missing");
      return v.as_string();
    };
    rec.route_id = need_string("route_id");
    // §6.3: abilities match records by route_id.split('_')[1].
    const std::size_t u1 = rec.route_id.find('_');
    const std::size_t u2 = u1 == std::string_view::npos ? u1 : rec.route_id.find('_', u1 + 1);
    if (u1 == std::string_view::npos || u2 == u1 + 1)
      throw_data_error(file, base + ".route_id",
                       fmt::format("'{}' is not of the form RouteScenario_<id>_rep<k>", rec.route_id));
    rec.route_number = rec.route_id.substr(u1 + 1, u2 == std::string_view::npos ? u2 : u2 - u1 - 1);
    if (rec.route_id.substr(0, u1) != "RouteScenario" || !all_digits(rec.route_number) ||
        u2 == std::string_view::npos || rec.route_id.substr(u2 + 1, 3) != "rep" ||
        !all_digits(rec.route_id.substr(u2 + 4)))
      warnings_.push_back(
          fmt::format("{}: {}.route_id: '{}' is not of the form RouteScenario_<id>_rep<k>; "
                      "route id '{}' used",
                      file, base, rec.route_id, rec.route_number));
    rec.status = need_string("status");
    if (const json::Value v = r.find("scenario_name"); v.is_string()) rec.scenario_name = v.as_string();
    if (const json::Value v = r.find("save_name"); v.is_string()) rec.save_name = v.as_string();
    if (const json::Value v = r.find("town_name"); v.is_string()) rec.town_name = v.as_string();
    if (const json::Value v = r.find("weather_id"); v.is_string()) rec.weather_id = v.as_string();
    if (const json::Value v = r.find("index"); v.is_number()) rec.index = v.as_int64();
    if (const json::Value v = r.find("num_infractions"); v.is_number()) {
      rec.num_infractions = v.as_int64();
      rec.has_num_infractions = true;
    }

    const json::Value scores = r.find("scores");
    if (!scores.is_object())
      throw_data_error(file, base + ".scores", scores.valid() ? "not an object" : "missing");
    auto score = [&](const char* key) {
      const json::Value v = scores.find(key);
      const std::string field = base + ".scores." + key;
      if (!v.is_number()) throw_data_error(file, field, v.valid() ? "not a number" : "missing");
      const double d = v.as_double();
      if (!std::isfinite(d))
        throw_data_error(file, field,
                         fmt::format("{} is not a finite number: no metric can be computed from it", d));
      return d;
    };
    rec.score_route = score("score_route");
    rec.score_penalty = score("score_penalty");
    rec.score_composed = score("score_composed");
    if (rec.score_composed < 0 || rec.score_composed > 100 || rec.score_route < 0 || rec.score_route > 100 ||
        rec.score_penalty < 0 || rec.score_penalty > 1)
      warnings_.push_back(fmt::format("{}: {}.scores: out of range (route {}, penalty {}, composed {})", file,
                                      base, rec.score_route, rec.score_penalty, rec.score_composed));

    rec.known.fill(-1);
    const json::Value inf = r.find("infractions");
    if (!inf.is_object())
      throw_data_error(file, base + ".infractions", inf.valid() ? "not an object" : "missing");
    rec.infractions.reserve(inf.size());
    for (std::size_t k = 0; k < inf.size(); ++k) {
      const std::string_view key = inf.key_at(k);
      const json::Value list = inf.value_at(k);
      const std::string field = fmt::format("{}.infractions.{}", base, key);
      if (!list.is_array()) throw_data_error(file, field, "not an array");
      InfractionList il;
      il.key = key;
      il.messages.reserve(list.size());
      for (std::size_t m = 0; m < list.size(); ++m) {
        if (!list.at(m).is_string()) throw_data_error(file, fmt::format("{}[{}]", field, m), "not a string");
        il.messages.push_back(list.at(m).as_string());
      }
      if (const auto known = infraction_from_key(key)) {
        if (rec.known[static_cast<std::size_t>(*known)] < 0)
          rec.known[static_cast<std::size_t>(*known)] = static_cast<int>(rec.infractions.size());
      } else {
        warnings_.push_back(
            fmt::format("{}: {}: unknown infraction list (it still counts against success, "
                        "as in merge_route_json.py)",
                        file, field));
      }
      rec.infractions.push_back(std::move(il));
    }
    std::string missing;
    for (std::size_t k = 0; k < kInfractionCount; ++k)
      if (rec.known[k] < 0) missing += std::string(missing.empty() ? "" : ", ") + kInfractionKeys[k];
    if (!missing.empty())
      warnings_.push_back(
          fmt::format("{}: {}.infractions: missing list(s) {} (read as empty; the official "
                      "scripts would fail on a missing min_speed_infractions / red_light / "
                      "stop_infraction)",
                      file, base, missing));
    records_.push_back(std::move(rec));
  }
}

}  // namespace dmoe::eval
