// The run's metrics: one JSON object per line in RUN/metrics.jsonl (rank 0
// writes, each line flushed), and the self-contained HTML page of training
// curves and expert usage drawn from it (RUN/report.html: inline SVG, opens
// offline).
//
// Records: {"kind": "train", "stage", "step" (global optimizer step), "loss",
// "fm", "cam", "act", "lr_vlm", "lr_action", "grad_norm", "cam_acc",
// "skill_acc", "samples_per_s", "expert_load": [...]} every log step;
// {"kind": "val", "stage", "step", "fm", "ade", "cam_acc", "skill_acc"} at
// each validation; {"kind": "usage", "stage", "classes": [...], "counts":
// [[...]]} (rows: GT skill class, columns: chosen expert) at a stage's end.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::train {

class MetricsLog {
 public:
  // Opens `path` for appending; with `keep_until_step` >= 0 (a resume), first
  // drops the records past that step (written by the killed run after its
  // last checkpoint), rewriting the file atomically.
  explicit MetricsLog(std::filesystem::path path, std::int64_t keep_until_step = -1);
  void write(const Json& record);
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

// Every record of a metrics.jsonl (a torn last line, from a kill, is skipped).
std::vector<Json> read_metrics(const std::filesystem::path& path);

// The curves page: loss terms, learning rates, gradient norm, router
// accuracies and samples/s over the steps (one colour per stage), validation
// curves, and an expert-usage heat map per stage. `title` heads the page and
// `config` (the effective recipe) is shown folded.
std::string curves_html(const std::vector<Json>& records, const std::string& title, const Json& config);

}  // namespace dmoe::train
