// The camera labels' temporal smoothing (camera.smoothing), in this order:
// hold, fill NULL gaps, drop short runs.
#include <cstddef>
#include <vector>

#include "dmoe/rules/camera_rules.h"

namespace dmoe::rules {
namespace {

// A label stays hold_frames after its rule stops firing.
void hold(std::vector<FrameResult>& rs, int hold_frames) {
  CameraLabel last = CameraLabel::kNull;
  int left = 0;
  for (FrameResult& r : rs) {
    if (r.raw != CameraLabel::kNull) {
      last = r.raw;
      left = hold_frames;
    } else if (left > 0 && last != CameraLabel::kNull) {
      r.label = last;
      r.smoothing = "hold";
      --left;
    }
  }
}

// NULL gaps of at most fill_gap_frames between two runs of the same label take that label.
void fill_gaps(std::vector<FrameResult>& rs, int fill_gap_frames) {
  const std::size_t n = rs.size();
  std::size_t i = 0;
  while (i < n) {
    if (rs[i].label != CameraLabel::kNull) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && rs[j].label == CameraLabel::kNull) ++j;
    if (i > 0 && j < n && j - i <= static_cast<std::size_t>(fill_gap_frames) &&
        rs[i - 1].label == rs[j].label) {
      for (std::size_t k = i; k < j; ++k) {
        rs[k].label = rs[j].label;
        rs[k].smoothing = "fill_gap";
      }
    }
    i = j;
  }
}

// Non-NULL runs shorter than min_run_frames become NULL.
void drop_short_runs(std::vector<FrameResult>& rs, int min_run_frames) {
  const std::size_t n = rs.size();
  std::size_t i = 0;
  while (i < n) {
    if (rs[i].label == CameraLabel::kNull) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && rs[j].label == rs[i].label) ++j;
    if (j - i < static_cast<std::size_t>(min_run_frames))
      for (std::size_t k = i; k < j; ++k) {
        rs[k].label = CameraLabel::kNull;
        rs[k].smoothing = "min_run";
      }
    i = j;
  }
}

}  // namespace

void apply_smoothing(std::vector<FrameResult>& rs, const SmoothingOptions& o) {
  for (auto& r : rs) {
    r.label = r.raw;
    r.smoothing = "";
  }
  if (o.hold_frames > 0) hold(rs, o.hold_frames);
  if (o.fill_gap_frames > 0) fill_gaps(rs, o.fill_gap_frames);
  if (o.min_run_frames > 1) drop_short_runs(rs, o.min_run_frames);
}

}  // namespace dmoe::rules
