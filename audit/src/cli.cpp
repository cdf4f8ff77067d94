#include "dmoe/audit/cli.h"

#include <memory>
#include <string>

#include "dmoe/audit/audit.h"
#include "dmoe/core/cli.h"
#include "dmoe/core/error.h"

namespace dmoe::audit {

void register_cli(CLI::App& root) {
  auto* app = root.add_subcommand(
      "audit",
      "Audit router labels: integrity, balance, rules, temporal consistency, agreement (exit 3 on a breach)");
  // Defaults: AuditOptions'; bounds: AuditOptions::validate(), called by run_audit.
  auto o = std::make_shared<AuditOptions>();
  auto labels = std::make_shared<std::string>();
  auto data = std::make_shared<std::string>();
  auto against = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  auto splits = std::make_shared<std::string>();
  auto maps = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto no_pictures = std::make_shared<bool>(false);
  auto compact = std::make_shared<bool>(false);

  app->add_option("LABELS", *labels,
                  "labels folder written by `dmoe annotate` (or a flat folder of camera label files)");
  app->add_option("--data", *data,
                  "data root with the clips (DATA_ROOT/<Clip>/anno or DATA_ROOT/v1/<Clip>/anno)");
  app->add_option("--against", *against,
                  "a second labels folder to compare with (older rules, upstream files)");
  app->add_flag("--truth", o->truth, "compare the camera labels with DATA_ROOT/<Clip>/synth_truth.json");
  app->add_option("--config", *config,
                  "audit thresholds YAML (default: the built-in audit/config/audit_v1.yaml)");
  app->add_option("--splits", *splits,
                  "split file ({\"val\": [\"v1/<Clip>\", ...]}); default one split \"all\"");
  app->add_option("--maps", *maps, "folder of TownXX_HD_map.npz for the BEV lanes (default DATA_ROOT/maps)");
  app->add_option("--out,-o", *out, "report folder: audit.json, index.html, audit.md, samples/");
  app->add_option("--gltf", o->gltf,
                  "export CLIP:FRAME (frame position as in the label files) as a glTF scene");
  app->add_option("--seed", o->seed, "seed of the frames chosen for pictures")->capture_default_str();
  app->add_option("--workers,-j", o->workers, "reader threads (0: all cores)")->capture_default_str();
  app->add_flag("--no-pictures", *no_pictures, "no BEV drawings and contact sheets");
  app->add_flag("--compact", *compact, "print the summary as one line of JSON");
  cli::add_examples(
      *app, {
                "dmoe audit LABELS --data DATA --out report",
                "dmoe audit LABELS --data DATA --against OLD_LABELS --out report",
                "dmoe audit LABELS --data SYNTH --truth --out report --seed 7",
                "dmoe audit LABELS --data DATA --splits splits.json --config audit/config/audit_v1.yaml "
                "--out report",
                "dmoe audit LABELS --data DATA --out report --gltf Accident_Town03_Route101_Weather23:40",
                "exit codes: 0 pass, 3 a threshold failed, 64 usage, 65 bad data, 66 missing input, "
                "78 bad config",
            });
  app->callback([=] {
    AuditOptions opt = *o;
    opt.labels = *labels;
    opt.data_root = *data;
    opt.against = *against;
    opt.config = *config;
    opt.splits = *splits;
    opt.maps = *maps;
    opt.out = *out;
    opt.pictures = !*no_pictures;
    const AuditResult r = run_audit(opt);
    cli::print_json(r.summary, !*compact);
    if (r.exit_code != 0) {
      std::string list;
      for (const std::string& f : r.failed) list += (list.empty() ? "" : ", ") + f;
      throw Error(static_cast<ExitCode>(r.exit_code), (opt.out / "audit.json").string(), "checks",
                  std::to_string(r.failed.size()) + " threshold check(s) failed: " + list);
    }
  });
}

}  // namespace dmoe::audit
