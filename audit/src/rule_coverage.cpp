// audit.json "rules": which rules fired, from the provenance records.

#include <algorithm>
#include <array>
#include <bit>
#include <map>
#include <set>

#include "audit_sections.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/rules/rule_types.h"

namespace dmoe::audit {
namespace {

constexpr std::size_t R = rules::kAllRules.size();

struct PerRule {
  std::uint64_t fired = 0, overlaps = 0, won = 0, overridden = 0;
  std::set<std::uint8_t> polarity;
  std::map<std::string, std::uint64_t> reasons;
  std::map<std::string, std::uint64_t> fired_by_scenario;
};
struct Pair {
  std::uint64_t frames = 0;
  std::map<std::string, std::uint64_t> decided_by;
  std::vector<std::string> examples;
};
// Empirical accuracy of the deciding rule (winner; "none" = the NULL default) against the references.
struct Acc {
  std::uint64_t frames = 0, agree = 0;
};

// The counts over every frame of the readable provenance records.
struct RuleTally {
  std::array<PerRule, R> per{};
  std::map<std::string, std::uint64_t> frames_by_scenario;
  std::uint64_t frames = 0, any = 0, multi = 0, none = 0, changed = 0, clips = 0;
  std::array<std::uint64_t, kSmoothingNames.size()> smoothing{};
  std::map<std::pair<std::size_t, std::size_t>, Pair> pairs;
  std::array<std::array<Acc, R + 1>, 2> acc{};  // [0] against, [1] truth
  std::size_t examples = 0;                     // per pair

  void add_clip(const AuditInputs& in, const std::string& clip, const ClipProvenance& p);

 private:
  void add_rules(const ProvFrame& f, const std::string& clip, std::size_t i, const std::string& scen);
};

void RuleTally::add_clip(const AuditInputs& in, const std::string& clip, const ClipProvenance& p) {
  ++clips;
  const ClipInfo* c = in.find(clip);
  const std::string scen = c ? c->scenario_type : "?";
  frames_by_scenario[scen] += p.frames.size();
  const HeadFile* ag = in.against ? in.against->find("camera", clip) : nullptr;
  if (ag && !ag->error.empty()) ag = nullptr;
  const ClipTruth* truth = (c && c->truth && c->truth->error.empty()) ? &*c->truth : nullptr;
  for (std::size_t i = 0; i < p.frames.size(); ++i) {
    const ProvFrame& f = p.frames[i];
    ++frames;
    const int nf = std::popcount(static_cast<unsigned>(f.fired));
    any += nf > 0 ? 1 : 0;
    multi += nf > 1 ? 1 : 0;
    none += f.winner == 0 ? 1 : 0;
    changed += f.label != f.raw ? 1 : 0;
    ++smoothing[f.smoothing];
    add_rules(f, clip, i, scen);
    if (ag && i < ag->codes.size() && ag->codes[i] != kInvalidCode) {
      Acc& a = acc[0][f.winner];
      ++a.frames;
      a.agree += ag->codes[i] == f.label ? 1 : 0;
    }
    if (truth && i < truth->frames.size() && truth->frames[i].present && truth->frames[i].camera != 0xFF &&
        in.compared(truth->frames[i])) {
      Acc& a = acc[1][f.winner];
      ++a.frames;
      a.agree += truth->frames[i].camera == f.label ? 1 : 0;
    }
  }
  for (std::size_t k = 0; k < R; ++k)
    for (const auto& [reason, n] : p.reasons[k]) per[k].reasons[reason] += n;
}

// Per rule of frame i: fired, overlapped, won or overridden, and the pairs that fired together.
void RuleTally::add_rules(const ProvFrame& f, const std::string& clip, std::size_t i,
                          const std::string& scen) {
  const int nf = std::popcount(static_cast<unsigned>(f.fired));
  for (std::size_t k = 0; k < R; ++k) {
    const bool fired = f.fired & (1u << k);
    PerRule& pr = per[k];
    if (fired) {
      ++pr.fired;
      ++pr.fired_by_scenario[scen];
      if (nf > 1) ++pr.overlaps;
      if (f.winner != k + 1) ++pr.overridden;
    }
    if (f.winner == k + 1) {
      ++pr.won;
      pr.polarity.insert(f.raw);
    }
    if (fired && nf > 1)
      for (std::size_t k2 = k + 1; k2 < R; ++k2)
        if (f.fired & (1u << k2)) {
          Pair& pp = pairs[{k, k2}];
          ++pp.frames;
          ++pp.decided_by[rules::rule_name(static_cast<rules::RuleId>(f.winner))];
          if (pp.examples.size() < examples) pp.examples.push_back(frame_id(clip, i));
        }
  }
}

// Accuracy of rule idx (0: the NULL default) against --against (which 0) or the truth (1); null when not
// asked.
Json acc_json(const AuditInputs& in, const RuleTally& t, std::size_t which, std::size_t idx) {
  if ((which == 0 && !in.against) || (which == 1 && !in.truth_requested)) return nullptr;
  const Acc& a = t.acc[which][idx];
  return {{"frames", a.frames}, {"agree", a.agree}, {"accuracy", rate(a.agree, a.frames)}};
}

Json rule_table(const AuditInputs& in, const RuleTally& t) {
  Json table = Json::array();
  for (std::size_t k = 0; k < R; ++k) {
    const PerRule& pr = t.per[k];
    Json pol = Json::array();
    for (std::uint8_t l : pr.polarity)
      pol.push_back(l < labels::kCameraLabelCount
                        ? labels::camera_label_name(static_cast<labels::CameraLabel>(l))
                        : "<unknown>");
    Json by_scen = Json::object();
    for (const auto& [s, n] : t.frames_by_scenario) {
      const auto it = pr.fired_by_scenario.find(s);
      if (it != pr.fired_by_scenario.end()) by_scen[s] = rate(it->second, n);
    }
    table.push_back({{"rule", rules::rule_name(rules::kAllRules[k])},
                     {"polarity", pol},
                     {"fired", pr.fired},
                     {"coverage", rate(pr.fired, t.frames)},
                     {"overlaps", rate(pr.overlaps, t.frames)},
                     {"overlap_frames", pr.overlaps},
                     {"won", pr.won},
                     {"overridden", pr.overridden},
                     {"abstain_reasons", pr.reasons},
                     {"coverage_by_scenario", by_scen},
                     {"accuracy_against", acc_json(in, t, 0, k + 1)},
                     {"accuracy_truth", acc_json(in, t, 1, k + 1)}});
  }
  return table;
}

// The pairs of rules that fired on the same frames, most frames first.
Json overlap_pairs(const RuleTally& t) {
  Json pj = Json::array();
  std::vector<std::pair<std::pair<std::size_t, std::size_t>, Pair>> sorted(t.pairs.begin(), t.pairs.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.second.frames > b.second.frames; });
  for (const auto& [key, pp] : sorted)
    pj.push_back(
        {{"rules",
          {rules::rule_name(rules::kAllRules[key.first]), rules::rule_name(rules::kAllRules[key.second])}},
         {"frames", pp.frames},
         {"decided_by", pp.decided_by},
         {"examples", pp.examples}});
  return pj;
}

// The manifest's config camera.priority, or null.
Json rule_priority(const LabelSet& L) {
  if (!L.manifest) return nullptr;
  const Json* m = &L.manifest->config.values;
  for (const char* k : {"camera", "priority"}) {
    if (!m->is_object() || !m->contains(k)) return nullptr;
    m = &(*m)[k];
  }
  return *m;
}

}  // namespace

Json section_rules(const AuditInputs& in) {
  const LabelSet& L = in.labels;
  if (L.flat) return {{"available", false}, {"reason", "flat label folder: no provenance"}};
  RuleTally t;
  t.examples = static_cast<std::size_t>(in.config.rules.examples_per_pair);
  for (const auto& [clip, p] : L.provenance)
    if (p.error.empty()) t.add_clip(in, clip, p);
  if (t.clips == 0) return {{"available", false}, {"reason", "no readable provenance/<clip>.jsonl"}};

  Json sm = Json::object();
  for (std::size_t k = 1; k < kSmoothingNames.size(); ++k) sm[kSmoothingNames[k]] = t.smoothing[k];
  return {{"available", true},
          {"clips", t.clips},
          {"frames", t.frames},
          {"priority", rule_priority(L)},
          {"note",
           "provenance records the label of the deciding rule only: every overlap is a conflict resolved by "
           "priority (decided_by); 'overridden' = fired but a higher-priority rule decided the frame"},
          {"table", rule_table(in, t)},
          {"dataset",
           {{"label_coverage", rate(t.any, t.frames)},
            {"label_overlap", rate(t.multi, t.frames)},
            {"default_frames", t.none},
            {"default_share", rate(t.none, t.frames)},
            {"default_accuracy_against", acc_json(in, t, 0, 0)},
            {"default_accuracy_truth", acc_json(in, t, 1, 0)},
            {"smoothing", sm},
            {"label_changed_by_smoothing", t.changed}}},
          {"overlap_pairs", overlap_pairs(t)}};
}

}  // namespace dmoe::audit
