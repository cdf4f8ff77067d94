#include "dmoe/labels/labels_folder.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/labels/layout.h"

namespace dmoe::labels {
namespace fs = std::filesystem;

namespace {

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// Stems of the regular files `dir/<stem><suffix>` (no dot files), sorted.
std::vector<std::string> stems(const fs::path& dir, std::string_view suffix) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.empty() || n[0] == '.' || n.size() <= suffix.size()) continue;
    if (n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    std::error_code fec;
    if (!it->is_regular_file(fec)) continue;
    out.push_back(n.substr(0, n.size() - suffix.size()));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

LabelsFolder LabelsFolder::open(const fs::path& root) {
  if (!is_dir(root)) throw_no_input(root.string(), "labels folder not found");
  LabelsFolder f;
  f.root_ = root;
  if (is_dir(root / kCameraLabelsDir))
    f.heads_.push_back({"camera", std::string(kCameraLabelsDir), true, {}});
  const bool have_scenario = is_dir(root / kScenarioLabelsDir);
  if (have_scenario)
    f.heads_.push_back({scheme_name(SkillScheme::kDriveMoE7), std::string(kScenarioLabelsDir), false,
                        SkillScheme::kDriveMoE7});
  std::vector<std::string> dirs;
  std::error_code ec;
  for (fs::directory_iterator it(root / kSkillLabelsDir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code dec;
    const std::string n = it->path().filename().string();
    if (it->is_directory(dec) && !n.empty() && n[0] != '.') dirs.push_back(n);
  }
  std::sort(dirs.begin(), dirs.end());
  for (const std::string& n : dirs) {
    const std::string folder = skill_label_dir(n);
    if (!valid_scheme_name(n))
      throw_data_error((root / folder).string(), "scheme", "scheme folder names use [A-Za-z0-9_-] only");
    const auto scheme = scheme_from_name(n);
    if (scheme == SkillScheme::kDriveMoE7 && have_scenario) {
      f.notes_.push_back(fmt::format("{} ignored: {}/ provides scheme {}", folder, kScenarioLabelsDir, n));
      continue;
    }
    f.heads_.push_back({n, folder, false, scheme});
  }
  if (f.heads_.empty()) {
    for (const std::string& s : stems(root, kLabelFileSuffix))
      if (s + std::string(kLabelFileSuffix) != kManifestFile) {
        f.flat_ = true;
        f.heads_.push_back({"camera", "", true, {}});
        break;
      }
  }
  return f;
}

const LabelHead* LabelsFolder::find(std::string_view head) const {
  for (const LabelHead& h : heads_)
    if (h.name == head) return &h;
  return nullptr;
}

fs::path LabelsFolder::file(const LabelHead& head, std::string_view clip) const {
  const std::string name = std::string(clip) + std::string(kLabelFileSuffix);
  return head.folder.empty() ? root_ / name : root_ / head.folder / name;
}

std::vector<std::string> LabelsFolder::clips(const LabelHead& head) const {
  std::vector<std::string> out = stems(head.folder.empty() ? root_ : root_ / head.folder, kLabelFileSuffix);
  const std::string_view skip = head.folder.empty() ? kManifestFile : kClassesFile;
  std::erase_if(out, [&](const std::string& s) { return s + std::string(kLabelFileSuffix) == skip; });
  return out;
}

std::optional<std::vector<std::string>> LabelsFolder::classes(const LabelHead& head) const {
  if (head.folder.empty()) return std::nullopt;
  const fs::path cf = root_ / head.folder / kClassesFile;
  std::error_code ec;
  if (!fs::exists(cf, ec)) return std::nullopt;
  const std::string src = cf.string();
  const json::Document doc = json::Document::parse(read_file(cf, std::uint64_t{1} << 20), src);
  const json::Value r = doc.root();
  if (!r.is_array() || r.size() == 0)
    throw_data_error(src, "<root>", "expected a non-empty array of class names");
  std::vector<std::string> out;
  std::set<std::string, std::less<>> seen;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const std::string field = fmt::format("[{}]", i);
    if (!r.at(i).is_string()) throw_data_error(src, field, "expected a class name string");
    std::string name(r.at(i).as_string());
    if (!seen.insert(name).second) throw_data_error(src, field, fmt::format("class '{}' listed twice", name));
    out.push_back(std::move(name));
  }
  return out;
}

fs::path LabelsFolder::provenance_file(std::string_view clip) const { return root_ / provenance_path(clip); }

std::vector<std::string> LabelsFolder::provenance_clips() const {
  return flat_ ? std::vector<std::string>{} : stems(root_ / kProvenanceDir, kProvenanceSuffix);
}

fs::path LabelsFolder::manifest_file() const { return root_ / kManifestFile; }

}  // namespace dmoe::labels
