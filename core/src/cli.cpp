#include "dmoe/core/cli.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "dmoe/core/error.h"
#include "dmoe/core/version.h"

namespace dmoe::cli {

void print_json(const Json& j, bool pretty) {
  const std::string s = dump_json(j, pretty);
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

void add_examples(CLI::App& app, const std::vector<std::string>& examples) {
  std::string text = "\nExamples:\n";
  for (const auto& e : examples) text += "  " + e + "\n";
  app.footer(text);
}

void add_progress_options(CLI::App& app, CommonOptions& o) {
  app.add_option_function<std::string>(
         "--progress",
         [&o](const std::string& v) {
           if (v.empty() || v == "always")
             o.progress = 1;
           else if (v == "never")
             o.progress = 0;
           else if (v == "auto")
             o.progress = -1;
           else
             throw CLI::ValidationError("--progress", "expects auto, always or never, got '" + v + "'");
         },
         "progress line on stderr: auto (on a terminal, the default), always (bare --progress), never")
      ->expected(0, 1);
  app.add_flag_callback(
      "--no-progress", [&o] { o.progress = 0; }, "no progress output (= --progress=never)");
}

void add_workers_option(CLI::App& app, CommonOptions& o, const std::string& what) {
  app.add_option("--workers,-j", o.workers, what + " (0: all cores); the output does not depend on it")
      ->check(CLI::NonNegativeNumber);
}

void add_job_shard_options(CLI::App& app, CommonOptions& o, const std::string& unit) {
  app.add_option(
      "--num-shards", o.num_shards,
      "split the " + unit + " into N parts for a job array (default: $SLURM_ARRAY_TASK_COUNT or 1)");
  app.add_option(
      "--shard-index", o.shard_index,
      "the part I of N this process does (default: $SLURM_ARRAY_TASK_ID - $SLURM_ARRAY_TASK_MIN, or 0)");
}

namespace {
bool env_int(const char* name, int& out) {
  const char* v = std::getenv(name);
  if (!v || !*v) return false;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end != '\0' || x < 0 || x > 1000000) return false;
  out = static_cast<int>(x);
  return true;
}
}  // namespace

CommonOptions resolve_job_shard(CommonOptions o) {
  if (o.num_shards < 0 && !env_int("SLURM_ARRAY_TASK_COUNT", o.num_shards)) o.num_shards = 1;
  if (o.shard_index < 0) {
    int id = 0, lo = 0;
    if (env_int("SLURM_ARRAY_TASK_ID", id)) {
      if (env_int("SLURM_ARRAY_TASK_MIN", lo) && lo <= id) id -= lo;
      o.shard_index = id;
    } else {
      o.shard_index = 0;
    }
  }
  return o;
}

std::pair<int, int> parse_resolution(const std::string& text, const std::string& option) {
  const auto x = text.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    std::size_t p1 = 0, p2 = 0;
    const std::string ws = text.substr(0, x), hs = text.substr(x + 1);
    const int w = std::stoi(ws, &p1), h = std::stoi(hs, &p2);
    if (p1 != ws.size() || p2 != hs.size() || w < 1 || h < 1 || w > 16384 || h > 16384)
      throw std::invalid_argument("bad");
    return {w, h};
  } catch (const std::exception&) {
    throw Error(ExitCode::kUsage, "", option, "expects WIDTHxHEIGHT, e.g. 400x225, got '" + text + "'");
  }
}

int run_main(int argc, char** argv, const std::vector<Registrar>& modules) {
  auto logger = spdlog::stderr_color_mt("dmoe");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  CLI::App app{"dmoe: data, labels, training and evaluation for DriveMoE on Bench2Drive"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", std::string("dmoe ") + dmoe::version());
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "stderr log level: trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.parse_complete_callback([&] { spdlog::set_level(spdlog::level::from_str(log_level)); });
  add_examples(app,
               {"dmoe inspect ../shared/fixtures/bench2drive/.../00093.json",
                "dmoe inspect DATA_ROOT/Accident_Town03_Route101_Weather23", "dmoe <subcommand> --help"});
  for (const auto& m : modules) m(app);

  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::cout << app.help();
      return static_cast<int>(ExitCode::kUsage);
    }
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : static_cast<int>(ExitCode::kUsage);
  } catch (const dmoe::Error& e) {
    spdlog::error("{}", e.what());
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return static_cast<int>(ExitCode::kSoftware);
  }
  return 0;
}

}  // namespace dmoe::cli
