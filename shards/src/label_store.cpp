#include "dmoe/shards/label_store.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"

namespace dmoe::shards {
namespace fs = std::filesystem;

namespace {
// "\"<s>\"" built by appends (GCC 12 -O3 reports a false -Wrestrict on the operator+ chain).
std::string quote_key(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  out += s;
  out += '"';
  return out;
}
}  // namespace

std::optional<int> camera_label_code(std::string_view label) {
  for (std::size_t i = 0; i < kCameraLabels.size(); ++i)
    if (kCameraLabels[i] == label) return static_cast<int>(i);
  return std::nullopt;
}

int camera_id_of_code(int code) {
  // kCameraLabels[code] for code >= 1 is kCandidateViews[code - 1]; NULL -> CAM_BACK.
  return code <= 0 ? kNullCameraId : code - 1;
}

std::optional<int> drivemoe7_id(std::string_view s) {
  // drivemoe-implementation.md §3.1 (DM get_scenario_id).
  if (s == "MERGING" || s == "MERGING_HIGHWAY" || s == "MERGING_JUNCTION") return 0;
  if (s == "PARKING_EXIT") return 1;
  if (s == "OVERTAKING") return 2;
  if (s == "EMERGENCY_BRAKE") return 3;
  if (s == "GIVEWAY" || s == "GIVEWAY_HIGHWAY") return 4;
  if (s == "TRAFFIC_SIGN" || s == "TRAFFIC_LIGHT") return 5;
  if (s == "NORMAL") return 6;
  return std::nullopt;
}

std::optional<int> SkillScheme::id_of(std::string_view label) const {
  if (drivemoe7_table) return drivemoe7_id(label);
  for (std::size_t i = 0; i < classes.size(); ++i)
    if (classes[i] == label) return static_cast<int>(i);
  return std::nullopt;
}

std::vector<std::string> read_label_file(const fs::path& file, long long frame_count) {
  const std::string src = file.string();
  json::Document doc = json::Document::parse(read_file(file, std::uint64_t{64} << 20), src);
  const json::Value root = doc.root();
  if (!root.is_object())
    throw_data_error(
        src, "",
        std::string("expected an object of frame index -> label, got ") + json::type_name(root.type()));
  const std::size_t n = root.size();
  if (frame_count >= 0 && n != static_cast<std::size_t>(frame_count))
    throw_data_error(src, "frames",
                     std::to_string(n) + " labels for " + std::to_string(frame_count) + " anno frames");
  std::vector<std::string> out(n);
  std::vector<bool> seen(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string_view key = root.key_at(i);
    const std::string field = quote_key(key);
    std::size_t k = 0;
    bool ok = !key.empty() && key.size() <= 9 && (key.size() == 1 || key[0] != '0');
    for (char c : key) {
      if (c < '0' || c > '9') ok = false;
      if (ok) k = k * 10 + static_cast<std::size_t>(c - '0');
    }
    if (!ok) throw_data_error(src, field, "key is not a frame index (a decimal integer)");
    if (k >= n) throw_data_error(src, field, "frame index outside 0.." + std::to_string(n - 1));
    if (seen[k]) throw_data_error(src, field, "frame index listed twice");
    seen[k] = true;
    const json::Value v = root.value_at(i);
    if (v.is_string()) {
      out[k] = std::string(v.as_string());
    } else if (v.is_array()) {
      // A multi-label scheme (b2d5: the abilities of the frame): one class per
      // combination, the labels '+'-joined in file order; [] is "NONE".
      std::string joined;
      for (std::size_t j = 0; j < v.size(); ++j) {
        const json::Value e = v.at(j);
        if (!e.is_string())
          throw_data_error(src, field + "[" + std::to_string(j) + "]",
                           std::string("expected a label string, got ") + json::type_name(e.type()));
        if (!joined.empty()) joined += '+';
        joined += e.as_string();
      }
      out[k] = joined.empty() ? "NONE" : joined;
    } else {
      throw_data_error(
          src, field,
          std::string("expected a label string or a list of them, got ") + json::type_name(v.type()));
    }
  }
  return out;
}

namespace {

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

std::vector<fs::path> json_files(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    if (p.extension() == ".json" && p.filename() != "classes.json" && p.filename().string().front() != '.')
      out.push_back(p);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

LabelStore LabelStore::open(const fs::path& root) {
  LabelStore s;
  s.root_ = root;
  if (!is_dir(root)) throw_no_input(root.string(), "labels folder does not exist");
  if (!is_dir(root / "camera_labels"))
    throw_no_input((root / "camera_labels").string(), "no camera_labels/ folder in the labels folder");
  const bool have_scenario = is_dir(root / "scenario_labels");
  if (have_scenario) {
    SkillScheme d;
    d.name = std::string(kDriveMoe7);
    d.folder = root / "scenario_labels";
    d.classes.assign(kDriveMoe7Classes.begin(), kDriveMoe7Classes.end());
    d.required = true;
    d.class_source = "drivemoe-implementation.md §3.1";
    d.drivemoe7_table = true;
    s.schemes_.push_back(std::move(d));
  }
  const fs::path skills = root / "skill_labels";
  if (is_dir(skills)) {
    std::vector<fs::path> dirs;
    std::error_code ec;
    for (fs::directory_iterator it(skills, ec), end; !ec && it != end; it.increment(ec))
      if (it->is_directory() && it->path().filename().string().front() != '.') dirs.push_back(it->path());
    std::sort(dirs.begin(), dirs.end());
    for (const fs::path& dir : dirs) {
      SkillScheme sc;
      sc.name = dir.filename().string();
      sc.folder = dir;
      for (char c : sc.name)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-')
          throw_data_error(dir.string(), "scheme", "scheme folder names use [A-Za-z0-9_-] only");
      if (sc.name == kDriveMoe7) {
        if (have_scenario) {
          s.notes_.push_back("skill_labels/drivemoe7 ignored: scenario_labels/ provides scheme drivemoe7");
          continue;
        }
        sc.classes.assign(kDriveMoe7Classes.begin(), kDriveMoe7Classes.end());
        sc.class_source = "drivemoe-implementation.md §3.1";
        sc.drivemoe7_table = true;
      } else if (fs::exists(dir / "classes.json")) {
        const fs::path cf = dir / "classes.json";
        json::Document doc = json::Document::parse(read_file(cf, std::uint64_t{1} << 20), cf.string());
        const json::Value r = doc.root();
        if (!r.is_array() || r.size() == 0)
          throw_data_error(cf.string(), "", "expected a non-empty array of class names");
        std::set<std::string> seen;
        for (std::size_t i = 0; i < r.size(); ++i) {
          const std::string field = "[" + std::to_string(i) + "]";
          if (!r.at(i).is_string()) throw_data_error(cf.string(), field, "expected a class name string");
          std::string name(r.at(i).as_string());
          if (!seen.insert(name).second)
            throw_data_error(cf.string(), field, "class '" + name + "' listed twice");
          sc.classes.push_back(std::move(name));
        }
        sc.class_source = "classes.json";
      } else {
        std::set<std::string> labels;
        for (const fs::path& f : json_files(dir))
          for (std::string& l : read_label_file(f, -1)) labels.insert(std::move(l));
        sc.classes.assign(labels.begin(), labels.end());
        sc.class_source = "sorted labels";
      }
      s.schemes_.push_back(std::move(sc));
    }
  }
  return s;
}

fs::path LabelStore::camera_file(std::string_view clip) const {
  return root_ / "camera_labels" / (std::string(clip) + ".json");
}

ClipLabels LabelStore::load(std::string_view clip, std::size_t frame_count) const {
  ClipLabels out;
  const fs::path cam = camera_file(clip);
  if (!fs::exists(cam)) throw_no_input(cam.string(), "no camera label file for this clip");
  const std::vector<std::string> cams = read_label_file(cam, static_cast<long long>(frame_count));
  out.camera_code.resize(frame_count);
  for (std::size_t k = 0; k < frame_count; ++k) {
    const auto code = camera_label_code(cams[k]);
    if (!code)
      throw_data_error(
          cam.string(), quote_key(std::to_string(k)),
          "unknown camera label '" + cams[k] + "' (expected NULL or CAM_FRONT_LEFT … CAM_BACK_RIGHT)");
    out.camera_code[k] = static_cast<std::uint8_t>(*code);
  }
  for (const SkillScheme& sc : schemes_) {
    const fs::path f = sc.folder / (std::string(clip) + ".json");
    std::vector<int> ids(frame_count, -1);
    std::vector<std::string> raw(frame_count);
    if (!fs::exists(f)) {
      if (sc.required) throw_no_input(f.string(), "no " + sc.name + " label file for this clip");
    } else {
      raw = read_label_file(f, static_cast<long long>(frame_count));
      for (std::size_t k = 0; k < frame_count; ++k) {
        const auto id = sc.id_of(raw[k]);
        if (!id)
          throw_data_error(f.string(), quote_key(std::to_string(k)),
                           "label '" + raw[k] + "' is not a class of scheme " + sc.name);
        ids[k] = *id;
      }
    }
    out.skill.push_back(std::move(ids));
    out.raw.push_back(std::move(raw));
  }
  return out;
}

}  // namespace dmoe::shards
