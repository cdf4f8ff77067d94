// The audit pipeline: read the inputs, compute every section of audit.json,
// pick and draw the sample frames, write REPORT_DIR.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>

#include "audit_data.h"
#include "dmoe/audit/audit.h"
#include "dmoe/audit/audit_config.h"
#include "dmoe/audit/gltf_export.h"
#include "dmoe/audit/html_report.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/audit/label_stats.h"
#include "dmoe/audit/pictures.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/sha256.h"
#include "dmoe/core/stable_hash.h"
#include "dmoe/core/version.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/clip_name.h"
#include "dmoe/dataset/hd_map.h"
#include "dmoe/dataset/scenario_types.h"
#include "dmoe/dataset/split_file.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/labels/truth.h"
#include "dmoe/rules/rule_types.h"

namespace dmoe::audit {
namespace {

namespace fs = std::filesystem;

double r6(double x) { return std::round(x * 1e6) / 1e6; }
Json rate(std::uint64_t a, std::uint64_t b) {
  return b ? Json(r6(static_cast<double>(a) / static_cast<double>(b))) : Json(nullptr);
}
Json opt_json(const std::optional<double>& v) { return v ? Json(r6(*v)) : Json(nullptr); }

// Lists in audit.json are capped (their full count is given beside them).
constexpr std::size_t kMaxListed = 200;

std::string frame_id(const std::string& clip, std::size_t pos) { return clip + ":" + std::to_string(pos); }

// The front camera: always an input, never a camera label.
bool front_view(std::string_view camera) { return camera == dataset::camera_sensor(dataset::Camera::kFront); }

// ---------------------------------------------------------------- inputs

void load_data(const fs::path& root, int workers, AuditInputs& in) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw_no_input(root.string(), "data root not found (--data)");
  std::vector<fs::path> paths = dataset::discover_clips(root);
  std::set<std::string> seen;
  std::vector<fs::path> unique;
  for (const fs::path& p : paths) {
    const std::string n = p.filename().string();
    if (seen.insert(n).second)
      unique.push_back(p);
    else
      in.data_notes.push_back("duplicate clip folder name (first kept): " + p.string());
  }
  std::vector<ClipInfo> clips(unique.size());
  parallel_for(unique.size(), resolve_workers(workers, unique.size()), [&](std::size_t i) {
    ClipInfo& c = clips[i];
    c.name = unique[i].filename().string();
    c.path = unique[i];
    c.in_data = true;
    try {
      const dataset::Clip clip = dataset::open_clip(unique[i]);
      c.frames = clip.frame_count();
      c.frame_numbers = clip.frames;
      c.missing_frames = clip.missing_frame_count;
      for (std::size_t k = 0; k < dataset::kCameraCount; ++k)
        c.missing_images[k] = clip.missing_images[k].size();
    } catch (const Error& e) {
      c.open_error = e.what();
    }
  });
  for (ClipInfo& c : clips) in.add_clip(std::move(c));
}

void read_truth(ClipInfo& c, const std::string& front_view_label) {
  const fs::path p = c.path / labels::kTruthFile;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return;
  ClipTruth t;
  try {
    const std::string text = read_file(p, std::uint64_t{1} << 28);
    t.sha = sha256_hex(text);
    const labels::SynthTruth truth = labels::parse_truth(text, p.string());
    t.frames.resize(c.frames);
    for (const labels::TruthFrame& e : truth.labels) {
      // The sidecar's frame numbers are the anno frame numbers (synth/README.md).
      const auto it = std::lower_bound(c.frame_numbers.begin(), c.frame_numbers.end(), e.frame);
      if (it == c.frame_numbers.end() || *it != e.frame) {
        ++t.frames_outside;
        continue;
      }
      TruthFrame& tf = t.frames[static_cast<std::size_t>(it - c.frame_numbers.begin())];
      tf.present = true;
      tf.maneuver = e.maneuver;
      tf.camera_name = e.critical_camera;
      const auto l = labels::camera_label_from_name(front_view(e.critical_camera) ? front_view_label
                                                                                  : e.critical_camera);
      tf.camera = l ? static_cast<std::uint8_t>(*l) : std::uint8_t{0xFF};
    }
  } catch (const Error& e) {
    t.frames.clear();
    t.error = e.what();
  }
  c.truth = std::move(t);
}

void describe_clip(ClipInfo& c) {
  const auto name = dataset::try_parse_clip_name(c.name, dataset::ParseMode::kTolerant);
  if (!name) return;
  const auto canon = dataset::canonical_scenario_type(name->scenario);
  c.scenario_type = canon ? std::string(*canon) : name->scenario;
  c.town = name->town;
  c.weather = name->weather_id ? "Weather" + std::to_string(*name->weather_id) : "?";
}

// ---------------------------------------------------------------- sections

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

struct Integrity {
  Json json;
  std::size_t errors = 0;
};

template <class T>
void push_capped(Json& arr, T&& v) {
  if (arr.size() < kMaxListed) arr.push_back(std::forward<T>(v));
}

Integrity section_integrity(const AuditInputs& in) {
  const LabelSet& L = in.labels;
  Integrity r;
  Json& j = r.json;
  std::size_t scanned = 0, labelled = 0, frames = 0;
  Json unlabelled = Json::array(), orphan = Json::array(), open_errors = Json::array();
  std::size_t n_unlabelled = 0, n_orphan = 0, n_open = 0;

  std::map<std::string, std::string> skipped;  // clip -> reason (manifest)
  Json skipped_list = Json::array();
  std::map<std::string, std::size_t> by_reason;
  if (L.manifest)
    for (const labels::SkippedClip& s : L.manifest->skipped) {
      const std::string &clip = s.clip, &reason = s.reason;
      skipped[clip] = reason;
      // The reason's kind: the text before the first ':' (e.g. "frame gaps: 3 missing").
      ++by_reason[reason.substr(0, reason.find(':'))];
      push_capped(skipped_list, Json{{"clip", clip}, {"reason", reason}});
    }

  for (const ClipInfo& c : in.clips) {
    const bool has_labels = in.labelled(c.name);
    if (c.in_data) {
      ++scanned;
      if (!c.open_error.empty()) {
        ++n_open;
        push_capped(open_errors, Json{{"clip", c.name}, {"error", c.open_error}});
      }
      if (has_labels) {
        ++labelled;
        frames += c.frames;
      } else if (!skipped.count(c.name)) {
        ++n_unlabelled;
        push_capped(unlabelled, c.name);
      }
    } else if (has_labels) {
      ++n_orphan;
      push_capped(orphan, c.name);
    }
  }

  Json mismatch = Json::array(), unreadable = Json::array(), invalid = Json::array(), missing = Json::array();
  std::size_t n_mismatch = 0, n_unreadable = 0, n_invalid = 0, n_missing = 0;
  for (const std::string& h : L.heads) {
    for (const auto& [clip, f] : L.files.at(h)) {
      const ClipInfo* c = in.find(clip);
      if (!f.error.empty()) {
        ++n_unreadable;
        push_capped(unreadable, Json{{"head", h}, {"clip", clip}, {"error", f.error}});
        continue;
      }
      if (!f.invalid.empty()) {
        ++n_invalid;
        push_capped(invalid, Json{{"head", h}, {"clip", clip}, {"values", f.invalid}});
      }
      if (c && c->in_data && c->open_error.empty() && f.codes.size() != c->frames) {
        ++n_mismatch;
        push_capped(
            mismatch,
            Json{{"head", h}, {"clip", clip}, {"label_frames", f.codes.size()}, {"anno_frames", c->frames}});
      }
    }
    // A labelled clip without this head's file.
    for (const ClipInfo& c : in.clips)
      if (in.labelled(c.name) && !L.find(h, c.name)) {
        ++n_missing;
        push_capped(missing, Json{{"head", h}, {"clip", c.name}});
      }
  }

  // Provenance: present, readable, one line per frame, same label as the camera file.
  Json prov;
  if (!L.flat) {
    std::size_t p_missing = 0, p_unreadable = 0, p_mismatch = 0, label_diff = 0;
    Json pl_missing = Json::array(), pl_unreadable = Json::array(), pl_mismatch = Json::array();
    for (const ClipInfo& c : in.clips) {
      if (!in.labelled(c.name)) continue;
      const auto it = L.provenance.find(c.name);
      if (it == L.provenance.end()) {
        ++p_missing;
        push_capped(pl_missing, c.name);
        continue;
      }
      const ClipProvenance& p = it->second;
      if (!p.error.empty()) {
        ++p_unreadable;
        push_capped(pl_unreadable, Json{{"clip", c.name}, {"error", p.error}});
        continue;
      }
      const HeadFile* cam = L.find("camera", c.name);
      if (cam && cam->error.empty()) {
        if (cam->codes.size() != p.frames.size()) {
          ++p_mismatch;
          push_capped(pl_mismatch, Json{{"clip", c.name},
                                        {"provenance_frames", p.frames.size()},
                                        {"label_frames", cam->codes.size()}});
        } else {
          for (std::size_t i = 0; i < p.frames.size(); ++i)
            label_diff += p.frames[i].label != cam->codes[i] ? 1 : 0;
        }
      }
    }
    prov = {{"clips", L.provenance.size()},   {"missing_count", p_missing},
            {"missing", pl_missing},          {"unreadable_count", p_unreadable},
            {"unreadable", pl_unreadable},    {"length_mismatch_count", p_mismatch},
            {"length_mismatch", pl_mismatch}, {"frames_label_differs_from_camera_file", label_diff}};
    // Without provenance at all (annotate --no-provenance writes header lines only) the rules table is empty;
    // that is not an integrity error. A provenance that disagrees with its label file is.
    r.errors += p_unreadable + p_mismatch + (label_diff ? 1 : 0);
  } else {
    prov = nullptr;
  }

  // Data-side notes (not errors): frame gaps, images missing per camera.
  Json gaps = Json::array(), images = Json::array();
  for (const ClipInfo& c : in.clips) {
    if (!c.in_data) continue;
    if (c.missing_frames) push_capped(gaps, Json{{"clip", c.name}, {"missing_frames", c.missing_frames}});
    Json cams = Json::object();
    for (std::size_t k = 0; k < dataset::kCameraCount; ++k)
      if (c.missing_images[k]) cams[dataset::camera_folder(dataset::kAllCameras[k])] = c.missing_images[k];
    if (!cams.empty()) push_capped(images, Json{{"clip", c.name}, {"missing_images", cams}});
  }

  Json truth = nullptr;
  if (in.truth_requested) {
    std::size_t files = 0, bad = 0, outside = 0, no_truth = 0;
    Json bad_list = Json::array();
    for (const ClipInfo& c : in.clips) {
      if (!c.in_data) continue;
      if (!c.truth) {
        ++no_truth;
        continue;
      }
      ++files;
      outside += c.truth->frames_outside;
      if (!c.truth->error.empty()) {
        ++bad;
        push_capped(bad_list, Json{{"clip", c.name}, {"error", c.truth->error}});
      }
    }
    truth = {{"files", files},
             {"clips_without_truth", no_truth},
             {"unreadable_count", bad},
             {"unreadable", bad_list},
             {"frames_outside_clip", outside}};
    r.errors += bad;
  }

  r.errors += n_unlabelled + n_unreadable + n_invalid + n_mismatch + n_missing + n_open;
  j["clips_scanned"] = scanned;
  j["clips_labelled"] = labelled;
  j["frames_labelled"] = frames;
  j["clips_skipped_count"] = skipped.size();
  j["clips_skipped"] = skipped_list;
  j["skipped_by_reason"] = by_reason;
  j["clips_unlabelled_count"] = n_unlabelled;
  j["clips_unlabelled"] = unlabelled;
  j["clips_unreadable_count"] = n_open;
  j["clips_unreadable"] = open_errors;
  j["labels_without_clip_count"] = n_orphan;
  j["labels_without_clip"] = orphan;
  j["length_mismatch_count"] = n_mismatch;
  j["length_mismatch"] = mismatch;
  j["unreadable_label_files_count"] = n_unreadable;
  j["unreadable_label_files"] = unreadable;
  j["invalid_values_count"] = n_invalid;
  j["invalid_values"] = invalid;
  j["missing_head_files_count"] = n_missing;
  j["missing_head_files"] = missing;
  j["provenance"] = prov;
  j["truth"] = truth;
  j["data_notes"] = {{"frame_gaps", gaps}, {"missing_images", images}, {"other", in.data_notes}};
  j["errors"] = r.errors;
  return r;
}

// --- balance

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
  if (h.name == "camera") {
    // The upstream trainer's ids (get_cam_id, drivemoe-implementation.md §2.1): NULL and CAM_BACK share id 2.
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
    j["training_id_weights"] = tw;
  }
  Json warn = Json::array();
  if (t.frames) {
    const double ms = static_cast<double>(mx) / static_cast<double>(t.frames);
    if (!h.multi_label && ms > cfg.balance.warn_majority_share)
      warn.push_back("majority class " + h.classes[major] + " holds " + std::to_string(r6(ms)) +
                     " of the frames (> " + std::to_string(cfg.balance.warn_majority_share) + ")");
    if (entropy < cfg.balance.warn_min_entropy)
      warn.push_back("normalized entropy " + std::to_string(r6(entropy)) + " < " +
                     std::to_string(cfg.balance.warn_min_entropy));
    if (!empty.empty()) warn.push_back(std::to_string(empty.size()) + " class(es) without frames");
  }
  j["warnings"] = warn;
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

// --- breakdowns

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

// --- rules

Json section_rules(const AuditInputs& in) {
  const LabelSet& L = in.labels;
  if (L.flat) return {{"available", false}, {"reason", "flat label folder: no provenance"}};
  constexpr std::size_t R = rules::kAllRules.size();
  struct PerRule {
    std::uint64_t fired = 0, overlaps = 0, won = 0, overridden = 0;
    std::set<std::uint8_t> polarity;
    std::map<std::string, std::uint64_t> reasons;
    std::map<std::string, std::uint64_t> fired_by_scenario;
  };
  std::array<PerRule, R> per{};
  std::map<std::string, std::uint64_t> frames_by_scenario;
  std::uint64_t frames = 0, any = 0, multi = 0, none = 0, changed = 0, clips = 0;
  std::array<std::uint64_t, kSmoothingNames.size()> smoothing{};
  struct Pair {
    std::uint64_t frames = 0;
    std::map<std::string, std::uint64_t> decided_by;
    std::vector<std::string> examples;
  };
  std::map<std::pair<std::size_t, std::size_t>, Pair> pairs;
  // Empirical accuracy of the deciding rule (winner; "none" = the NULL default) against the references.
  struct Acc {
    std::uint64_t frames = 0, agree = 0;
  };
  std::array<std::array<Acc, R + 1>, 2> acc{};  // [0] against, [1] truth

  const std::size_t examples = static_cast<std::size_t>(in.config.rules.examples_per_pair);
  for (const auto& [clip, p] : L.provenance) {
    if (!p.error.empty()) continue;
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
  if (clips == 0) return {{"available", false}, {"reason", "no readable provenance/<clip>.jsonl"}};

  auto acc_json = [&](std::size_t which, std::size_t idx) -> Json {
    if ((which == 0 && !in.against) || (which == 1 && !in.truth_requested)) return nullptr;
    const Acc& a = acc[which][idx];
    return {{"frames", a.frames}, {"agree", a.agree}, {"accuracy", rate(a.agree, a.frames)}};
  };
  Json table = Json::array();
  for (std::size_t k = 0; k < R; ++k) {
    const PerRule& pr = per[k];
    Json pol = Json::array();
    for (std::uint8_t l : pr.polarity)
      pol.push_back(l < labels::kCameraLabelCount
                        ? labels::camera_label_name(static_cast<labels::CameraLabel>(l))
                        : "<unknown>");
    Json by_scen = Json::object();
    for (const auto& [s, n] : frames_by_scenario) {
      const auto it = pr.fired_by_scenario.find(s);
      if (it != pr.fired_by_scenario.end()) by_scen[s] = rate(it->second, n);
    }
    table.push_back({{"rule", rules::rule_name(rules::kAllRules[k])},
                     {"polarity", pol},
                     {"fired", pr.fired},
                     {"coverage", rate(pr.fired, frames)},
                     {"overlaps", rate(pr.overlaps, frames)},
                     {"overlap_frames", pr.overlaps},
                     {"won", pr.won},
                     {"overridden", pr.overridden},
                     {"abstain_reasons", pr.reasons},
                     {"coverage_by_scenario", by_scen},
                     {"accuracy_against", acc_json(0, k + 1)},
                     {"accuracy_truth", acc_json(1, k + 1)}});
  }
  Json pj = Json::array();
  std::vector<std::pair<std::pair<std::size_t, std::size_t>, Pair>> sorted(pairs.begin(), pairs.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.second.frames > b.second.frames; });
  for (const auto& [key, pp] : sorted)
    pj.push_back(
        {{"rules",
          {rules::rule_name(rules::kAllRules[key.first]), rules::rule_name(rules::kAllRules[key.second])}},
         {"frames", pp.frames},
         {"decided_by", pp.decided_by},
         {"examples", pp.examples}});
  Json sm = Json::object();
  for (std::size_t k = 1; k < kSmoothingNames.size(); ++k) sm[kSmoothingNames[k]] = smoothing[k];
  Json priority = nullptr;
  if (L.manifest) {
    const Json* m = &L.manifest->config.values;
    for (const char* k : {"camera", "priority"}) {
      if (!m->is_object() || !m->contains(k)) {
        m = nullptr;
        break;
      }
      m = &(*m)[k];
    }
    if (m) priority = *m;
  }
  return {{"available", true},
          {"clips", clips},
          {"frames", frames},
          {"priority", priority},
          {"note",
           "provenance records the label of the deciding rule only: every overlap is a conflict resolved by "
           "priority (decided_by); 'overridden' = fired but a higher-priority rule decided the frame"},
          {"table", table},
          {"dataset",
           {{"label_coverage", rate(any, frames)},
            {"label_overlap", rate(multi, frames)},
            {"default_frames", none},
            {"default_share", rate(none, frames)},
            {"default_accuracy_against", acc_json(0, 0)},
            {"default_accuracy_truth", acc_json(1, 0)},
            {"smoothing", sm},
            {"label_changed_by_smoothing", changed}}},
          {"overlap_pairs", pj}};
}

// --- temporal

Json section_temporal(const AuditInputs& in, std::vector<Candidate>& candidates) {
  const LabelSet& L = in.labels;
  const std::size_t short_frames = static_cast<std::size_t>(in.config.temporal.short_segment_frames);
  Json heads = Json::object();
  for (const std::string& hn : in.config.temporal.heads) {
    if (!L.has_head(hn)) continue;
    const HeadSpec& h = *find_head(hn);
    TemporalStats sum;
    std::size_t clips = 0, with_isolated = 0, with_flips = 0;
    std::array<std::uint64_t, kSegmentBuckets> hist{};
    struct Row {
      std::string clip;
      TemporalStats t;
      std::vector<Segment> iso;
    };
    std::vector<Row> rows;
    for (const auto& [clip, f] : L.files.at(hn)) {
      if (!f.error.empty()) continue;
      ++clips;
      Row row{clip, {}, {}};
      row.t = temporal_stats(f.codes, short_frames, &row.iso);
      for (const Segment& s : segments(f.codes)) ++hist[segment_bucket(s.length)];
      sum.frames += row.t.frames;
      sum.transitions += row.t.transitions;
      sum.flips += row.t.flips;
      sum.segments += row.t.segments;
      sum.isolated_segments += row.t.isolated_segments;
      sum.isolated_frames += row.t.isolated_frames;
      sum.border_short_segments += row.t.border_short_segments;
      with_isolated += row.t.isolated_segments ? 1 : 0;
      with_flips += row.t.flips ? 1 : 0;
      if (hn == "camera")
        for (const Segment& s : row.iso)
          candidates.push_back(
              {"isolated_segment", clip, s.first,
               "isolated " + std::to_string(s.length) + "-frame " + code_name(h, s.code) + " segment"});
      rows.push_back(std::move(row));
    }
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
      if (a.t.isolated_segments != b.t.isolated_segments)
        return a.t.isolated_segments > b.t.isolated_segments;
      return a.t.flips > b.t.flips;
    });
    Json worst = Json::array();
    for (const Row& r : rows) {
      if (worst.size() >= static_cast<std::size_t>(in.config.agreement.worst_clips)) break;
      if (r.t.flips == 0) break;
      Json iso = Json::array();
      for (const Segment& s : r.iso)
        iso.push_back({{"first", s.first}, {"length", s.length}, {"label", code_name(h, s.code)}});
      worst.push_back({{"clip", r.clip},
                       {"frames", r.t.frames},
                       {"flips", r.t.flips},
                       {"flip_rate", rate(r.t.flips, r.t.transitions)},
                       {"segments", r.t.segments},
                       {"isolated_segments", iso}});
    }
    Json hj;
    Json hist_j = Json::object();
    for (std::size_t b = 0; b < kSegmentBuckets; ++b) hist_j[segment_bucket_name(b)] = hist[b];
    hj["clips"] = clips;
    hj["frames"] = sum.frames;
    hj["transitions"] = sum.transitions;
    hj["flips"] = sum.flips;
    hj["flip_rate"] = rate(sum.flips, sum.transitions);
    hj["flips_per_clip"] = rate(sum.flips, clips);
    hj["clips_with_flips"] = with_flips;
    hj["segments"] = sum.segments;
    hj["mean_segment_length"] = rate(sum.frames, sum.segments);
    hj["segment_length_histogram"] = hist_j;
    hj["isolated_segments"] = sum.isolated_segments;
    hj["isolated_frames"] = sum.isolated_frames;
    hj["isolated_frame_share"] = rate(sum.isolated_frames, sum.frames);
    hj["clips_with_isolated_segments"] = with_isolated;
    hj["border_short_segments"] = sum.border_short_segments;
    hj["worst_clips"] = worst;
    heads[hn] = hj;
  }
  return {{"short_segment_frames", short_frames}, {"heads", heads}};
}

// --- agreement

struct ClipAgreement {
  std::string clip;
  std::uint64_t frames = 0, agree = 0;
  std::vector<std::size_t> disagreements;  // positions (capped)
};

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

struct AgreementResult {
  Json json;
  std::map<std::string, std::pair<std::optional<double>, std::optional<double>>> head_scores;  // raw, kappa
};

AgreementResult section_against(const AuditInputs& in, std::vector<Candidate>& candidates) {
  AgreementResult res;
  const LabelSet& A = *in.against;
  const LabelSet& L = in.labels;
  Json heads = Json::object();
  for (const std::string& hn : L.heads) {
    if (!A.has_head(hn)) continue;
    const HeadSpec& h = *find_head(hn);
    const auto& ours = L.files.at(hn);
    const auto& theirs = A.files.at(hn);
    // Classes: the vocabulary (single-label) or the label sets seen on either side (multi-label).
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
    std::map<std::uint16_t, std::size_t> index;
    std::vector<std::string> names;
    for (std::size_t k = 0; k < codes.size(); ++k) {
      index[codes[k]] = k;
      names.push_back(code_name(h, codes[k]));
    }
    Confusion m(codes.size());
    std::vector<ClipAgreement> rows;
    std::size_t only_ours = 0, only_theirs = 0, compared = 0;
    Json mismatch = Json::array();
    std::uint64_t invalid = 0;
    for (const auto& [clip, f] : ours)
      if (!theirs.count(clip)) ++only_ours;
    for (const auto& [clip, f] : theirs) {
      const auto it = ours.find(clip);
      if (it == ours.end()) {
        ++only_theirs;
        continue;
      }
      const HeadFile& a = it->second;
      if (!a.error.empty() || !f.error.empty()) continue;
      ++compared;
      if (a.codes.size() != f.codes.size())
        push_capped(mismatch, Json{{"clip", clip}, {"labels", a.codes.size()}, {"against", f.codes.size()}});
      const std::size_t n = std::min(a.codes.size(), f.codes.size());
      ClipAgreement row{clip, 0, 0, {}};
      std::vector<std::uint8_t> bad(n, 0);
      for (std::size_t i = 0; i < n; ++i) {
        if (a.codes[i] == kInvalidCode || f.codes[i] == kInvalidCode) {
          ++invalid;
          continue;
        }
        m.add(index[a.codes[i]], index[f.codes[i]]);
        ++row.frames;
        if (a.codes[i] == f.codes[i]) {
          ++row.agree;
        } else {
          bad[i] = 1;
          if (row.disagreements.size() < 64) row.disagreements.push_back(i);
        }
      }
      if (hn == "camera")
        run_candidates("disagree_against", clip, bad, candidates, "labels differ from --against");
      rows.push_back(std::move(row));
    }
    Json hj = confusion_json(m, names, "against");
    hj["clips_compared"] = compared;
    hj["clips_only_in_labels"] = only_ours;
    hj["clips_only_in_against"] = only_theirs;
    hj["invalid_frames"] = invalid;
    hj["length_mismatch"] = mismatch;
    std::size_t changed_clips = 0;
    for (const ClipAgreement& r : rows) changed_clips += r.agree != r.frames ? 1 : 0;
    hj["clips_changed"] = changed_clips;
    hj["worst_clips"] = worst_clips_json(rows, in.config);
    res.head_scores[hn] = {m.raw_agreement(), m.kappa()};
    heads[hn] = hj;
  }
  res.json = {{"path", A.root.string()}, {"heads", heads}};
  return res;
}

AgreementResult section_truth(const AuditInputs& in, std::vector<Candidate>& candidates) {
  AgreementResult res;
  const HeadSpec& h = *find_head("camera");
  if (!in.labels.has_head("camera")) {
    res.json = {{"available", false}, {"reason", "LABELS has no camera_labels/"}};
    return res;
  }
  Confusion all(h.classes.size()), cmp(h.classes.size());
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> by_maneuver;  // frames, agree
  std::vector<ClipAgreement> rows;
  std::size_t clips = 0;
  std::uint64_t invalid = 0;
  for (const ClipInfo& c : in.clips) {
    if (!c.truth || !c.truth->error.empty()) continue;
    const HeadFile* f = in.labels.find("camera", c.name);
    if (!f || !f->error.empty()) continue;
    ++clips;
    const std::size_t n = std::min(f->codes.size(), c.truth->frames.size());
    ClipAgreement row{c.name, 0, 0, {}};
    std::vector<std::uint8_t> bad(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const TruthFrame& t = c.truth->frames[i];
      if (!t.present) continue;
      if (t.camera == 0xFF || f->codes[i] == kInvalidCode) {
        ++invalid;
        continue;
      }
      const bool ok = f->codes[i] == t.camera;
      all.add(f->codes[i], t.camera);
      auto& bm = by_maneuver[t.maneuver];
      ++bm.first;
      bm.second += ok ? 1 : 0;
      if (!in.compared(t)) continue;
      cmp.add(f->codes[i], t.camera);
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
  Json bm = Json::object();
  for (const auto& [m, v] : by_maneuver)
    bm[m.empty() ? "?" : m] = {{"frames", v.first},
                               {"agree", v.second},
                               {"agreement", rate(v.second, v.first)},
                               {"compared", in.comparable(m)}};
  Json compared = confusion_json(cmp, h.classes, "truth");
  compared["maneuvers"] = in.config.truth.compare_maneuvers;
  compared["side_views_only"] = in.config.truth.side_views_only;
  compared["worst_clips"] = worst_clips_json(rows, in.config);
  Json allj = confusion_json(all, h.classes, "truth");
  res.head_scores["camera"] = {cmp.raw_agreement(), cmp.kappa()};
  res.json = {{"available", true},
              {"clips", clips},
              {"invalid_frames", invalid},
              {"front_view_label", in.config.truth.front_view_label},
              {"heads", {{"camera", {{"compared", compared}, {"all_frames", allj}, {"by_maneuver", bm}}}}}};
  return res;
}

// --- checks

struct Checks {
  Json list = Json::array();
  Json skipped = Json::array();
  std::vector<std::string> failed;

  void add(const std::string& name, const std::string& head, const std::optional<double>& threshold,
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
};

std::optional<double> json_double(const Json& j) {
  if (j.is_number()) return j.get<double>();
  return std::nullopt;
}

// ---------------------------------------------------------------- samples

struct Sample {
  Candidate cand;
  std::string id;
  std::vector<ViewMark> marks;
};

std::vector<Sample> choose_samples(const AuditInputs& in, std::vector<Candidate> cands, std::uint64_t seed) {
  const std::size_t cap = static_cast<std::size_t>(in.config.pictures.max_samples);
  // Only frames of clips whose data is there.
  std::erase_if(cands, [&](const Candidate& c) {
    const ClipInfo* ci = in.find(c.clip);
    return !ci || !ci->in_data || !ci->open_error.empty() || c.pos >= ci->frames;
  });
  const std::vector<std::string> kinds = {"disagree_against", "disagree_truth", "isolated_segment"};
  std::vector<std::vector<std::size_t>> per(kinds.size());
  for (std::size_t i = 0; i < cands.size(); ++i)
    for (std::size_t k = 0; k < kinds.size(); ++k)
      if (cands[i].kind == kinds[k]) per[k].push_back(i);
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    std::uint64_t s = seed ^ (0x243F6A8885A308D3ull * (k + 1));
    seeded_shuffle(per[k], splitmix64(s));
    // Spread over clips: the first (shuffled) candidate of every clip first, then the rest.
    std::set<std::string> seen;
    std::vector<std::size_t> first, rest;
    for (std::size_t i : per[k]) (seen.insert(cands[i].clip).second ? first : rest).push_back(i);
    first.insert(first.end(), rest.begin(), rest.end());
    per[k] = std::move(first);
  }
  std::vector<std::size_t> chosen;
  std::set<std::pair<std::string, std::size_t>> taken;
  for (std::size_t round = 0; chosen.size() < cap; ++round) {
    bool any = false;
    for (std::size_t k = 0; k < kinds.size() && chosen.size() < cap; ++k) {
      if (round >= per[k].size()) continue;
      any = true;
      const Candidate& c = cands[per[k][round]];
      if (taken.insert({c.clip, c.pos}).second) chosen.push_back(per[k][round]);
    }
    if (!any) break;
  }
  std::sort(chosen.begin(), chosen.end(), [&](std::size_t a, std::size_t b) {
    if (cands[a].clip != cands[b].clip) return cands[a].clip < cands[b].clip;
    return cands[a].pos < cands[b].pos;
  });
  std::vector<Sample> out;
  for (std::size_t i : chosen) {
    Sample s{cands[i], "", {}};
    char buf[16];
    std::snprintf(buf, sizeof buf, "%05zu", s.cand.pos);
    s.id = s.cand.clip + "_" + buf;
    const HeadFile* f = in.labels.find("camera", s.cand.clip);
    const HeadSpec& h = *find_head("camera");
    if (f && s.cand.pos < f->codes.size()) s.marks.push_back({"labels", code_name(h, f->codes[s.cand.pos])});
    if (in.against)
      if (const HeadFile* a = in.against->find("camera", s.cand.clip); a && s.cand.pos < a->codes.size())
        s.marks.push_back({"against", code_name(h, a->codes[s.cand.pos])});
    const ClipInfo* ci = in.find(s.cand.clip);
    if (ci && ci->truth && s.cand.pos < ci->truth->frames.size() && ci->truth->frames[s.cand.pos].present)
      s.marks.push_back({"truth", ci->truth->frames[s.cand.pos].camera_name});
    out.push_back(std::move(s));
  }
  return out;
}

class MapCache {
 public:
  explicit MapCache(fs::path dir) : dir_(std::move(dir)) {}
  // nullptr when the town has no map (or it cannot be read; the note says why).
  const BevMap* get(const std::string& town, std::string& note) {
    auto it = maps_.find(town);
    if (it == maps_.end()) {
      std::unique_ptr<BevMap> m;
      const fs::path p = dir_ / (town + "_HD_map.npz");
      std::error_code ec;
      if (!dir_.empty() && fs::is_regular_file(p, ec)) {
        try {
          dataset::MapLoadOptions mo;
          mo.marking_points = false;
          m = std::make_unique<BevMap>(dataset::load_hd_map(p, mo));
        } catch (const Error& e) {
          notes_[town] = e.what();
        }
      } else {
        notes_[town] = "no " + p.filename().string() + " in " +
                       (dir_.empty() ? std::string("(no maps folder)") : dir_.string());
      }
      it = maps_.emplace(town, std::move(m)).first;
    }
    note = notes_.count(town) ? notes_[town] : "";
    return it->second.get();
  }

 private:
  fs::path dir_;
  std::map<std::string, std::unique_ptr<BevMap>> maps_;
  std::map<std::string, std::string> notes_;
};

struct FrameScene {
  dataset::Clip clip;
  dataset::AnnoFrame frame;
  std::vector<dataset::Vec3> future;
};

FrameScene read_scene(const ClipInfo& ci, std::size_t pos, int future_frames) {
  FrameScene s;
  s.clip = dataset::open_clip(ci.path);
  if (pos >= s.clip.frame_count())
    throw Error(ExitCode::kUsage, ci.name, "frame",
                "frame " + std::to_string(pos) + " is outside the clip's " +
                    std::to_string(s.clip.frame_count()) + " frames");
  dataset::AnnoReader reader;
  s.frame = reader.read(s.clip.anno_files[pos]);
  dataset::AnnoFrame f;
  for (std::size_t k = pos + 1;
       k < s.clip.frame_count() && k <= pos + static_cast<std::size_t>(future_frames); ++k) {
    reader.read_into(s.clip.anno_files[k], f);
    if (!f.boxes.empty()) s.future.push_back(f.ego().location);
  }
  return s;
}

void ensure_dir(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec || !fs::is_directory(p))
    throw Error(ExitCode::kCantCreate, p.string(), "--out", "cannot create folder: " + ec.message());
}

}  // namespace

// ---------------------------------------------------------------- AuditInputs

const ClipInfo* AuditInputs::find(const std::string& name) const {
  const auto it = index.find(name);
  return it == index.end() ? nullptr : &clips[it->second];
}
ClipInfo* AuditInputs::find_mut(const std::string& name) {
  const auto it = index.find(name);
  return it == index.end() ? nullptr : &clips[it->second];
}
void AuditInputs::add_clip(ClipInfo c) {
  const auto it = index.find(c.name);
  if (it != index.end()) return;
  index[c.name] = clips.size();
  clips.push_back(std::move(c));
}
bool AuditInputs::labelled(const std::string& clip) const {
  for (const auto& [h, files] : labels.files)
    if (files.count(clip)) return true;
  return false;
}
bool AuditInputs::comparable(const std::string& maneuver) const {
  return compare_set.empty() || compare_set.count(maneuver) > 0;
}
bool AuditInputs::compared(const TruthFrame& t) const {
  if (!comparable(t.maneuver)) return false;
  return !config.truth.side_views_only || (!front_view(t.camera_name) && t.camera_name != labels::kNullLabel);
}

// ---------------------------------------------------------------- run

AuditResult run_audit(const AuditOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  o.validate();
  std::string gltf_clip;
  std::size_t gltf_pos = 0;
  if (!o.gltf.empty()) {
    const std::size_t colon = o.gltf.rfind(':');
    const std::string num = colon == std::string::npos ? "" : o.gltf.substr(colon + 1);
    if (colon == std::string::npos || colon == 0 || num.empty() ||
        num.find_first_not_of("0123456789") != std::string::npos || num.size() > 9)
      throw Error(ExitCode::kUsage, "", "--gltf",
                  "expected CLIP:FRAME (e.g. Accident_Town03_Route101_Weather23:40), got '" + o.gltf + "'");
    gltf_clip = o.gltf.substr(0, colon);
    gltf_pos = static_cast<std::size_t>(std::stoul(num));
  }

  AuditInputs in;
  in.config = o.config.empty() ? AuditConfig{} : load_audit_config(o.config);
  in.compare_set.insert(in.config.truth.compare_maneuvers.begin(), in.config.truth.compare_maneuvers.end());
  in.truth_requested = o.truth;

  spdlog::info("audit: reading labels {}", o.labels.string());
  LabelSetOptions lo;
  lo.workers = o.workers;
  in.labels = load_label_set(o.labels, lo);
  if (!o.against.empty()) {
    spdlog::info("audit: reading --against {}", o.against.string());
    LabelSetOptions ao = lo;
    ao.provenance = false;
    in.against = load_label_set(o.against, ao);
  }
  if (!o.splits.empty()) {
    in.splits = dataset::SplitFile::load(o.splits, dataset::ParseMode::kTolerant);
    in.splits_sha256 = sha256_hex(read_file(o.splits));
  }
  spdlog::info("audit: scanning clips under {}", o.data_root.string());
  load_data(o.data_root, o.workers, in);
  // Clips that only the labels know.
  for (const auto& [h, files] : in.labels.files)
    for (const auto& [clip, f] : files)
      if (!in.find(clip)) {
        ClipInfo c;
        c.name = clip;
        in.add_clip(std::move(c));
      }
  std::sort(in.clips.begin(), in.clips.end(),
            [](const ClipInfo& a, const ClipInfo& b) { return a.name < b.name; });
  in.index.clear();
  for (std::size_t i = 0; i < in.clips.size(); ++i) in.index[in.clips[i].name] = i;
  for (ClipInfo& c : in.clips) {
    describe_clip(c);
    c.split = in.splits ? in.splits->split_of(c.name) : std::string();
    if (in.splits && c.split.empty()) c.split = "unlisted";
  }
  if (o.truth) {
    parallel_for(in.clips.size(), resolve_workers(o.workers, in.clips.size()), [&](std::size_t i) {
      if (in.clips[i].in_data && in.clips[i].open_error.empty())
        read_truth(in.clips[i], in.config.truth.front_view_label);
    });
    std::size_t n = 0;
    for (const ClipInfo& c : in.clips) n += c.truth ? 1 : 0;
    if (n == 0)
      throw_no_input(o.data_root.string(), "--truth: no <clip>/synth_truth.json under the data root");
  }

  spdlog::info("audit: computing ({} clips)", in.clips.size());
  std::vector<Candidate> candidates;
  Json audit;
  audit["format"] = "dmoe-audit";
  audit["version"] = kAuditFormatVersion;
  audit["provenance"] = section_provenance(in, o);
  Integrity integ = section_integrity(in);
  audit["integrity"] = integ.json;
  audit["balance"] = section_balance(in);
  audit["breakdowns"] = section_breakdowns(in);
  audit["rules"] = section_rules(in);
  audit["temporal"] = section_temporal(in, candidates);
  AgreementResult against, truth;
  Json agreement;
  if (in.against) {
    against = section_against(in, candidates);
    agreement["against"] = against.json;
  } else {
    agreement["against"] = nullptr;
  }
  if (o.truth) {
    truth = section_truth(in, candidates);
    agreement["truth"] = truth.json;
  } else {
    agreement["truth"] = nullptr;
  }
  audit["agreement"] = agreement;

  // Checks.
  const AuditThresholds& th = in.config.thresholds;
  Checks checks;
  checks.add("max_integrity_errors", "", th.max_integrity_errors, static_cast<double>(integ.errors), false,
             "");
  {
    const auto it = truth.head_scores.find("camera");
    const bool have = it != truth.head_scores.end();
    const std::string why = !o.truth ? "no --truth" : "no comparable truth frames";
    checks.add("min_agreement_truth", "camera", o.truth ? th.min_agreement_truth : std::nullopt,
               have ? it->second.first : std::nullopt, true, why);
    checks.add("min_kappa_truth", "camera", o.truth ? th.min_kappa_truth : std::nullopt,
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
    const Json& temporal = audit["temporal"]["heads"];
    if (temporal.contains(hn)) {
      checks.add("max_flip_rate", hn, th.max_flip_rate, json_double(temporal[hn]["flip_rate"]), false,
                 "no transitions");
      checks.add("max_isolated_frame_share", hn, th.max_isolated_frame_share,
                 json_double(temporal[hn]["isolated_frame_share"]), false, "no frames");
    }
  }
  audit["checks"] = {{"passed", checks.failed.empty()},
                     {"failed", checks.failed},
                     {"evaluated", checks.list},
                     {"skipped", checks.skipped}};

  // Pictures and glTF.
  ensure_dir(o.out);
  const fs::path maps_dir = !o.maps.empty() ? o.maps : o.data_root / "maps";
  MapCache maps(maps_dir);
  std::vector<SampleImages> images;
  Json samples = Json::array();
  if (o.pictures && in.config.pictures.max_samples > 0) {
    const std::vector<Sample> chosen = choose_samples(in, candidates, o.seed);
    if (!chosen.empty()) ensure_dir(o.out / "samples");
    BevOptions bo;
    bo.range_m = in.config.pictures.bev_range_m;
    bo.pixels = in.config.pictures.bev_pixels;
    for (const Sample& s : chosen) {
      const ClipInfo& ci = *in.find(s.cand.clip);
      Json sj = {{"id", s.id},
                 {"kind", s.cand.kind},
                 {"clip", s.cand.clip},
                 {"frame", s.cand.pos},
                 {"what", s.cand.what}};
      Json marks = Json::object();
      for (const ViewMark& m : s.marks) marks[m.source] = m.camera;
      sj["labels"] = marks;
      try {
        const FrameScene sc = read_scene(ci, s.cand.pos, in.config.pictures.future_frames);
        std::string note;
        const BevMap* map = maps.get(ci.town, note);
        std::string caption = s.cand.clip + " frame " + std::to_string(s.cand.pos);
        const cv::Mat bev = draw_bev(sc.frame, sc.future, map, s.marks, bo, caption);
        const cv::Mat cams = contact_sheet(sc.clip, sc.clip.frames[s.cand.pos], s.marks,
                                           in.config.pictures.tile_width, caption);
        std::vector<std::uint8_t> png, jpg;
        cv::imencode(".png", bev, png);
        cv::imencode(".jpg", cams, jpg, {cv::IMWRITE_JPEG_QUALITY, 85});
        SampleImages si{s.id, std::string(png.begin(), png.end()), std::string(jpg.begin(), jpg.end())};
        write_file_atomic(o.out / "samples" / (s.id + "_bev.png"), si.bev);
        write_file_atomic(o.out / "samples" / (s.id + "_cams.jpg"), si.cams);
        sj["bev"] = "samples/" + s.id + "_bev.png";
        sj["cams"] = "samples/" + s.id + "_cams.jpg";
        sj["map"] = map ? Json(ci.town) : Json(nullptr);
        if (!note.empty()) sj["note"] = note;
        images.push_back(std::move(si));
      } catch (const Error& e) {
        sj["error"] = e.what();
      }
      samples.push_back(sj);
    }
  }
  audit["samples"] = {{"seed", o.seed}, {"candidates", candidates.size()}, {"frames", samples}};

  Json gltf = nullptr;
  if (!gltf_clip.empty()) {
    const ClipInfo* ci = in.find(gltf_clip);
    if (!ci || !ci->in_data)
      throw Error(ExitCode::kUsage, "", "--gltf", "clip '" + gltf_clip + "' is not under the data root");
    if (!ci->open_error.empty()) throw Error(ExitCode::kDataErr, ci->path.string(), "--gltf", ci->open_error);
    const FrameScene sc = read_scene(*ci, gltf_pos, in.config.pictures.future_frames);
    std::string note;
    const BevMap* map = maps.get(ci->town, note);
    char buf[16];
    std::snprintf(buf, sizeof buf, "%05zu", gltf_pos);
    const std::string file = "scene_" + gltf_clip + "_" + buf + ".gltf";
    const GltfStats st =
        export_gltf_scene(sc.frame, sc.future, map, in.config.pictures.bev_range_m, o.out / file);
    gltf = {{"clip", gltf_clip},
            {"frame", gltf_pos},
            {"files", st.files},
            {"meshes", st.meshes},
            {"nodes", st.nodes},
            {"boxes", st.boxes},
            {"lanes", st.lanes},
            {"future_markers", st.future_markers},
            {"map", map ? Json(ci->town) : Json(nullptr)},
            {"axes", "glTF +Y up: (x, z, y) of CARLA, ego at the origin"}};
    if (!note.empty()) gltf["note"] = note;
  }
  audit["gltf"] = gltf;

  const std::string json_text = audit.dump(2) + "\n";
  write_file_atomic(o.out / "audit.json", json_text);
  write_file_atomic(o.out / "index.html", render_html(audit, images));
  write_file_atomic(o.out / "audit.md", render_markdown(audit));

  AuditResult res;
  res.failed = checks.failed;
  res.exit_code = checks.failed.empty() ? 0 : kChecksFailedExit;
  Json& s = res.summary;
  s["command"] = "audit";
  s["labels"] = o.labels.string();
  s["data_root"] = o.data_root.string();
  s["out"] = o.out.string();
  s["audit_json"] = (o.out / "audit.json").string();
  s["index_html"] = (o.out / "index.html").string();
  s["audit_md"] = (o.out / "audit.md").string();
  s["clips"] = audit["integrity"]["clips_scanned"];
  s["clips_labelled"] = audit["integrity"]["clips_labelled"];
  s["frames"] = audit["integrity"]["frames_labelled"];
  s["heads"] = in.labels.heads;
  s["integrity_errors"] = integ.errors;
  if (in.against && against.head_scores.count("camera")) {
    s["against_camera_agreement"] = opt_json(against.head_scores["camera"].first);
    s["against_camera_kappa"] = opt_json(against.head_scores["camera"].second);
  }
  if (o.truth && truth.head_scores.count("camera")) {
    s["truth_camera_agreement"] = opt_json(truth.head_scores["camera"].first);
    s["truth_camera_kappa"] = opt_json(truth.head_scores["camera"].second);
  }
  s["samples"] = samples.size();
  s["gltf"] = gltf.is_null() ? Json(nullptr) : gltf["files"];
  s["checks"] = {
      {"passed", checks.failed.empty()}, {"evaluated", checks.list.size()}, {"failed", checks.failed}};
  s["exit_code"] = res.exit_code;
  s["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("audit: {} clips, {} checks, {} failed -> {}", in.clips.size(), checks.list.size(),
               checks.failed.size(), (o.out / "index.html").string());
  return res;
}

}  // namespace dmoe::audit
