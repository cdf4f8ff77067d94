#include "dmoe/dataset/split_file.h"

#include <nlohmann/json.hpp>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/dataset/scenario_types.h"

namespace dmoe::dataset {
namespace {

using OJson = nlohmann::ordered_json;

OJson parse_json(std::string_view text, const std::string& source) {
  try {
    return OJson::parse(text.begin(), text.end());
  } catch (const OJson::parse_error& e) {
    throw_data_error(source, "json", e.what());
  }
}

const char* type_of(const OJson& j) { return j.type_name(); }

// parse_clip_name with the error re-labelled to the JSON field it came from.
ClipName parse_name(std::string_view text, ParseMode mode, const std::string& source,
                    const std::string& field) {
  try {
    return parse_clip_name(text, mode, source);
  } catch (const Error& e) {
    throw Error(ExitCode::kDataErr, source, field, e.message());
  }
}

bool is_hex64(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'))) return false;
  return true;
}

// Histograms shared by the two summaries.
struct NameStats {
  std::map<std::string, int> scenarios, towns, weathers, unknown;
  void add(const ClipName& n) {
    if (const auto t = canonical_scenario_type(n.scenario)) {
      ++scenarios[std::string(*t)];
    } else {
      ++unknown[n.scenario];
    }
    ++towns[n.town];
    ++weathers[n.weather_id ? std::to_string(*n.weather_id) : std::string("unknown")];
  }
  static Json hist(const std::map<std::string, int>& m) {
    Json j = Json::object();
    for (const auto& [k, v] : m) j[k] = v;
    return j;
  }
  void put(Json& j, bool with_weathers) const {
    j["scenarios"] = hist(scenarios);
    j["towns"] = hist(towns);
    if (with_weathers) j["weathers"] = hist(weathers);
    Json u = Json::array();
    for (const auto& [k, v] : unknown) u.push_back(k);
    j["unknown_scenarios"] = u;
  }
};

Json notes_json(const std::vector<std::string>& notes) {
  Json j = Json::array();
  for (const std::string& n : notes) j.push_back(n);
  return j;
}

}  // namespace

// ---------------------------------------------------------------- SplitFile

SplitFile SplitFile::load(const std::filesystem::path& path, ParseMode mode) {
  return parse(read_file(path), path.string(), mode);
}

SplitFile SplitFile::parse(std::string_view text, std::string source, ParseMode mode) {
  const OJson root = parse_json(text, source);
  if (!root.is_object())
    throw_data_error(source, "(root)",
                     std::string("expected an object of split -> clip list, got ") + type_of(root));
  SplitFile f;
  for (const auto& [split_name, list] : root.items()) {
    if (!list.is_array())
      throw_data_error(source, split_name,
                       std::string("expected an array of clip names, got ") + type_of(list));
    Split split{split_name, {}};
    split.clips.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string field = split_name + "[" + std::to_string(i) + "]";
      const OJson& v = list[i];
      if (!v.is_string())
        throw_data_error(source, field, std::string("expected a string, got ") + type_of(v));
      SplitEntry e{v.get<std::string>(), {}};
      e.name = parse_name(e.raw, mode, source, field);
      for (const std::string& n : e.name.notes) f.notes_.push_back(field + ": " + n);
      const std::string bare = e.name.to_string();
      const auto [it, fresh] = f.split_by_clip_.emplace(bare, split_name);
      if (!fresh) {
        const std::string msg = "clip " + bare + " is listed again (first in split '" + it->second + "')";
        if (mode == ParseMode::kStrict) throw_data_error(source, field, msg);
        f.notes_.push_back(field + ": " + msg);
      }
      split.clips.push_back(std::move(e));
    }
    f.splits_.push_back(std::move(split));
  }
  f.source_ = std::move(source);
  return f;
}

const Split* SplitFile::find(std::string_view split) const {
  for (const Split& s : splits_)
    if (s.name == split) return &s;
  return nullptr;
}

std::string SplitFile::split_of(std::string_view clip) const {
  const auto it = split_by_clip_.find(clip_name_stem(clip));
  return it == split_by_clip_.end() ? std::string() : it->second;
}

// ----------------------------------------------------------------- ClipList

ClipList ClipList::load(const std::filesystem::path& path, ParseMode mode) {
  return parse(read_file(path), path.string(), mode);
}

ClipList ClipList::parse(std::string_view text, std::string source, ParseMode mode) {
  const OJson root = parse_json(text, source);
  if (!root.is_object())
    throw_data_error(
        source, "(root)",
        std::string("expected an object of clip archive -> {sha256, size}, got ") + type_of(root));
  ClipList l;
  l.entries_.reserve(root.size());
  for (const auto& [key, v] : root.items()) {
    if (!v.is_object()) throw_data_error(source, key, std::string("expected an object, got ") + type_of(v));
    ClipListEntry e;
    e.key = key;
    e.name = parse_name(key, mode, source, key);
    for (const std::string& n : e.name.notes) l.notes_.push_back(key + ": " + n);

    const auto sha = v.find("sha256");
    if (sha == v.end()) throw_data_error(source, key + ".sha256", "missing");
    if (!sha->is_string())
      throw_data_error(source, key + ".sha256", std::string("expected a string, got ") + type_of(*sha));
    e.sha256 = sha->get<std::string>();
    if (!is_hex64(e.sha256))
      throw_data_error(source, key + ".sha256", "'" + e.sha256 + "' is not 64 hex digits");

    const auto size = v.find("size");
    if (size == v.end()) throw_data_error(source, key + ".size", "missing");
    if (!size->is_number_unsigned())
      throw_data_error(source, key + ".size",
                       std::string("expected a non-negative integer, got ") +
                           (size->is_number() ? size->dump() : std::string(type_of(*size))));
    e.size = size->get<std::uint64_t>();

    const std::string bare = e.name.to_string();
    if (!l.by_name_.emplace(bare, l.entries_.size()).second) {
      const std::string msg = "clip " + bare + " is listed twice";
      if (mode == ParseMode::kStrict) throw_data_error(source, key, msg);
      l.notes_.push_back(key + ": " + msg);
      continue;
    }
    l.entries_.push_back(std::move(e));
  }
  l.source_ = std::move(source);
  return l;
}

const ClipListEntry* ClipList::find(std::string_view clip) const {
  const auto it = by_name_.find(clip_name_stem(clip));
  return it == by_name_.end() ? nullptr : &entries_[it->second];
}

std::vector<std::string> clips_outside(const ClipList& list, const SplitFile& split) {
  std::vector<std::string> out;
  for (const ClipListEntry& e : list.entries()) {
    std::string bare = e.name.to_string();
    if (split.split_of(bare).empty()) out.push_back(std::move(bare));
  }
  return out;
}

Json json_summary(const SplitFile& file) {
  Json j;
  j["kind"] = "split_file";
  j["path"] = file.source();
  Json splits = Json::object();
  NameStats stats;
  for (const Split& s : file.splits()) {
    splits[s.name] = s.clips.size();
    for (const SplitEntry& e : s.clips) stats.add(e.name);
  }
  j["splits"] = splits;
  stats.put(j, /*with_weathers=*/false);
  j["notes"] = notes_json(file.notes());
  return j;
}

Json json_summary(const ClipList& list) {
  Json j;
  j["kind"] = "clip_list";
  j["path"] = list.source();
  j["clips"] = list.size();
  std::uint64_t total = 0;
  NameStats stats;
  for (const ClipListEntry& e : list.entries()) {
    total += e.size;
    stats.add(e.name);
  }
  j["total_size_bytes"] = total;
  stats.put(j, /*with_weathers=*/true);
  j["notes"] = notes_json(list.notes());
  return j;
}

}  // namespace dmoe::dataset
