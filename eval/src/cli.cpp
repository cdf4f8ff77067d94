#include "dmoe/eval/cli.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <memory>

#include "dmoe/core/cli.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/eval/report.h"

namespace dmoe::eval {
namespace {

struct Bench2DriveArgs {
  std::string path;
  std::string routes;
  std::string ability_version = "0.0.3";
  std::string junctions;
  std::string metric_info;
  std::string out;
  std::string chart;
  bool json = false;
};

void run_bench2drive(const Bench2DriveArgs& a, const CLI::App& cmd) {
  EvalOptions o;
  o.input = a.path;
  if (!a.routes.empty()) o.routes = a.routes;
  if (!a.junctions.empty()) o.junctions = a.junctions;
  if (!a.metric_info.empty()) o.metric_info = a.metric_info;
  o.ability_version = *parse_ability_version(a.ability_version);  // checked by CLI11
  if (!o.routes) {
    // Abilities need the route XML: refuse options that only make sense with it.
    for (const char* opt : {"--junctions", "--chart", "--ability-version"})
      if (cmd.count(opt) > 0)
        throw Error(ExitCode::kUsage, "", opt,
                    "abilities need the route XML: add --routes bench2drive220.xml (the leaderboard's "
                    "leaderboard/data/bench2drive220.xml)");
  }
  const EvalReport r = evaluate(o);
  for (const std::string& w : r.warnings) spdlog::warn("{}", w);

  if (!a.out.empty()) {
    const std::filesystem::path dir(a.out);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error(ExitCode::kCantCreate, a.out, "--out", "cannot create folder: " + ec.message());
    write_file_atomic(dir / "merged.json", merged_json(r.results, r.driving));
    if (r.abilities) write_file_atomic(dir / "merged_ability.json", ability_json(r));
    write_file_atomic(dir / "dmoe_eval_report.json", dump_json(report_json(r)) + "\n");
    spdlog::info("wrote {}/merged.json{}, dmoe_eval_report.json", a.out,
                 r.abilities ? ", merged_ability.json" : "");
  }
  if (!a.chart.empty()) {
    write_file_atomic(a.chart, ability_chart_svg(r));
    spdlog::info("wrote {}", a.chart);
  }
  if (a.json) {
    cli::print_json(report_json(r));
  } else {
    const std::string t = report_table(r);
    std::fwrite(t.data(), 1, t.size(), stdout);
    std::fflush(stdout);
  }
}

}  // namespace

void register_cli(CLI::App& root) {
  auto* eval = root.add_subcommand(
      "eval", "Evaluation: Bench2Drive's official closed-loop metrics; trained models open and closed loop");
  eval->require_subcommand(1);
  // The model evaluators load LibTorch, so they are the executables dmoe-eval-open-loop and
  // dmoe-eval-closed-loop; `dmoe eval open-loop ...` runs them (app/dispatch.h resolve_nested).
  eval->footer(
      "\nAlso (executables next to dmoe, LibTorch):\n"
      "  open-loop CKPT --shards DIR --out DIR     trajectory, collision and router metrics on a split\n"
      "  closed-loop AGENT --out DIR ...           drive routes in the synthetic world, leaderboard files\n"
      "`dmoe eval open-loop --help` and `dmoe eval closed-loop --help` show their options.");
  auto* b2d = eval->add_subcommand(
      "bench2drive",
      "Driving Score, Success Rate, Efficiency, Comfortness and the five ability success rates from "
      "Bench2Drive "
      "leaderboard result files, exactly as the official tools compute them (merge_route_json.py, "
      "ability_benchmark.py, efficiency_smoothness_benchmark.py), quirks included");
  auto a = std::make_shared<Bench2DriveArgs>();
  b2d->add_option("PATH", a->path,
                  "a merged.json, one leaderboard checkpoint file, or a folder of per-split checkpoint files "
                  "(eval_*.json), merged as merge_route_json.py does")
      ->required();
  b2d->add_option(
      "--routes", a->routes,
      "route XML (bench2drive220.xml): needed for the abilities; DS, SR and efficiency do not need it");
  b2d->add_option(
         "--ability-version", a->ability_version,
         "ability_benchmark.py version: 0.0.3 (the published tables; Traffic_Signs routes counted twice) "
         "or 0.0.4")
      ->check(CLI::IsMember({"0.0.3", "0.0.4"}));
  b2d->add_option("--junctions", a->junctions,
                  "junction table (CSV: route_id,first_junction_index,dense_route_length or "
                  "route_id,junction_completion; eval/README.md) for Traffic_Signs");
  b2d->add_option("--metric-info", a->metric_info,
                  "folder holding <save_name>/metric_info.json of every route (the agent's SAVE_PATH), for "
                  "Comfortness (smoothness)");
  b2d->add_flag("--json", a->json, "print the full JSON report on stdout instead of the table");
  b2d->add_option("--out", a->out,
                  "write merged.json (official schema and order), merged_ability.json (official shape) and "
                  "dmoe_eval_report.json into this folder, atomically");
  b2d->add_option("--chart", a->chart, "write an SVG bar chart of the abilities to this file");
  cli::add_examples(
      *b2d,
      {"dmoe eval bench2drive results/eval_folder --routes leaderboard/data/bench2drive220.xml",
       "dmoe eval bench2drive merged.json --routes bench2drive220.xml --json",
       "dmoe eval bench2drive results/ --routes bench2drive220.xml --out results/ --chart abilities.svg",
       "dmoe eval bench2drive merged.json --routes bench2drive220.xml --junctions junctions.csv "
       "--ability-version 0.0.4",
       "dmoe eval bench2drive merged.json --metric-info SAVE_PATH", "",
       "Traffic_Signs \"needs junction table\": the official script finds, for each Traffic_Signs route,",
       "the first junction waypoint of the route densified by CARLA's GlobalRoutePlanner (1.0 m) and",
       "passes the route iff score_route/100 > (index + 8) / len(dense route) with no red-light or",
       "stop-sign infraction. That needs CARLA's map, so without --junctions FILE Traffic_Signs (and the",
       "mean) are reported as \"needs junction table\" -- never a made-up number. v0.0.3 checks every",
       "present TS route and counts it twice; v0.0.4 checks only the failed ones. The table is a CSV",
       "with the header route_id,first_junction_index,dense_route_length (or route_id,junction_completion)",
       "and one row per Traffic_Signs route, computed once with CARLA; format: eval/README.md.", "",
       "Exit codes: 0 ok (warnings on stderr and in --json \"warnings\"), 64 usage, 65 bad data",
       "(truncated JSON, NaN score, duplicated route), 66 missing input, 73/74 output errors."});
  b2d->callback([a, b2d] { run_bench2drive(*a, *b2d); });
}

}  // namespace dmoe::eval
