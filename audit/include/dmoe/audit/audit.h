// `dmoe audit`: a label-quality audit of a `dmoe annotate` output folder
// (ecosystem.md §3.2), written to REPORT_DIR as
//   audit.json   machine-readable, versioned ("format": "dmoe-audit", "version": 1), deterministic:
//                no timestamps, no timings — a pure function of the inputs, the config and the seed
//   index.html   self-contained (inline SVG charts, images as data: URIs), opens offline
//   audit.md     the main tables and a dataset-card stub
//   samples/     BEV drawings (PNG) and six-camera contact sheets (JPEG) of the chosen frames
//   scene_<clip>_<frame>.gltf + .bin   with --gltf
// Sections: provenance, integrity, balance (per split / head), breakdowns
// (scenario type, town, weather), rules (Snorkel-style table from the
// provenance files), temporal (flips, isolated segments), agreement (with
// --against labels and the synthetic truth: confusion, raw agreement,
// Cohen's kappa, worst clips), checks (the config's thresholds), samples.
// The schema is in audit/README.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::audit {

inline constexpr int kAuditFormatVersion = 1;
// The exit code of an audit whose thresholds failed (CI gates on it).
inline constexpr int kChecksFailedExit = 3;

struct AuditOptions {
  std::filesystem::path labels;     // LABELS (annotate output, or a flat folder of camera label files)
  std::filesystem::path data_root;  // --data: the clips (DATA_ROOT/<Clip>/anno or DATA_ROOT/v1/<Clip>/anno)
  std::filesystem::path against;    // --against OTHER_LABELS (optional)
  bool truth = false;               // --truth: compare with DATA_ROOT/<Clip>/synth_truth.json
  std::filesystem::path config;     // --config audit.yaml (empty: built-in audit_v1)
  std::filesystem::path splits;     // --splits FILE (dataset/split_file.h format)
  std::filesystem::path maps;       // --maps DIR for the BEV lanes (default DATA_ROOT/maps)
  std::filesystem::path out;        // --out REPORT_DIR
  std::string gltf;                 // --gltf CLIP:FRAME (frame = position, as the label-file keys)
  std::uint64_t seed = 0;           // --seed: which frames get pictures
  int workers = 0;                  // 0: hardware concurrency
  bool pictures = true;             // false: no BEV / contact sheets (--no-pictures)

  // Error(kUsage = 64) naming the option (its CLI spelling): LABELS, --data
  // and --out given, workers >= 0. run_audit() calls it first. (The form of
  // --gltf CLIP:FRAME is checked where run_audit parses it.)
  void validate() const;
};

struct AuditResult {
  Json summary;                     // printed on stdout
  std::vector<std::string> failed;  // failed checks, e.g. "min_kappa_against[camera]"
  int exit_code = 0;                // 0, or kChecksFailedExit
};

// Runs the audit and writes REPORT_DIR. Throws Error(kUsage) for bad options,
// Error(kNoInput) for a missing LABELS / DATA_ROOT / --against / --splits /
// --config, Error(kConfig) for a bad config, Error(kCantCreate / kIoErr) for
// output errors. Integrity problems of the inputs are findings, not errors.
AuditResult run_audit(const AuditOptions& options);

}  // namespace dmoe::audit
