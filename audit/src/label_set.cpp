#include "dmoe/audit/label_set.h"

#include <algorithm>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/sha256.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/labels/label_file.h"
#include "dmoe/labels/labels_folder.h"
#include "dmoe/labels/layout.h"
#include "dmoe/labels/provenance.h"
#include "dmoe/labels/skill_classes.h"
#include "dmoe/rules/rule_types.h"
#include "dmoe/rules/rules_config.h"

namespace dmoe::audit {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> scheme_class_names(labels::SkillScheme s) {
  std::vector<std::string> out;
  for (const labels::SchemeClass& c : labels::scheme_classes(s)) out.emplace_back(c.name);
  return out;
}

constexpr std::uint64_t kMaxLabelFileBytes = std::uint64_t{1} << 28;

std::uint16_t class_code(const HeadSpec& head, std::string_view label) {
  const auto it = std::find(head.classes.begin(), head.classes.end(), label);
  return it == head.classes.end() ? kInvalidCode : static_cast<std::uint16_t>(it - head.classes.begin());
}

void read_head_file(const fs::path& path, const HeadSpec& head, HeadFile& out, std::string& sha) {
  try {
    std::string text = read_file(path, kMaxLabelFileBytes);
    sha = sha256_hex(text);
    const labels::LabelFile f = labels::parse_label_file(
        std::move(text), path.string(),
        {std::nullopt, head.multi_label ? labels::LabelValues::kLists : labels::LabelValues::kStrings});
    out.codes.reserve(f.size());
    for (std::size_t k = 0; k < f.size(); ++k) {
      if (head.multi_label) {
        // The bit mask of the frame's classes; invalid when any is no class.
        std::uint16_t mask = 0;
        bool bad = false;
        for (const std::string& l : f.labels(k)) {
          const std::uint16_t c = class_code(head, l);
          if (c == kInvalidCode) {
            ++out.invalid[l];
            bad = true;
          } else {
            mask = static_cast<std::uint16_t>(mask | (1u << c));
          }
        }
        out.codes.push_back(bad ? kInvalidCode : mask);
        continue;
      }
      // Labels come in runs: reuse the previous frame's lookup.
      const std::string& l = f.label(k);
      const std::uint16_t c = k > 0 && l == f.label(k - 1) ? out.codes.back() : class_code(head, l);
      if (c == kInvalidCode) ++out.invalid[l];
      out.codes.push_back(c);
    }
  } catch (const Error& e) {
    out.codes.clear();
    out.invalid.clear();
    out.error = e.what();
  }
}

std::uint8_t camera_id(std::string_view s) {
  const auto l = labels::camera_label_from_name(s);
  return l ? static_cast<std::uint8_t>(*l) : std::uint8_t{0xFF};
}

// provenance/<clip>.jsonl, reduced to what the audit uses.
void read_provenance(const fs::path& path, ClipProvenance& out, std::string& sha) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const Error& e) {
    out.error = e.what();
    return;
  }
  sha = sha256_hex(text);
  const std::string src = path.string();
  try {
    labels::parse_provenance(
        std::move(text), src,
        [&](const labels::ProvenanceHeader& h) {
          out.config_hash = h.config_hash;
          out.tool_version = h.tool_version;
        },
        [&](const labels::ProvenanceFrame& pf, std::size_t line_no) {
          ProvFrame f;
          const auto rid = pf.rule == rules::rule_name(rules::RuleId::kNone)
                               ? std::optional<rules::RuleId>(rules::RuleId::kNone)
                               : rules::rule_from_name(pf.rule);
          if (!rid)
            throw_data_error(src, "line " + std::to_string(line_no) + ": rule",
                             "unknown rule '" + std::string(pf.rule) + "'");
          f.winner = static_cast<std::uint8_t>(*rid);
          f.label = camera_id(pf.label);
          f.raw = camera_id(pf.raw);
          if (!pf.smoothing.empty()) {
            f.smoothing = 4;
            for (std::uint8_t k = 1; k < 4; ++k)
              if (pf.smoothing == kSmoothingNames[k]) f.smoothing = k;
          }
          for (const labels::RuleConsidered& c : pf.considered) {
            const auto r = rules::rule_from_name(c.rule);
            if (!r || *r == rules::RuleId::kNone) continue;
            const std::size_t bit = static_cast<std::size_t>(*r) - 1;
            if (c.fired)
              f.fired = static_cast<std::uint8_t>(f.fired | (1u << bit));
            else
              ++out.reasons[bit][std::string(c.reason)];
          }
          out.frames.push_back(f);
        });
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

}  // namespace

const std::vector<HeadSpec>& head_specs() {
  static const std::vector<HeadSpec> specs = [] {
    std::vector<HeadSpec> v;
    HeadSpec cam{"camera", false, true, {}};
    for (labels::CameraLabel l : labels::kAllCameraLabels)
      cam.classes.emplace_back(labels::camera_label_name(l));
    v.push_back(cam);
    for (labels::SkillScheme s :
         {labels::SkillScheme::kDriveMoE7, labels::SkillScheme::kB2d5, labels::SkillScheme::kDriveMoE6,
          labels::SkillScheme::kScenario13, labels::SkillScheme::kScenario44})
      v.push_back({labels::scheme_name(s), labels::scheme_multi_label(s), labels::scheme_per_frame(s),
                   scheme_class_names(s)});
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
  std::vector<std::string> names;
  for (std::size_t k = 0; k < head.classes.size(); ++k)
    if (code & (1u << k)) names.push_back(head.classes[k]);
  return labels::multi_label_key(names);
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
  const labels::LabelsFolder folder = labels::LabelsFolder::open(root);
  LabelSet set;
  set.root = root;
  set.flat = folder.flat();

  std::error_code ec;
  const fs::path manifest = folder.manifest_file();
  if (fs::is_regular_file(manifest, ec)) {
    const std::string text = read_file(manifest);
    set.manifest_sha256 = sha256_hex(text);
    set.manifest = labels::parse_manifest(text, manifest.string());
  }

  // The heads the audit knows, in head_specs() order.
  std::vector<Task> tasks;
  for (const HeadSpec& h : head_specs()) {
    const labels::LabelHead* lh = folder.find(h.name);
    if (!lh) continue;
    set.heads.push_back(h.name);
    set.files[h.name];
    const std::string prefix = lh->folder.empty() ? std::string() : lh->folder + "/";
    for (const std::string& clip : folder.clips(*lh))
      tasks.push_back({&h, clip, folder.file(*lh, clip), prefix + clip + ".json"});
  }
  if (set.heads.empty())
    throw_no_input(
        root.string(),
        "no label folder (camera_labels/, scenario_labels/, skill_labels/<scheme>/) and no *.json");
  const std::size_t label_tasks = tasks.size();
  if (options.provenance)
    for (const std::string& clip : folder.provenance_clips())
      tasks.push_back({nullptr, clip, folder.provenance_file(clip), labels::provenance_path(clip)});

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
