// audit.json "checks": the thresholds of the audit config, evaluated.

#include <optional>

#include "audit_sections.h"
#include "dmoe/audit/label_stats.h"

namespace dmoe::audit {

namespace {

std::optional<double> json_double(const Json& j) {
  if (j.is_number()) return j.get<double>();
  return std::nullopt;
}

}  // namespace

void Checks::add(const std::string& name, const std::string& head, const std::optional<double>& threshold,
                 const std::optional<double>& value, bool is_min, const std::string& why_missing) {
  if (!threshold) return;
  const std::string id = head.empty() ? name : name + "[" + head + "]";
  if (!value) {
    skipped.push_back({{"check", id}, {"reason", why_missing}});
    return;
  }
  const bool ok = is_min ? *value >= *threshold : *value <= *threshold;
  list.push_back({{"check", id},
                  {"value", r6(*value)},
                  {"threshold", *threshold},
                  {"op", is_min ? ">=" : "<="},
                  {"passed", ok}});
  if (!ok) failed.push_back(id);
}

Json Checks::json() const {
  return {{"passed", failed.empty()}, {"failed", failed}, {"evaluated", list}, {"skipped", skipped}};
}

Checks section_checks(const AuditInputs& in, const Integrity& integrity, const Agreement& agreement,
                      const Json& temporal_heads) {
  const bool truth_on = in.truth_requested;
  const AgreementResult &against = agreement.against, &truth = agreement.truth;
  const AuditThresholds& th = in.config.thresholds;
  Checks checks;
  checks.add("max_integrity_errors", "", th.max_integrity_errors, static_cast<double>(integrity.errors),
             false, "");
  {
    const auto it = truth.head_scores.find("camera");
    const bool have = it != truth.head_scores.end();
    const std::string why = !truth_on ? "no --truth" : "no comparable truth frames";
    checks.add("min_agreement_truth", "camera", truth_on ? th.min_agreement_truth : std::nullopt,
               have ? it->second.first : std::nullopt, true, why);
    checks.add("min_kappa_truth", "camera", truth_on ? th.min_kappa_truth : std::nullopt,
               have ? it->second.second : std::nullopt, true,
               have && it->second.first ? "kappa undefined (one class)" : why);
  }
  for (const std::string& hn : th.heads) {
    if (in.against) {
      const auto it = against.head_scores.find(hn);
      if (it != against.head_scores.end()) {
        checks.add("min_agreement_against", hn, th.min_agreement_against, it->second.first, true,
                   "no frames compared");
        checks.add("min_kappa_against", hn, th.min_kappa_against, it->second.second, true,
                   it->second.first ? "kappa undefined (both sides use one class)" : "no frames compared");
      }
    }
    if (temporal_heads.contains(hn)) {
      const Json& t = temporal_heads[hn];
      checks.add("max_flip_rate", hn, th.max_flip_rate, json_double(t["flip_rate"]), false, "no transitions");
      checks.add("max_isolated_frame_share", hn, th.max_isolated_frame_share,
                 json_double(t["isolated_frame_share"]), false, "no frames");
    }
  }
  return checks;
}

}  // namespace dmoe::audit
