#include "dmoe/audit/audit_config.h"

#include <algorithm>
#include <initializer_list>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/sha256.h"
#include "dmoe/core/yaml_reader.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/rules/rule_types.h"

namespace dmoe::audit {
namespace {

using yaml::fail;
using yaml::Reader;

void check_range(const std::string& src, const std::string& key, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    fail(src, key,
         "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
}
void check_range(const std::string& src, const std::string& key, const std::optional<double>& v, double lo,
                 double hi) {
  if (v) check_range(src, key, *v, lo, hi);
}

void check_heads(const std::string& src, const std::string& key, const std::vector<std::string>& heads) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < heads.size(); ++i) {
    const auto& names = audit_head_names();
    if (std::find(names.begin(), names.end(), heads[i]) == names.end())
      fail(src, key + "[" + std::to_string(i) + "]",
           "unknown head '" + heads[i] + "' (camera, drivemoe7, b2d5, drivemoe6, scenario13, scenario44)");
    if (!seen.insert(heads[i]).second) fail(src, key + "[" + std::to_string(i) + "]", "listed twice");
  }
}

}  // namespace

const std::vector<std::string>& audit_head_names() {
  static const std::vector<std::string> names = {"camera",    "drivemoe7",  "b2d5",
                                                 "drivemoe6", "scenario13", "scenario44"};
  return names;
}

void validate(const AuditConfig& c, const std::string& src) {
  if (c.schema_version != 1) fail(src, "schema_version", "only schema_version 1 is known");
  if (c.name.empty()) fail(src, "name", "must not be empty");
  const AuditThresholds& t = c.thresholds;
  check_range(src, "thresholds.max_integrity_errors", t.max_integrity_errors, 0, 1e12);
  check_range(src, "thresholds.min_agreement_truth", t.min_agreement_truth, 0, 1);
  check_range(src, "thresholds.min_kappa_truth", t.min_kappa_truth, -1, 1);
  check_range(src, "thresholds.min_agreement_against", t.min_agreement_against, 0, 1);
  check_range(src, "thresholds.min_kappa_against", t.min_kappa_against, -1, 1);
  check_range(src, "thresholds.max_flip_rate", t.max_flip_rate, 0, 1);
  check_range(src, "thresholds.max_isolated_frame_share", t.max_isolated_frame_share, 0, 1);
  check_heads(src, "thresholds.heads", t.heads);
  check_range(src, "balance.warn_majority_share", c.balance.warn_majority_share, 0, 1);
  check_range(src, "balance.warn_min_entropy", c.balance.warn_min_entropy, 0, 1);
  check_range(src, "temporal.short_segment_frames", c.temporal.short_segment_frames, 1, 1000);
  check_heads(src, "temporal.heads", c.temporal.heads);
  if (!labels::camera_label_from_name(c.truth.front_view_label))
    fail(src, "truth.front_view_label", "not a camera label: '" + c.truth.front_view_label + "'");
  for (std::size_t i = 0; i < c.truth.compare_maneuvers.size(); ++i)
    if (c.truth.compare_maneuvers[i].empty())
      fail(src, "truth.compare_maneuvers[" + std::to_string(i) + "]", "must not be empty");
  check_range(src, "agreement.worst_clips", c.agreement.worst_clips, 0, 100000);
  check_range(src, "agreement.examples_per_clip", c.agreement.examples_per_clip, 0, 100000);
  check_range(src, "rules.examples_per_pair", c.rules.examples_per_pair, 0, 1000);
  check_range(src, "pictures.max_samples", c.pictures.max_samples, 0, 1000);
  check_range(src, "pictures.future_frames", c.pictures.future_frames, 0, 10000);
  check_range(src, "pictures.bev_range_m", c.pictures.bev_range_m, 1, 1000);
  check_range(src, "pictures.bev_pixels", c.pictures.bev_pixels, 64, 4096);
  check_range(src, "pictures.tile_width", c.pictures.tile_width, 32, 4096);
}

AuditConfig parse_audit_config(std::string_view yaml_text, const std::string& source) {
  const YAML::Node root = yaml::load(yaml_text, source);
  AuditConfig c;
  Reader r(source);
  if (!root || root.IsNull()) {
    validate(c, source);
    return c;  // an empty file: all defaults
  }
  r.expect_map(root, "",
               {"schema_version", "name", "thresholds", "balance", "temporal", "truth", "agreement", "rules",
                "pictures"});
  r.get(root, "", "schema_version", c.schema_version);
  if (c.schema_version != 1) fail(source, "schema_version", "only schema_version 1 is known");
  r.get(root, "", "name", c.name);
  if (const YAML::Node t =
          r.map(root, "", "thresholds",
                {"max_integrity_errors", "min_agreement_truth", "min_kappa_truth", "min_agreement_against",
                 "min_kappa_against", "max_flip_rate", "max_isolated_frame_share", "heads"})) {
    AuditThresholds& x = c.thresholds;
    const std::string p = "thresholds";
    r.get(t, p, "max_integrity_errors", x.max_integrity_errors);
    r.get(t, p, "min_agreement_truth", x.min_agreement_truth);
    r.get(t, p, "min_kappa_truth", x.min_kappa_truth);
    r.get(t, p, "min_agreement_against", x.min_agreement_against);
    r.get(t, p, "min_kappa_against", x.min_kappa_against);
    r.get(t, p, "max_flip_rate", x.max_flip_rate);
    r.get(t, p, "max_isolated_frame_share", x.max_isolated_frame_share);
    r.get(t, p, "heads", x.heads);
  }
  if (const YAML::Node b = r.map(root, "", "balance", {"warn_majority_share", "warn_min_entropy"})) {
    r.get(b, "balance", "warn_majority_share", c.balance.warn_majority_share);
    r.get(b, "balance", "warn_min_entropy", c.balance.warn_min_entropy);
  }
  if (const YAML::Node t = r.map(root, "", "temporal", {"short_segment_frames", "heads"})) {
    r.get(t, "temporal", "short_segment_frames", c.temporal.short_segment_frames);
    r.get(t, "temporal", "heads", c.temporal.heads);
  }
  if (const YAML::Node t =
          r.map(root, "", "truth", {"compare_maneuvers", "side_views_only", "front_view_label"})) {
    r.get(t, "truth", "compare_maneuvers", c.truth.compare_maneuvers);
    r.get(t, "truth", "side_views_only", c.truth.side_views_only);
    if (const YAML::Node f = t["front_view_label"]; f && f.IsNull())
      c.truth.front_view_label = "NULL";  // an unquoted NULL is YAML's null: the camera label
    else
      r.get(t, "truth", "front_view_label", c.truth.front_view_label);
  }
  if (const YAML::Node a = r.map(root, "", "agreement", {"worst_clips", "examples_per_clip"})) {
    r.get(a, "agreement", "worst_clips", c.agreement.worst_clips);
    r.get(a, "agreement", "examples_per_clip", c.agreement.examples_per_clip);
  }
  if (const YAML::Node a = r.map(root, "", "rules", {"examples_per_pair"}))
    r.get(a, "rules", "examples_per_pair", c.rules.examples_per_pair);
  if (const YAML::Node p =
          r.map(root, "", "pictures",
                {"max_samples", "future_frames", "bev_range_m", "bev_pixels", "tile_width"})) {
    r.get(p, "pictures", "max_samples", c.pictures.max_samples);
    r.get(p, "pictures", "future_frames", c.pictures.future_frames);
    r.get(p, "pictures", "bev_range_m", c.pictures.bev_range_m);
    r.get(p, "pictures", "bev_pixels", c.pictures.bev_pixels);
    r.get(p, "pictures", "tile_width", c.pictures.tile_width);
  }
  validate(c, source);
  return c;
}

AuditConfig load_audit_config(const std::filesystem::path& path) {
  return parse_audit_config(read_file(path, std::uint64_t{1} << 24), path.string());
}

Json to_json(const AuditConfig& c) {
  auto opt = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
  Json j;
  j["schema_version"] = c.schema_version;
  j["name"] = c.name;
  const AuditThresholds& t = c.thresholds;
  j["thresholds"] = {{"max_integrity_errors", opt(t.max_integrity_errors)},
                     {"min_agreement_truth", opt(t.min_agreement_truth)},
                     {"min_kappa_truth", opt(t.min_kappa_truth)},
                     {"min_agreement_against", opt(t.min_agreement_against)},
                     {"min_kappa_against", opt(t.min_kappa_against)},
                     {"max_flip_rate", opt(t.max_flip_rate)},
                     {"max_isolated_frame_share", opt(t.max_isolated_frame_share)},
                     {"heads", t.heads}};
  j["balance"] = {{"warn_majority_share", c.balance.warn_majority_share},
                  {"warn_min_entropy", c.balance.warn_min_entropy}};
  j["temporal"] = {{"short_segment_frames", c.temporal.short_segment_frames}, {"heads", c.temporal.heads}};
  j["truth"] = {{"compare_maneuvers", c.truth.compare_maneuvers},
                {"side_views_only", c.truth.side_views_only},
                {"front_view_label", c.truth.front_view_label}};
  j["agreement"] = {{"worst_clips", c.agreement.worst_clips},
                    {"examples_per_clip", c.agreement.examples_per_clip}};
  j["rules"] = {{"examples_per_pair", c.rules.examples_per_pair}};
  j["pictures"] = {{"max_samples", c.pictures.max_samples},
                   {"future_frames", c.pictures.future_frames},
                   {"bev_range_m", c.pictures.bev_range_m},
                   {"bev_pixels", c.pictures.bev_pixels},
                   {"tile_width", c.pictures.tile_width}};
  return j;
}

std::string config_hash(const AuditConfig& cfg) { return sha256_hex(to_json(cfg).dump()); }

}  // namespace dmoe::audit
