// audit.json "integrity": clips, frames and files that do not line up.

#include <map>

#include "audit_sections.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/labels/camera_label.h"

namespace dmoe::audit {

namespace {

// Provenance: present, readable, one line per frame, same label as the camera file (null for a flat folder).
Json provenance_integrity(const AuditInputs& in, std::size_t& errors) {
  const LabelSet& L = in.labels;
  if (L.flat) return nullptr;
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
  const Json prov = {{"clips", L.provenance.size()},   {"missing_count", p_missing},
                     {"missing", pl_missing},          {"unreadable_count", p_unreadable},
                     {"unreadable", pl_unreadable},    {"length_mismatch_count", p_mismatch},
                     {"length_mismatch", pl_mismatch}, {"frames_label_differs_from_camera_file", label_diff}};
  // Without provenance at all (annotate --no-provenance writes header lines only) the rules table is empty;
  // that is not an integrity error. A provenance that disagrees with its label file is.
  errors += p_unreadable + p_mismatch + (label_diff ? 1 : 0);
  return prov;
}

// Data-side notes (not errors): frame gaps, images missing per camera.
Json data_notes(const AuditInputs& in) {
  Json gaps = Json::array(), images = Json::array();
  for (const ClipInfo& c : in.clips) {
    if (!c.in_data) continue;
    if (c.missing_frames) push_capped(gaps, Json{{"clip", c.name}, {"missing_frames", c.missing_frames}});
    Json cams = Json::object();
    for (std::size_t k = 0; k < dataset::kCameraCount; ++k)
      if (c.missing_images[k]) cams[dataset::camera_folder(dataset::kAllCameras[k])] = c.missing_images[k];
    if (!cams.empty()) push_capped(images, Json{{"clip", c.name}, {"missing_images", cams}});
  }
  return {{"frame_gaps", gaps}, {"missing_images", images}, {"other", in.data_notes}};
}

// The truth sidecars (null without --truth).
Json truth_integrity(const AuditInputs& in, std::size_t& errors) {
  if (!in.truth_requested) return nullptr;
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
  const Json truth = {{"files", files},
                      {"clips_without_truth", no_truth},
                      {"unreadable_count", bad},
                      {"unreadable", bad_list},
                      {"frames_outside_clip", outside}};
  errors += bad;
  return truth;
}

}  // namespace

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

  const Json prov = provenance_integrity(in, r.errors);
  const Json truth = truth_integrity(in, r.errors);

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
  j["data_notes"] = data_notes(in);
  j["errors"] = r.errors;
  return r;
}

}  // namespace dmoe::audit
