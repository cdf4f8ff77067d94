// The audit's inputs: LABELS, --against, --splits, the clips under the data root and their truth sidecars.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <set>

#include "audit_sections.h"
#include "dmoe/audit/audit_config.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/parallel.h"
#include "dmoe/core/sha256.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/clip_name.h"
#include "dmoe/dataset/scenario_types.h"
#include "dmoe/dataset/split_file.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/labels/truth.h"

namespace dmoe::audit {

namespace fs = std::filesystem;

namespace {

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

// Clips that only the labels know; then all clips by name, described and placed in their split.
void add_labelled_clips(AuditInputs& in) {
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
}

void read_truths(AuditInputs& in, int workers, const fs::path& data_root) {
  parallel_for(in.clips.size(), resolve_workers(workers, in.clips.size()), [&](std::size_t i) {
    if (in.clips[i].in_data && in.clips[i].open_error.empty())
      read_truth(in.clips[i], in.config.truth.front_view_label);
  });
  std::size_t n = 0;
  for (const ClipInfo& c : in.clips) n += c.truth ? 1 : 0;
  if (n == 0) throw_no_input(data_root.string(), "--truth: no <clip>/synth_truth.json under the data root");
}

}  // namespace

// AuditInputs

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

AuditInputs read_inputs(const AuditOptions& o) {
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
  add_labelled_clips(in);
  if (o.truth) read_truths(in, o.workers, o.data_root);
  return in;
}

}  // namespace dmoe::audit
