// audit.json "integrity": clips, frames and files that do not line up.

#include <map>
#include <string>
#include <utility>

#include "audit_sections.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/labels/camera_label.h"

namespace dmoe::audit {

namespace {

// A problem list of audit.json: its full count and the first kMaxListed entries.
struct Listed {
  std::size_t count = 0;
  Json list = Json::array();
  void add(Json v) {
    ++count;
    push_capped(list, std::move(v));
  }
  // j[name + "_count"], then j[name].
  void put(Json& j, const std::string& name) const {
    j[name + "_count"] = count;
    j[name] = list;
  }
};

// The clips the labels manifest records as skipped by annotate.
struct ManifestSkips {
  std::map<std::string, std::string> reason;  // clip -> reason
  Json list = Json::array();
  std::map<std::string, std::size_t> by_kind;  // the reason's text before the first ':' -> clips
};

ManifestSkips manifest_skips(const LabelSet& L) {
  ManifestSkips s;
  if (!L.manifest) return s;
  for (const labels::SkippedClip& k : L.manifest->skipped) {
    s.reason[k.clip] = k.reason;
    // The reason's kind: the text before the first ':' (e.g. "frame gaps: 3 missing").
    ++s.by_kind[k.reason.substr(0, k.reason.find(':'))];
    push_capped(s.list, Json{{"clip", k.clip}, {"reason", k.reason}});
  }
  return s;
}

// Clips of the data root against the labelled ones.
struct ClipCoverage {
  std::size_t scanned = 0, labelled = 0, frames = 0;
  Listed unlabelled, orphan, open_errors;  // in the data only (not skipped), labels only, unreadable
};

ClipCoverage clip_coverage(const AuditInputs& in, const ManifestSkips& skips) {
  ClipCoverage r;
  for (const ClipInfo& c : in.clips) {
    const bool has_labels = in.labelled(c.name);
    if (c.in_data) {
      ++r.scanned;
      if (!c.open_error.empty()) r.open_errors.add(Json{{"clip", c.name}, {"error", c.open_error}});
      if (has_labels) {
        ++r.labelled;
        r.frames += c.frames;
      } else if (!skips.reason.count(c.name)) {
        r.unlabelled.add(c.name);
      }
    } else if (has_labels) {
      r.orphan.add(c.name);
    }
  }
  return r;
}

// Label files per head: unreadable, with values outside the classes, of the wrong length, missing.
struct FileProblems {
  Listed mismatch, unreadable, invalid, missing;
};

FileProblems label_file_problems(const AuditInputs& in) {
  const LabelSet& L = in.labels;
  FileProblems r;
  for (const std::string& h : L.heads) {
    for (const auto& [clip, f] : L.files.at(h)) {
      const ClipInfo* c = in.find(clip);
      if (!f.error.empty()) {
        r.unreadable.add(Json{{"head", h}, {"clip", clip}, {"error", f.error}});
        continue;
      }
      if (!f.invalid.empty()) r.invalid.add(Json{{"head", h}, {"clip", clip}, {"values", f.invalid}});
      if (c && c->in_data && c->open_error.empty() && f.codes.size() != c->frames)
        r.mismatch.add(
            Json{{"head", h}, {"clip", clip}, {"label_frames", f.codes.size()}, {"anno_frames", c->frames}});
    }
    // A labelled clip without this head's file.
    for (const ClipInfo& c : in.clips)
      if (in.labelled(c.name) && !L.find(h, c.name)) r.missing.add(Json{{"head", h}, {"clip", c.name}});
  }
  return r;
}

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
  Integrity r;
  const ManifestSkips skips = manifest_skips(in.labels);
  const ClipCoverage cov = clip_coverage(in, skips);
  const FileProblems files = label_file_problems(in);
  const Json prov = provenance_integrity(in, r.errors);
  const Json truth = truth_integrity(in, r.errors);
  r.errors += cov.unlabelled.count + files.unreadable.count + files.invalid.count + files.mismatch.count +
              files.missing.count + cov.open_errors.count;

  Json& j = r.json;
  j["clips_scanned"] = cov.scanned;
  j["clips_labelled"] = cov.labelled;
  j["frames_labelled"] = cov.frames;
  j["clips_skipped_count"] = skips.reason.size();
  j["clips_skipped"] = skips.list;
  j["skipped_by_reason"] = skips.by_kind;
  cov.unlabelled.put(j, "clips_unlabelled");
  cov.open_errors.put(j, "clips_unreadable");
  cov.orphan.put(j, "labels_without_clip");
  files.mismatch.put(j, "length_mismatch");
  files.unreadable.put(j, "unreadable_label_files");
  files.invalid.put(j, "invalid_values");
  files.missing.put(j, "missing_head_files");
  j["provenance"] = prov;
  j["truth"] = truth;
  j["data_notes"] = data_notes(in);
  j["errors"] = r.errors;
  return r;
}

}  // namespace dmoe::audit
