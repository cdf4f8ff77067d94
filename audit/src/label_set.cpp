#include "dmoe/audit/label_set.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/sha256.h"
#include "dmoe/rules/label_file.h"
#include "dmoe/rules/rule_types.h"
#include "dmoe/rules/rules_config.h"
#include "dmoe/rules/skill_schemes.h"

namespace dmoe::audit {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> scheme_class_names(rules::SkillScheme s) {
  std::vector<std::string> out;
  for (const rules::SchemeClass& c : rules::scheme_classes(s)) out.emplace_back(c.name);
  return out;
}

constexpr std::uint64_t kMaxLabelFileBytes = std::uint64_t{1} << 28;

// b2d5 files: {"0": ["Merging", ...], ...} (label_file.h, multi-label layout).
void parse_multi_label(std::string text, const std::string& source, const HeadSpec& head, HeadFile& out) {
  const json::Document doc = json::Document::parse(std::move(text), source);
  const json::Value root = doc.root();
  if (!root.is_object())
    throw_data_error(source, "<root>",
                     std::string("expected an object, got ") + json::type_name(root.type()));
  out.codes.reserve(root.size());
  for (std::size_t i = 0; i < root.size(); ++i) {
    const std::string want = std::to_string(i);
    if (root.key_at(i) != want)
      throw_data_error(source, "key " + std::string(root.key_at(i)),
                       "expected key \"" + want + "\" (keys must be 0..N-1 in order)");
    const json::Value v = root.value_at(i);
    if (!v.is_array())
      throw_data_error(source, "value of " + want,
                       std::string("expected a list, got ") + json::type_name(v.type()));
    std::uint16_t mask = 0;
    bool bad = false;
    for (std::size_t k = 0; k < v.size(); ++k) {
      const json::Value e = v.at(k);
      if (!e.is_string())
        throw_data_error(source, "value of " + want + "[" + std::to_string(k) + "]",
                         std::string("expected a string, got ") + json::type_name(e.type()));
      const auto it = std::find(head.classes.begin(), head.classes.end(), e.as_string());
      if (it == head.classes.end()) {
        ++out.invalid[std::string(e.as_string())];
        bad = true;
      } else {
        mask = static_cast<std::uint16_t>(mask | (1u << (it - head.classes.begin())));
      }
    }
    out.codes.push_back(bad ? kInvalidCode : mask);
  }
}

void read_head_file(const fs::path& path, const HeadSpec& head, HeadFile& out, std::string& sha) {
  try {
    std::string text = read_file(path, kMaxLabelFileBytes);
    sha = sha256_hex(text);
    if (head.multi_label) {
      parse_multi_label(std::move(text), path.string(), head, out);
      return;
    }
    const std::vector<std::string> labels = rules::parse_label_file(std::move(text), path.string());
    out.codes.reserve(labels.size());
    // Labels come in runs: reuse the previous frame's lookup.
    const std::string* last = nullptr;
    for (const std::string& l : labels) {
      if (last && l == *last) {
        out.codes.push_back(out.codes.back());
        if (out.codes.back() == kInvalidCode) ++out.invalid[l];
        continue;
      }
      last = &l;
      const auto it = std::find(head.classes.begin(), head.classes.end(), l);
      if (it == head.classes.end()) {
        ++out.invalid[l];
        out.codes.push_back(kInvalidCode);
      } else {
        out.codes.push_back(static_cast<std::uint16_t>(it - head.classes.begin()));
      }
    }
  } catch (const Error& e) {
    out.codes.clear();
    out.error = e.what();
  }
}

std::string str_field(const json::Value& obj, std::string_view key) {
  const json::Value v = obj.find(key);
  return v.is_string() ? std::string(v.as_string()) : std::string();
}

std::uint8_t camera_id(std::string_view s) {
  const auto l = rules::camera_label_from_name(s);
  return l ? static_cast<std::uint8_t>(*l) : std::uint8_t{0xFF};
}

// provenance/<clip>.jsonl: header line, then one line per frame (annotate/README.md "Provenance").
void read_provenance(const fs::path& path, ClipProvenance& out, std::string& sha) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const Error& e) {
    out.error = e.what();
    return;
  }
  sha = sha256_hex(text);
  json::Document doc;
  std::size_t pos = 0, line_no = 0;
  std::string line;
  const std::string src = path.string();
  try {
    while (pos < text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      line.assign(text, pos, end - pos);
      pos = end + 1;
      ++line_no;
      if (line.empty()) continue;
      doc.reparse(std::move(line), src + ":" + std::to_string(line_no));
      const json::Value root = doc.root();
      if (!root.is_object())
        throw_data_error(src, "line " + std::to_string(line_no), "expected a JSON object");
      if (line_no == 1) {
        if (str_field(root, "format") != "dmoe-annotate-provenance")
          throw_data_error(src, "line 1: format", "expected \"dmoe-annotate-provenance\"");
        out.config_hash = str_field(root, "config_hash");
        out.tool_version = str_field(root, "tool_version");
        line = doc.release_text();
        continue;
      }
      ProvFrame f;
      const std::string rule = str_field(root, "rule");
      const auto rid =
          rule == "none" ? std::optional<rules::RuleId>(rules::RuleId::kNone) : rules::rule_from_name(rule);
      if (!rid)
        throw_data_error(src, "line " + std::to_string(line_no) + ": rule", "unknown rule '" + rule + "'");
      f.winner = static_cast<std::uint8_t>(*rid);
      f.label = camera_id(str_field(root, "label"));
      f.raw = camera_id(str_field(root, "raw"));
      const std::string sm = str_field(root, "smoothing");
      if (!sm.empty()) {
        f.smoothing = 4;
        for (std::uint8_t k = 1; k < 4; ++k)
          if (sm == kSmoothingNames[k]) f.smoothing = k;
      }
      const json::Value considered = root.find("considered");
      for (std::size_t k = 0; k < considered.size(); ++k) {
        const auto r = rules::rule_from_name(considered.key_at(k));
        const json::Value v = considered.value_at(k);
        if (!r || *r == rules::RuleId::kNone || !v.is_string()) continue;
        const std::size_t bit = static_cast<std::size_t>(*r) - 1;
        const std::string_view reason = v.as_string();
        if (reason.substr(0, 6) == "fired:")
          f.fired = static_cast<std::uint8_t>(f.fired | (1u << bit));
        else
          ++out.reasons[bit][std::string(reason)];
      }
      out.frames.push_back(f);
      line = doc.release_text();
    }
    if (line_no == 0) throw_data_error(src, "line 1", "empty provenance file");
  } catch (const Error& e) {
    out.error = e.what();
  }
}

struct Task {
  const HeadSpec* head = nullptr;  // nullptr: provenance
  std::string clip;
  fs::path path;
  std::string rel;
};

std::vector<fs::path> files_with_suffix(const fs::path& dir, std::string_view suffix) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.empty() || n[0] == '.' || n.size() <= suffix.size()) continue;
    if (n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    if (!e.is_regular_file(ec)) continue;
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string stem_without(const fs::path& p, std::string_view suffix) {
  const std::string n = p.filename().string();
  return n.substr(0, n.size() - suffix.size());
}

}  // namespace

const std::vector<HeadSpec>& head_specs() {
  static const std::vector<HeadSpec> specs = [] {
    std::vector<HeadSpec> v;
    HeadSpec cam{"camera", "camera_labels", false, true, {}};
    for (rules::CameraLabel l : rules::kAllCameraLabels)
      cam.classes.emplace_back(rules::camera_label_name(l));
    v.push_back(cam);
    v.push_back(
        {"drivemoe7", "scenario_labels", false, true, scheme_class_names(rules::SkillScheme::kDriveMoE7)});
    for (rules::SkillScheme s : {rules::SkillScheme::kB2d5, rules::SkillScheme::kDriveMoE6,
                                 rules::SkillScheme::kScenario13, rules::SkillScheme::kScenario44}) {
      const std::string n = rules::scheme_name(s);
      v.push_back({n, "skill_labels/" + n, rules::scheme_multi_label(s), false, scheme_class_names(s)});
    }
    // scenario44's default fallback for an unknown scenario / NoScenario ("UNKNOWN", rules/README.md
    // "Skill schemes") is no XML type but a value the annotator writes: a class of its own here.
    v.back().classes.push_back(rules::SkillFallback{}.scenario44);
    return v;
  }();
  return specs;
}

const HeadSpec* find_head(std::string_view name) {
  for (const HeadSpec& h : head_specs())
    if (h.name == name) return &h;
  return nullptr;
}

std::string code_name(const HeadSpec& head, std::uint16_t code) {
  if (code == kInvalidCode) return "<invalid>";
  if (!head.multi_label) return code < head.classes.size() ? head.classes[code] : "<invalid>";
  std::string s;
  for (std::size_t k = 0; k < head.classes.size(); ++k)
    if (code & (1u << k)) s += (s.empty() ? "" : "+") + head.classes[k];
  return s.empty() ? "[]" : s;
}

bool LabelSet::has_head(std::string_view head) const {
  return std::find(heads.begin(), heads.end(), head) != heads.end();
}

const HeadFile* LabelSet::find(std::string_view head, std::string_view clip) const {
  const auto h = files.find(std::string(head));
  if (h == files.end()) return nullptr;
  const auto c = h->second.find(std::string(clip));
  return c == h->second.end() ? nullptr : &c->second;
}

LabelSet load_label_set(const fs::path& root, const LabelSetOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw_no_input(root.string(), "labels folder not found");
  LabelSet set;
  set.root = root;

  const fs::path manifest = root / "manifest.json";
  if (fs::is_regular_file(manifest, ec)) {
    const std::string text = read_file(manifest);
    set.manifest_sha256 = sha256_hex(text);
    try {
      set.manifest = Json::parse(text);
    } catch (const std::exception& e) {
      throw_data_error(manifest.string(), "<root>", std::string("not valid JSON: ") + e.what());
    }
    if (!set.manifest->is_object()) throw_data_error(manifest.string(), "<root>", "expected an object");
  }

  std::vector<Task> tasks;
  for (const HeadSpec& h : head_specs()) {
    if (!fs::is_directory(root / h.folder, ec)) continue;
    set.heads.push_back(h.name);
    set.files[h.name];
    for (const fs::path& p : files_with_suffix(root / h.folder, ".json"))
      tasks.push_back({&h, stem_without(p, ".json"), p, h.folder + "/" + p.filename().string()});
  }
  if (set.heads.empty()) {
    // A flat folder of camera label files (the upstream release layout).
    for (const fs::path& p : files_with_suffix(root, ".json")) {
      if (p.filename() == "manifest.json") continue;
      tasks.push_back({&head_specs()[0], stem_without(p, ".json"), p, p.filename().string()});
    }
    if (tasks.empty())
      throw_no_input(
          root.string(),
          "no label folder (camera_labels/, scenario_labels/, skill_labels/<scheme>/) and no *.json");
    set.flat = true;
    set.heads.push_back("camera");
    set.files["camera"];
  }
  const std::size_t label_tasks = tasks.size();
  if (options.provenance && !set.flat)
    for (const fs::path& p : files_with_suffix(root / "provenance", ".jsonl"))
      tasks.push_back({nullptr, stem_without(p, ".jsonl"), p, "provenance/" + p.filename().string()});

  std::vector<HeadFile> head_files(label_tasks);
  std::vector<ClipProvenance> provs(tasks.size() - label_tasks);
  std::vector<std::string> shas(tasks.size());
  parallel_for(tasks.size(), resolve_workers(options.workers, tasks.size()), [&](std::size_t i) {
    const Task& t = tasks[i];
    if (t.head)
      read_head_file(t.path, *t.head, head_files[i], shas[i]);
    else
      read_provenance(t.path, provs[i - label_tasks], shas[i]);
  });

  std::string labels_index, prov_index;
  std::vector<std::size_t> order(tasks.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return tasks[a].rel < tasks[b].rel; });
  for (std::size_t i : order) {
    std::string& idx = i < label_tasks ? labels_index : prov_index;
    idx += tasks[i].rel + "\t" + (shas[i].empty() ? std::string("unreadable") : shas[i]) + "\n";
  }
  set.labels_sha256 = sha256_hex(labels_index);
  set.provenance_sha256 = prov_index.empty() ? std::string() : sha256_hex(prov_index);
  set.label_files = label_tasks;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (i < label_tasks)
      set.files[tasks[i].head->name][tasks[i].clip] = std::move(head_files[i]);
    else
      set.provenance[tasks[i].clip] = std::move(provs[i - label_tasks]);
  }
  return set;
}

}  // namespace dmoe::audit
