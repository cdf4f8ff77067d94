// The sections of audit.json, one file each in audit/src/ (private to audit/src), and the
// helpers they share. run_audit (audit_runner.cpp) calls them in the order of audit.json.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "audit_data.h"
#include "dmoe/audit/audit.h"
#include "dmoe/audit/html_report.h"
#include "dmoe/audit/label_stats.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/dataset/camera.h"

namespace dmoe::audit {

class MapCache;

inline double r6(double x) { return std::round(x * 1e6) / 1e6; }
inline Json rate(std::uint64_t a, std::uint64_t b) {
  return b ? Json(r6(static_cast<double>(a) / static_cast<double>(b))) : Json(nullptr);
}
inline Json opt_json(const std::optional<double>& v) { return v ? Json(r6(*v)) : Json(nullptr); }

// Lists in audit.json are capped (their full count is given beside them).
inline constexpr std::size_t kMaxListed = 200;

template <class T>
void push_capped(Json& arr, T&& v) {
  if (arr.size() < kMaxListed) arr.push_back(std::forward<T>(v));
}

inline std::string frame_id(const std::string& clip, std::size_t pos) {
  return clip + ":" + std::to_string(pos);
}

// The front camera: always an input, never a camera label.
inline bool front_view(std::string_view camera) {
  return camera == dataset::camera_sensor(dataset::Camera::kFront);
}

// audit_runner.cpp: creates a report folder (kCantCreate naming --out).
void ensure_dir(const std::filesystem::path& p);

// inputs.cpp: LABELS, --against, --splits, the data root's clips, their truth (with --truth).
AuditInputs read_inputs(const AuditOptions& o);

// provenance.cpp
Json section_provenance(const AuditInputs& in, const AuditOptions& o);

// integrity.cpp
struct Integrity {
  Json json;
  std::size_t errors = 0;
};
Integrity section_integrity(const AuditInputs& in);

// balance.cpp (balance, breakdowns), rule_coverage.cpp
Json section_balance(const AuditInputs& in);
Json section_breakdowns(const AuditInputs& in);
Json section_rules(const AuditInputs& in);

// temporal.cpp: adds the isolated segments to `candidates`.
Json section_temporal(const AuditInputs& in, std::vector<Candidate>& candidates);

// agreement.cpp (--against and the helpers), truth_agreement.cpp (--truth). Both add their
// disagreement runs to `candidates`.
struct AgreementResult {
  Json json;
  std::map<std::string, std::pair<std::optional<double>, std::optional<double>>> head_scores;  // raw, kappa
};
struct Agreement {
  Json json;
  AgreementResult against, truth;
};
Agreement section_agreement(const AuditInputs& in, std::vector<Candidate>& candidates);
AgreementResult section_against(const AuditInputs& in, std::vector<Candidate>& candidates);
AgreementResult section_truth(const AuditInputs& in, std::vector<Candidate>& candidates);

struct ClipAgreement {
  std::string clip;
  std::uint64_t frames = 0, agree = 0;
  std::vector<std::size_t> disagreements;  // positions (capped)
};
Json confusion_json(const Confusion& m, const std::vector<std::string>& classes, const std::string& ref_name);
Json worst_clips_json(std::vector<ClipAgreement> rows, const AuditConfig& cfg);
void run_candidates(const std::string& kind, const std::string& clip, const std::vector<std::uint8_t>& bad,
                    std::vector<Candidate>& out, const std::string& what);

// checks.cpp
struct Checks {
  Json list = Json::array();
  Json skipped = Json::array();
  std::vector<std::string> failed;

  void add(const std::string& name, const std::string& head, const std::optional<double>& threshold,
           const std::optional<double>& value, bool is_min, const std::string& why_missing);
  Json json() const;
};
Checks section_checks(const AuditInputs& in, const Integrity& integrity, const Agreement& agreement,
                      const Json& temporal);

// samples.cpp: the chosen frames drawn into out/samples/.
struct Pictures {
  Json frames = Json::array();
  std::vector<SampleImages> images;
};
Pictures section_samples(const AuditInputs& in, const AuditOptions& o,
                         const std::vector<Candidate>& candidates, MapCache& maps);

// scene.cpp: the --gltf scene (null without --gltf).
Json section_gltf(const AuditInputs& in, const AuditOptions& o, const std::string& clip, std::size_t pos,
                  MapCache& maps);

}  // namespace dmoe::audit
