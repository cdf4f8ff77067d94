// The audit pipeline: read the inputs, compute every section of audit.json (one file per
// section, audit_sections.h), pick and draw the sample frames, write REPORT_DIR.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "audit_data.h"
#include "audit_sections.h"
#include "dmoe/audit/audit.h"
#include "dmoe/audit/html_report.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/ordered_json.h"
#include "scene.h"

namespace dmoe::audit {

namespace {

namespace fs = std::filesystem;

void write_report(const fs::path& out, const Json& audit, const std::vector<SampleImages>& images) {
  const std::string json_text = audit.dump(2) + "\n";
  write_file_atomic(out / "audit.json", json_text);
  write_file_atomic(out / "index.html", render_html(audit, images));
  write_file_atomic(out / "audit.md", render_markdown(audit));
}

AuditResult summarize(const AuditOptions& o, const AuditInputs& in, const Json& audit,
                      const Integrity& integrity, const Agreement& agreement, const Checks& checks,
                      std::size_t samples, const Json& gltf) {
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
  s["integrity_errors"] = integrity.errors;
  if (in.against && agreement.against.head_scores.count("camera")) {
    s["against_camera_agreement"] = opt_json(agreement.against.head_scores.at("camera").first);
    s["against_camera_kappa"] = opt_json(agreement.against.head_scores.at("camera").second);
  }
  if (o.truth && agreement.truth.head_scores.count("camera")) {
    s["truth_camera_agreement"] = opt_json(agreement.truth.head_scores.at("camera").first);
    s["truth_camera_kappa"] = opt_json(agreement.truth.head_scores.at("camera").second);
  }
  s["samples"] = samples;
  s["gltf"] = gltf.is_null() ? Json(nullptr) : gltf["files"];
  s["checks"] = {
      {"passed", checks.failed.empty()}, {"evaluated", checks.list.size()}, {"failed", checks.failed}};
  s["exit_code"] = res.exit_code;
  spdlog::info("audit: {} clips, {} checks, {} failed -> {}", in.clips.size(), checks.list.size(),
               checks.failed.size(), (o.out / "index.html").string());
  return res;
}

}  // namespace

void ensure_dir(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec || !fs::is_directory(p))
    throw Error(ExitCode::kCantCreate, p.string(), "--out", "cannot create folder: " + ec.message());
}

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

  const AuditInputs in = read_inputs(o);
  spdlog::info("audit: computing ({} clips)", in.clips.size());
  std::vector<Candidate> candidates;
  Json audit;
  audit["format"] = "dmoe-audit";
  audit["version"] = kAuditFormatVersion;
  audit["provenance"] = section_provenance(in, o);
  const Integrity integrity = section_integrity(in);
  audit["integrity"] = integrity.json;
  audit["balance"] = section_balance(in);
  audit["breakdowns"] = section_breakdowns(in);
  audit["rules"] = section_rules(in);
  audit["temporal"] = section_temporal(in, candidates);
  const Agreement agreement = section_agreement(in, candidates);
  audit["agreement"] = agreement.json;
  const Checks checks = section_checks(in, integrity, agreement, audit["temporal"]["heads"]);
  audit["checks"] = checks.json();

  ensure_dir(o.out);
  MapCache maps(!o.maps.empty() ? o.maps : o.data_root / "maps");
  const Pictures pictures = section_samples(in, o, candidates, maps);
  audit["samples"] = {{"seed", o.seed}, {"candidates", candidates.size()}, {"frames", pictures.frames}};
  audit["gltf"] = section_gltf(in, o, gltf_clip, gltf_pos, maps);

  write_report(o.out, audit, pictures.images);
  AuditResult res =
      summarize(o, in, audit, integrity, agreement, checks, pictures.frames.size(), audit["gltf"]);
  res.summary["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace dmoe::audit
