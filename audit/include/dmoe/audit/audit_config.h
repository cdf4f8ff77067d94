// The audit's versioned config (audit/config/audit_v1.yaml): thresholds whose
// breach gives exit code 3, and report settings. One loader, strict keys:
// every error is Error(ExitCode::kConfig = 78, <file>, <key path>, <why>).
// The built-in defaults equal the shipped file (tested).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::audit {

struct AuditThresholds {
  std::optional<double> max_integrity_errors = 0;
  std::optional<double> min_agreement_truth = 0.90;
  std::optional<double> min_kappa_truth;  // disabled
  std::optional<double> min_agreement_against;
  std::optional<double> min_kappa_against = 0.60;
  std::optional<double> max_flip_rate = 0.05;
  std::optional<double> max_isolated_frame_share = 0.02;
  std::vector<std::string> heads = {"camera", "drivemoe7"};
};

struct AuditConfig {
  int schema_version = 1;
  std::string name = "audit_v1";
  AuditThresholds thresholds;
  struct Balance {
    double warn_majority_share = 0.80;
    double warn_min_entropy = 0.50;
  } balance;
  struct Temporal {
    int short_segment_frames = 2;
    std::vector<std::string> heads = {"camera", "drivemoe7"};
  } temporal;
  struct Truth {
    // Sidecar maneuvers compared for the thresholds; empty: every maneuver.
    std::vector<std::string> compare_maneuvers;
    // Only frames whose sidecar critical_camera names a view (not NULL / CAM_FRONT) count for the
    // thresholds, as the annotate agreement test does (rules/README.md: 886/896 = 98.9 % on mini).
    bool side_views_only = true;
    std::string front_view_label = "NULL";
  } truth;
  struct Agreement {
    int worst_clips = 10;
    int examples_per_clip = 5;
  } agreement;
  struct Rules {
    int examples_per_pair = 3;
  } rules;
  struct Pictures {
    int max_samples = 12;
    int future_frames = 40;
    double bev_range_m = 40.0;
    int bev_pixels = 480;
    int tile_width = 320;
  } pictures;
};

// The head names a config may list (thresholds.heads, temporal.heads).
const std::vector<std::string>& audit_head_names();

// Error(kNoInput) for a missing file; Error(kConfig, file, key) otherwise.
AuditConfig load_audit_config(const std::filesystem::path& path);
AuditConfig parse_audit_config(std::string_view yaml_text, const std::string& source);
// Range checks (Error(kConfig, source, key)).
void validate(const AuditConfig& cfg, const std::string& source);

Json to_json(const AuditConfig& cfg);             // canonical values, fixed key order
std::string config_hash(const AuditConfig& cfg);  // sha256 of to_json(cfg).dump()

}  // namespace dmoe::audit
