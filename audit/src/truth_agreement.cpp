// audit.json "agreement.truth": the camera labels against synth_truth.json (--truth).

#include <algorithm>
#include <map>

#include "audit_sections.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/audit/label_stats.h"

namespace dmoe::audit {

namespace {

// The camera labels against the sidecars: all frames with a truth, and those compared (in.compared).
struct TruthTally {
  explicit TruthTally(std::size_t classes) : all(classes), cmp(classes) {}
  Confusion all, cmp;
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> by_maneuver;  // frames, agree
  std::vector<ClipAgreement> rows;
  std::size_t clips = 0;
  std::uint64_t invalid = 0;

  // Clip c's labels `f` against its truth; its disagreement runs become candidates.
  void add_clip(const AuditInputs& in, const ClipInfo& c, const HeadFile& f,
                std::vector<Candidate>& candidates) {
    ++clips;
    const std::size_t n = std::min(f.codes.size(), c.truth->frames.size());
    ClipAgreement row{c.name, 0, 0, {}};
    std::vector<std::uint8_t> bad(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const TruthFrame& t = c.truth->frames[i];
      if (!t.present) continue;
      if (t.camera == 0xFF || f.codes[i] == kInvalidCode) {
        ++invalid;
        continue;
      }
      const bool ok = f.codes[i] == t.camera;
      all.add(f.codes[i], t.camera);
      auto& bm = by_maneuver[t.maneuver];
      ++bm.first;
      bm.second += ok ? 1 : 0;
      if (!in.compared(t)) continue;
      cmp.add(f.codes[i], t.camera);
      ++row.frames;
      if (ok) {
        ++row.agree;
      } else {
        bad[i] = 1;
        if (row.disagreements.size() < 64) row.disagreements.push_back(i);
      }
    }
    run_candidates("disagree_truth", c.name, bad, candidates, "labels differ from the synthetic truth");
    rows.push_back(std::move(row));
  }
};

}  // namespace

AgreementResult section_truth(const AuditInputs& in, std::vector<Candidate>& candidates) {
  AgreementResult res;
  const HeadSpec& h = *find_head("camera");
  if (!in.labels.has_head("camera")) {
    res.json = {{"available", false}, {"reason", "LABELS has no camera_labels/"}};
    return res;
  }
  TruthTally tt(h.classes.size());
  for (const ClipInfo& c : in.clips) {
    if (!c.truth || !c.truth->error.empty()) continue;
    const HeadFile* f = in.labels.find("camera", c.name);
    if (f && f->error.empty()) tt.add_clip(in, c, *f, candidates);
  }
  Json bm = Json::object();
  for (const auto& [m, v] : tt.by_maneuver)
    bm[m.empty() ? "?" : m] = {{"frames", v.first},
                               {"agree", v.second},
                               {"agreement", rate(v.second, v.first)},
                               {"compared", in.comparable(m)}};
  Json compared = confusion_json(tt.cmp, h.classes, "truth");
  compared["maneuvers"] = in.config.truth.compare_maneuvers;
  compared["side_views_only"] = in.config.truth.side_views_only;
  compared["worst_clips"] = worst_clips_json(tt.rows, in.config);
  Json allj = confusion_json(tt.all, h.classes, "truth");
  res.head_scores["camera"] = {tt.cmp.raw_agreement(), tt.cmp.kappa()};
  res.json = {{"available", true},
              {"clips", tt.clips},
              {"invalid_frames", tt.invalid},
              {"front_view_label", in.config.truth.front_view_label},
              {"heads", {{"camera", {{"compared", compared}, {"all_frames", allj}, {"by_maneuver", bm}}}}}};
  return res;
}

}  // namespace dmoe::audit
