// audit.json "provenance": what was audited, with which tool and configuration.

#include <map>

#include "audit_sections.h"
#include "dmoe/audit/audit_config.h"
#include "dmoe/core/sha256.h"
#include "dmoe/core/version.h"
#include "dmoe/labels/camera_label.h"

namespace dmoe::audit {

namespace {

Json labels_provenance(const LabelSet& s) {
  Json j;
  j["path"] = s.root.string();
  j["layout"] = s.flat ? "flat" : "annotate";
  j["heads"] = s.heads;
  j["label_files"] = s.label_files;
  j["labels_sha256"] = s.labels_sha256;
  j["manifest"] = s.manifest.has_value();
  if (s.manifest) {
    const labels::Manifest& m = *s.manifest;
    j["manifest_sha256"] = s.manifest_sha256;
    j["annotate_tool_version"] = m.tool_version;
    j["rules_config"] = {
        {"name", m.config.name}, {"schema_version", m.config.schema_version}, {"hash", m.config.hash}};
    j["schemes"] = m.schemes;
  }
  if (!s.provenance.empty()) {
    j["provenance_files"] = s.provenance.size();
    j["provenance_sha256"] = s.provenance_sha256;
    std::map<std::string, std::size_t> hashes;
    for (const auto& [clip, p] : s.provenance)
      if (p.error.empty()) ++hashes[p.config_hash];
    j["provenance_config_hashes"] = hashes;
  }
  return j;
}

}  // namespace

Json section_provenance(const AuditInputs& in, const AuditOptions& o) {
  Json j;
  j["tool"] = "dmoe audit";
  j["tool_version"] = version();
  j["labels"] = labels_provenance(in.labels);
  std::string clip_index;
  std::size_t data_clips = 0;
  for (const ClipInfo& c : in.clips)
    if (c.in_data) {
      ++data_clips;
      clip_index += c.name + "\t" + std::to_string(c.frames) + "\n";
    }
  j["data"] = {
      {"path", o.data_root.string()}, {"clips", data_clips}, {"clip_list_sha256", sha256_hex(clip_index)}};
  j["against"] = in.against ? labels_provenance(*in.against) : Json(nullptr);
  if (o.truth) {
    std::string idx;
    std::size_t n = 0;
    for (const ClipInfo& c : in.clips)
      if (c.truth) {
        ++n;
        idx += c.name + "\t" + c.truth->sha + "\n";
      }
    j["truth"] = {{"files", n}, {"sha256", sha256_hex(idx)}};
  } else {
    j["truth"] = nullptr;
  }
  if (in.splits) {
    Json names = Json::array();
    for (const auto& s : in.splits->splits()) names.push_back(s.name);
    j["splits"] = {{"path", o.splits.string()}, {"sha256", in.splits_sha256}, {"splits", names}};
  } else {
    j["splits"] = nullptr;
  }
  j["audit_config"] = {{"source", o.config.empty() ? std::string("built-in") : o.config.string()},
                       {"name", in.config.name},
                       {"schema_version", in.config.schema_version},
                       {"hash", config_hash(in.config)},
                       {"values", to_json(in.config)}};
  j["seed"] = o.seed;
  return j;
}

}  // namespace dmoe::audit
