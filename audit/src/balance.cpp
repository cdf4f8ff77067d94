// audit.json "balance" (class counts per head and split) and "breakdowns" (by scenario type,
// town and weather).

#include <algorithm>
#include <map>

#include "audit_sections.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/labels/camera_label.h"

namespace dmoe::audit {

namespace {

struct Tally {
  std::vector<std::uint64_t> counts;
  std::uint64_t frames = 0, clips = 0, invalid = 0, empty_sets = 0;
};

void tally_file(const HeadSpec& h, const HeadFile& f, Tally& t) {
  if (t.counts.empty()) t.counts.assign(h.classes.size(), 0);
  if (!f.error.empty()) return;
  ++t.clips;
  for (std::uint16_t code : f.codes) {
    if (code == kInvalidCode) {
      ++t.invalid;
      continue;
    }
    ++t.frames;
    if (!h.multi_label) {
      ++t.counts[code];
      continue;
    }
    if (code == 0) ++t.empty_sets;
    for (std::size_t k = 0; k < h.classes.size(); ++k)
      if (code & (1u << k)) ++t.counts[k];
  }
}

// The camera head's frames and class weights per training id (the upstream
// trainer's get_cam_id, drivemoe-implementation.md §2.1): NULL and CAM_BACK share id 2.
Json training_id_weights(const HeadSpec& h, const Tally& t) {
  std::vector<std::uint64_t> ids(5, 0);
  std::map<std::string, Json> members;
  for (std::size_t k = 0; k < h.classes.size(); ++k) {
    const int id = labels::camera_training_id(static_cast<labels::CameraLabel>(k));
    ids[static_cast<std::size_t>(id)] += t.counts[k];
    members[std::to_string(id)].push_back(h.classes[k]);
  }
  const auto iw = balanced_class_weights(ids);
  Json tw = Json::object();
  for (std::size_t id = 0; id < ids.size(); ++id)
    tw[std::to_string(id)] = {
        {"classes", members[std::to_string(id)]}, {"frames", ids[id]}, {"weight", opt_json(iw[id])}};
  return tw;
}

// A dominant majority class (single-label), a low entropy, empty classes (cfg.balance's thresholds).
Json balance_warnings(const HeadSpec& h, const Tally& t, std::size_t major, std::uint64_t mx, double entropy,
                      std::size_t empty_classes, const AuditConfig& cfg) {
  Json warn = Json::array();
  if (!t.frames) return warn;
  const double ms = static_cast<double>(mx) / static_cast<double>(t.frames);
  if (!h.multi_label && ms > cfg.balance.warn_majority_share)
    warn.push_back("majority class " + h.classes[major] + " holds " + std::to_string(r6(ms)) +
                   " of the frames (> " + std::to_string(cfg.balance.warn_majority_share) + ")");
  if (entropy < cfg.balance.warn_min_entropy)
    warn.push_back("normalized entropy " + std::to_string(r6(entropy)) + " < " +
                   std::to_string(cfg.balance.warn_min_entropy));
  if (empty_classes) warn.push_back(std::to_string(empty_classes) + " class(es) without frames");
  return warn;
}

Json balance_json(const HeadSpec& h, const Tally& t, const AuditConfig& cfg) {
  Json j;
  j["clips"] = t.clips;
  j["frames"] = t.frames;
  j["invalid_frames"] = t.invalid;
  if (h.multi_label) j["frames_without_class"] = t.empty_sets;
  Json counts = Json::object(), share = Json::object(), weights = Json::object();
  const auto w = balanced_class_weights(t.counts);
  std::size_t major = 0;
  std::uint64_t mx = 0, mn = ~std::uint64_t{0};
  Json empty = Json::array();
  for (std::size_t k = 0; k < h.classes.size(); ++k) {
    counts[h.classes[k]] = t.counts[k];
    share[h.classes[k]] = rate(t.counts[k], t.frames);
    weights[h.classes[k]] = opt_json(w[k]);
    if (t.counts[k] > mx) mx = t.counts[k], major = k;
    mn = std::min(mn, t.counts[k]);
    if (t.counts[k] == 0) empty.push_back(h.classes[k]);
  }
  j["counts"] = counts;
  j["share"] = share;
  const double entropy = normalized_entropy(t.counts);
  j["normalized_entropy"] = r6(entropy);
  j["majority_class"] = t.frames ? Json(h.classes[major]) : Json(nullptr);
  // Single-label: the accuracy of always predicting the majority class.
  // Multi-label: the share of frames that carry the most frequent class.
  j["majority_baseline"] = rate(mx, t.frames);
  j["max_min_ratio"] =
      (mn > 0 && t.frames) ? Json(r6(static_cast<double>(mx) / static_cast<double>(mn))) : Json(nullptr);
  j["empty_classes"] = empty;
  j["class_weights"] = weights;
  if (h.name == "camera") j["training_id_weights"] = training_id_weights(h, t);
  j["warnings"] = balance_warnings(h, t, major, mx, entropy, empty.size(), cfg);
  return j;
}

std::vector<std::string> split_names(const AuditInputs& in) {
  std::vector<std::string> names = {"all"};
  if (!in.splits) return names;
  for (const auto& s : in.splits->splits()) names.push_back(s.name);
  bool unlisted = false;
  for (const ClipInfo& c : in.clips)
    if (c.split == "unlisted") unlisted = true;
  if (unlisted) names.push_back("unlisted");
  return names;
}

}  // namespace

Json section_balance(const AuditInputs& in) {
  const LabelSet& L = in.labels;
  const std::vector<std::string> splits = split_names(in);
  Json heads = Json::object();
  for (const std::string& hn : L.heads) {
    const HeadSpec& h = *find_head(hn);
    std::map<std::string, Tally> by;
    for (const std::string& s : splits) by[s].counts.assign(h.classes.size(), 0);
    for (const auto& [clip, f] : L.files.at(hn)) {
      tally_file(h, f, by["all"]);
      if (in.splits) {
        const ClipInfo* c = in.find(clip);
        tally_file(h, f, by[c ? c->split : std::string("unlisted")]);
      }
    }
    Json hj;
    hj["classes"] = h.classes;
    hj["multi_label"] = h.multi_label;
    hj["per_frame"] = h.per_frame;
    Json bs = Json::object();
    for (const std::string& s : splits) bs[s] = balance_json(h, by[s], in.config);
    hj["by_split"] = bs;
    heads[hn] = hj;
  }
  return {{"splits", splits}, {"heads", heads}};
}

Json section_breakdowns(const AuditInputs& in) {
  const LabelSet& L = in.labels;
  Json out = Json::object();
  for (const std::string& hn : L.heads) {
    const HeadSpec& h = *find_head(hn);
    if (!h.per_frame) continue;
    Json hj;
    hj["classes"] = h.classes;
    for (const char* dim : {"scenario_type", "town", "weather"}) {
      std::map<std::string, Tally> by;
      for (const auto& [clip, f] : L.files.at(hn)) {
        const ClipInfo* c = in.find(clip);
        const std::string key = !c                                    ? "?"
                                : std::string(dim) == "scenario_type" ? c->scenario_type
                                : std::string(dim) == "town"          ? c->town
                                                                      : c->weather;
        tally_file(h, f, by[key]);
      }
      Json rows = Json::object();
      for (const auto& [key, t] : by) {
        Json counts = Json::object();
        std::uint64_t mx = 0;
        std::size_t major = 0, nonzero = 0;
        for (std::size_t k = 0; k < h.classes.size(); ++k) {
          counts[h.classes[k]] = t.counts[k];
          if (t.counts[k] > mx) mx = t.counts[k], major = k;
          nonzero += t.counts[k] ? 1 : 0;
        }
        Json row = {{"clips", t.clips}, {"frames", t.frames}, {"counts", counts}};
        row["majority_class"] = t.frames ? Json(h.classes[major]) : Json(nullptr);
        row["majority_share"] = rate(mx, t.frames);
        // One class on every frame of the group (e.g. 100% NORMAL in an EmergencyBrake scenario).
        if (std::string(dim) == "scenario_type") row["degenerate"] = t.frames > 0 && nonzero == 1;
        rows[key] = row;
      }
      hj[dim] = rows;
    }
    out[hn] = hj;
  }
  return out;
}

}  // namespace dmoe::audit
