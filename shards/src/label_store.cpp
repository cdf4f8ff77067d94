#include "dmoe/shards/label_store.h"

#include <set>

#include "dmoe/core/error.h"
#include "dmoe/labels/label_file.h"
#include "dmoe/labels/layout.h"
#include "dmoe/labels/skill_classes.h"

namespace dmoe::shards {
namespace fs = std::filesystem;

namespace {

constexpr const char* kDriveMoE7Source = "drivemoe-implementation.md §3.1";

std::string frame_field(std::size_t k) { return "\"" + std::to_string(k) + "\""; }

std::vector<std::string> drivemoe7_classes() {
  std::vector<std::string> out;
  for (labels::Skill s : labels::kAllSkills) out.emplace_back(labels::skill_name(s));
  return out;
}

}  // namespace

std::optional<int> SkillScheme::id_of(std::string_view label) const {
  if (drivemoe7_table) {
    const auto s = labels::skill_from_label(label);
    return s ? std::optional<int>(static_cast<int>(*s)) : std::nullopt;
  }
  for (std::size_t i = 0; i < classes.size(); ++i)
    if (classes[i] == label) return static_cast<int>(i);
  return std::nullopt;
}

LabelStore LabelStore::open(const fs::path& root) {
  LabelStore s;
  s.folder_ = labels::LabelsFolder::open(root);
  const labels::LabelHead* camera = s.folder_.find("camera");
  if (!camera || s.folder_.flat())
    throw_no_input((root / labels::kCameraLabelsDir).string(),
                   "no camera_labels/ folder in the labels folder");
  for (const labels::LabelHead& h : s.folder_.heads()) {
    if (h.camera) continue;
    SkillScheme sc;
    sc.name = h.name;
    sc.folder = root / h.folder;
    if (h.scheme == labels::SkillScheme::kDriveMoE7) {
      sc.classes = drivemoe7_classes();
      sc.required = h.folder == labels::kScenarioLabelsDir;
      sc.class_source = kDriveMoE7Source;
      sc.drivemoe7_table = true;
    } else if (auto classes = s.folder_.classes(h)) {
      sc.classes = std::move(*classes);
      sc.class_source = "classes.json";
    } else {
      std::set<std::string> found;
      for (const std::string& clip : s.folder_.clips(h))
        for (std::string& l : labels::read_label_file(s.folder_.file(h, clip)).strings())
          found.insert(std::move(l));
      sc.classes.assign(found.begin(), found.end());
      sc.class_source = "sorted labels";
    }
    s.schemes_.push_back(std::move(sc));
  }
  return s;
}

fs::path LabelStore::camera_file(std::string_view clip) const {
  return root() / labels::camera_label_path(clip);
}

ClipLabels LabelStore::load(std::string_view clip, std::size_t frame_count) const {
  ClipLabels out;
  const fs::path cam = camera_file(clip);
  if (!fs::exists(cam)) throw_no_input(cam.string(), "no camera label file for this clip");
  const labels::LabelFileShape shape{frame_count, labels::LabelValues::kAny};
  const std::vector<std::string> cams = labels::read_label_file(cam, shape).strings();
  out.camera.resize(frame_count);
  for (std::size_t k = 0; k < frame_count; ++k) {
    const auto l = labels::camera_label_from_name(cams[k]);
    if (!l)
      throw_data_error(
          cam.string(), frame_field(k),
          "unknown camera label '" + cams[k] + "' (expected NULL or CAM_FRONT_LEFT … CAM_BACK_RIGHT)");
    out.camera[k] = *l;
  }
  for (const SkillScheme& sc : schemes_) {
    const fs::path f = sc.folder / (std::string(clip) + std::string(labels::kLabelFileSuffix));
    std::vector<int> ids(frame_count, -1);
    std::vector<std::string> raw(frame_count);
    if (!fs::exists(f)) {
      if (sc.required) throw_no_input(f.string(), "no " + sc.name + " label file for this clip");
    } else {
      raw = labels::read_label_file(f, shape).strings();
      for (std::size_t k = 0; k < frame_count; ++k) {
        const auto id = sc.id_of(raw[k]);
        if (!id)
          throw_data_error(f.string(), frame_field(k),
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
