#include "dmoe/labels/layout.h"

#include <fmt/format.h>

#include <cctype>

namespace dmoe::labels {
namespace {

std::string join(std::string_view dir, std::string_view name, std::string_view suffix) {
  std::string out;
  out.reserve(dir.size() + name.size() + suffix.size() + 1);
  out += dir;
  out += '/';
  out += name;
  out += suffix;
  return out;
}

constexpr std::string_view kShardManifestPrefix = "manifest.shard-";

}  // namespace

std::string camera_label_path(std::string_view clip) {
  return join(kCameraLabelsDir, clip, kLabelFileSuffix);
}
std::string scenario_label_path(std::string_view clip) {
  return join(kScenarioLabelsDir, clip, kLabelFileSuffix);
}
std::string skill_label_dir(std::string_view scheme) { return join(kSkillLabelsDir, scheme, ""); }
std::string skill_label_path(std::string_view scheme, std::string_view clip) {
  return join(skill_label_dir(scheme), clip, kLabelFileSuffix);
}
std::string provenance_path(std::string_view clip) { return join(kProvenanceDir, clip, kProvenanceSuffix); }

std::string shard_manifest_name(int index, int count) {
  return fmt::format("{}{:05d}-of-{:05d}.json", kShardManifestPrefix, index, count);
}

bool is_shard_manifest_name(std::string_view n) {
  return n.size() > kShardManifestPrefix.size() + 5 &&
         n.substr(0, kShardManifestPrefix.size()) == kShardManifestPrefix &&
         n.substr(n.size() - 5) == ".json";
}

bool valid_scheme_name(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  return true;
}

}  // namespace dmoe::labels
