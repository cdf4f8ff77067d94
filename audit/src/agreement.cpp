// audit.json "agreement": LABELS against a second label set (--against), and the shared
// confusion / worst-clip / candidate helpers of both agreement sections.

#include <algorithm>
#include <map>
#include <set>

#include "audit_sections.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/audit/label_stats.h"

namespace dmoe::audit {

Json confusion_json(const Confusion& m, const std::vector<std::string>& classes,
                    const std::string& ref_name) {
  Json j;
  j["frames"] = m.total();
  j["agree"] = m.agree();
  j["raw_agreement"] = opt_json(m.raw_agreement());
  j["kappa"] = opt_json(m.kappa());
  j["classes"] = classes;
  Json rows = Json::array();
  for (std::size_t r = 0; r < m.size(); ++r) {
    Json row = Json::array();
    for (std::size_t c = 0; c < m.size(); ++c) row.push_back(m.at(r, c));
    rows.push_back(row);
  }
  j["confusion"] = rows;  // rows: LABELS, columns: the reference
  Json pc = Json::object();
  for (std::size_t k = 0; k < m.size(); ++k) {
    const std::uint64_t ours = m.row_sum(k), ref = m.col_sum(k), ok = m.at(k, k);
    if (!ours && !ref) continue;
    pc[classes[k]] = {{"labels", ours},
                      {ref_name, ref},
                      {"agree", ok},
                      {"precision", rate(ok, ours)},
                      {"recall", rate(ok, ref)}};
  }
  j["per_class"] = pc;
  return j;
}

Json worst_clips_json(std::vector<ClipAgreement> rows, const AuditConfig& cfg) {
  std::stable_sort(rows.begin(), rows.end(), [](const ClipAgreement& a, const ClipAgreement& b) {
    const double ra = a.frames ? static_cast<double>(a.agree) / static_cast<double>(a.frames) : 1.0;
    const double rb = b.frames ? static_cast<double>(b.agree) / static_cast<double>(b.frames) : 1.0;
    if (ra != rb) return ra < rb;
    return (a.frames - a.agree) > (b.frames - b.agree);
  });
  Json out = Json::array();
  for (const ClipAgreement& r : rows) {
    if (out.size() >= static_cast<std::size_t>(cfg.agreement.worst_clips) || r.agree == r.frames) break;
    Json ex = Json::array();
    for (std::size_t i = 0;
         i < r.disagreements.size() && i < static_cast<std::size_t>(cfg.agreement.examples_per_clip); ++i)
      ex.push_back(r.disagreements[i]);
    out.push_back({{"clip", r.clip},
                   {"frames", r.frames},
                   {"agree", r.agree},
                   {"disagree", r.frames - r.agree},
                   {"agreement", rate(r.agree, r.frames)},
                   {"first_disagreements", ex}});
  }
  return out;
}

// Disagreement runs -> one candidate frame (the middle) per run.
void run_candidates(const std::string& kind, const std::string& clip, const std::vector<std::uint8_t>& bad,
                    std::vector<Candidate>& out, const std::string& what) {
  std::size_t i = 0;
  while (i < bad.size()) {
    if (!bad[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < bad.size() && bad[j]) ++j;
    out.push_back({kind, clip, i + (j - i) / 2,
                   what + " on frames " + std::to_string(i) + "-" + std::to_string(j - 1)});
    i = j;
  }
}

namespace {

using HeadFiles = std::map<std::string, HeadFile>;  // clip -> file

// A head's classes for the confusion matrix: the vocabulary (single-label) or
// the label sets seen on either side (multi-label); code -> row, and the names.
struct ClassIndex {
  std::map<std::uint16_t, std::size_t> row;
  std::vector<std::string> names;
};

ClassIndex head_classes(const HeadSpec& h, const HeadFiles& ours, const HeadFiles& theirs) {
  std::vector<std::uint16_t> codes;
  if (!h.multi_label) {
    for (std::size_t k = 0; k < h.classes.size(); ++k) codes.push_back(static_cast<std::uint16_t>(k));
  } else {
    std::set<std::uint16_t> seen;
    for (const auto* side : {&ours, &theirs})
      for (const auto& [clip, f] : *side)
        for (std::uint16_t c : f.codes)
          if (c != kInvalidCode) seen.insert(c);
    codes.assign(seen.begin(), seen.end());
  }
  ClassIndex ci;
  for (std::size_t k = 0; k < codes.size(); ++k) {
    ci.row[codes[k]] = k;
    ci.names.push_back(code_name(h, codes[k]));
  }
  return ci;
}

// One head's comparison of LABELS (a) with --against (f), clip by clip.
struct HeadComparison {
  explicit HeadComparison(std::size_t classes) : m(classes) {}
  Confusion m;
  std::vector<ClipAgreement> rows;
  std::size_t only_ours = 0, only_theirs = 0, compared = 0;
  Json mismatch = Json::array();
  std::uint64_t invalid = 0;

  // Frame by frame over the common length; `bad` marks the disagreements.
  ClipAgreement compare(const std::string& clip, const HeadFile& a, const HeadFile& f, ClassIndex& ci,
                        std::vector<std::uint8_t>& bad) {
    const std::size_t n = std::min(a.codes.size(), f.codes.size());
    ClipAgreement row{clip, 0, 0, {}};
    bad.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (a.codes[i] == kInvalidCode || f.codes[i] == kInvalidCode) {
        ++invalid;
        continue;
      }
      m.add(ci.row[a.codes[i]], ci.row[f.codes[i]]);
      ++row.frames;
      if (a.codes[i] == f.codes[i]) {
        ++row.agree;
      } else {
        bad[i] = 1;
        if (row.disagreements.size() < 64) row.disagreements.push_back(i);
      }
    }
    return row;
  }
};

Json head_against(const AuditInputs& in, const std::string& hn, std::vector<Candidate>& candidates,
                  AgreementResult& res) {
  const HeadFiles& ours = in.labels.files.at(hn);
  const HeadFiles& theirs = in.against->files.at(hn);
  ClassIndex ci = head_classes(*find_head(hn), ours, theirs);
  HeadComparison hc(ci.names.size());
  for (const auto& [clip, f] : ours)
    if (!theirs.count(clip)) ++hc.only_ours;
  std::vector<std::uint8_t> bad;
  for (const auto& [clip, f] : theirs) {
    const auto it = ours.find(clip);
    if (it == ours.end()) {
      ++hc.only_theirs;
      continue;
    }
    const HeadFile& a = it->second;
    if (!a.error.empty() || !f.error.empty()) continue;
    ++hc.compared;
    if (a.codes.size() != f.codes.size())
      push_capped(hc.mismatch, Json{{"clip", clip}, {"labels", a.codes.size()}, {"against", f.codes.size()}});
    hc.rows.push_back(hc.compare(clip, a, f, ci, bad));
    if (hn == "camera")
      run_candidates("disagree_against", clip, bad, candidates, "labels differ from --against");
  }
  Json hj = confusion_json(hc.m, ci.names, "against");
  hj["clips_compared"] = hc.compared;
  hj["clips_only_in_labels"] = hc.only_ours;
  hj["clips_only_in_against"] = hc.only_theirs;
  hj["invalid_frames"] = hc.invalid;
  hj["length_mismatch"] = hc.mismatch;
  std::size_t changed_clips = 0;
  for (const ClipAgreement& r : hc.rows) changed_clips += r.agree != r.frames ? 1 : 0;
  hj["clips_changed"] = changed_clips;
  hj["worst_clips"] = worst_clips_json(hc.rows, in.config);
  res.head_scores[hn] = {hc.m.raw_agreement(), hc.m.kappa()};
  return hj;
}

}  // namespace

AgreementResult section_against(const AuditInputs& in, std::vector<Candidate>& candidates) {
  AgreementResult res;
  Json heads = Json::object();
  for (const std::string& hn : in.labels.heads)
    if (in.against->has_head(hn)) heads[hn] = head_against(in, hn, candidates, res);
  res.json = {{"path", in.against->root.string()}, {"heads", heads}};
  return res;
}

Agreement section_agreement(const AuditInputs& in, std::vector<Candidate>& candidates) {
  Agreement a;
  if (in.against) {
    a.against = section_against(in, candidates);
    a.json["against"] = a.against.json;
  } else {
    a.json["against"] = nullptr;
  }
  if (in.truth_requested) {
    a.truth = section_truth(in, candidates);
    a.json["truth"] = a.truth.json;
  } else {
    a.json["truth"] = nullptr;
  }
  return a;
}

}  // namespace dmoe::audit
