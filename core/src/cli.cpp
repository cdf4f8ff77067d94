#include "dmoe/core/cli.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "dmoe/core/error.h"
#include "dmoe/core/version.h"

namespace dmoe::cli {

void print_json(const Json& j, bool pretty) {
  std::string s = pretty ? j.dump(2, ' ', false, Json::error_handler_t::replace)
                         : j.dump(-1, ' ', false, Json::error_handler_t::replace);
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

void add_examples(CLI::App& app, const std::vector<std::string>& examples) {
  std::string text = "\nExamples:\n";
  for (const auto& e : examples) text += "  " + e + "\n";
  app.footer(text);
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
  add_examples(app, {"dmoe inspect ../shared/fixtures/bench2drive/.../00093.json",
                     "dmoe inspect DATA_ROOT/Accident_Town03_Route101_Weather23",
                     "dmoe <subcommand> --help"});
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
