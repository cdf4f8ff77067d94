#include "dispatch.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "dmoe/core/error.h"

namespace dmoe::app {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kPrefix = "dmoe-";
constexpr std::string_view kLogLevel = "--log-level";

// Lower-case letters, digits and inner dashes: never a path.
bool valid_name(std::string_view s) {
  if (s.empty() || s.front() == '-' || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-'; });
}

}  // namespace

Invocation find_subcommand(int argc, char** argv) {
  Invocation inv;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == kLogLevel && i + 1 < argc) {
      inv.log_level = argv[++i];
    } else if (a.substr(0, kLogLevel.size() + 1) == std::string(kLogLevel) + "=") {
      inv.log_level = a.substr(kLogLevel.size() + 1);
    } else {
      if (valid_name(a)) inv.index = i;
      break;
    }
  }
  return inv;
}

Invocation resolve_nested(int argc, char** argv, Invocation inv, const std::vector<NestedCommand>& nested) {
  if (inv.index <= 0 || inv.index + 1 >= argc) return inv;
  for (const auto& n : nested) {
    if (n.parent == argv[inv.index] && n.child == argv[inv.index + 1]) {
      inv.index += 1;
      inv.name = n.parent + "-" + n.child;
      return inv;
    }
  }
  return inv;
}

bool is_builtin(const std::vector<cli::Registrar>& modules, const std::string& name) {
  CLI::App probe;
  for (const auto& m : modules) m(probe);
  return !probe.get_subcommands([&](const CLI::App* s) { return s->check_name(name); }).empty();
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : exe.parent_path();
}

std::vector<std::string> external_subcommands(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string file = e.path().filename().string();
    if (file.size() <= kPrefix.size() || file.compare(0, kPrefix.size(), kPrefix) != 0) continue;
    const std::string name = file.substr(kPrefix.size());
    if (valid_name(name) && e.is_regular_file(ec) && ::access(e.path().c_str(), X_OK) == 0)
      names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

void list_external_subcommands(CLI::App& root) {
  // A callback: the folder is read only when the help is printed. CLI11
  // prints it before the examples.
  root.footer([] {
    const fs::path dir = self_dir();
    const std::vector<std::string> names = external_subcommands(dir);
    std::string text = "\nSubcommands in executables dmoe-NAME next to dmoe (" + dir.string() + "):\n ";
    for (const auto& n : names) text += " " + n;
    if (names.empty()) text += " (none)";
    return text + "\n  `dmoe NAME --help` shows each one's options.";
  });
}

int run_external(int argc, char** argv, const Invocation& inv, const std::vector<std::string>& known) {
  const std::string name = inv.name.empty() ? std::string(argv[inv.index]) : inv.name;
  const fs::path exe = self_dir() / (std::string(kPrefix) + name);
  // argv[0] is dmoe's own with "-NAME" appended: dmoe-NAME's help and errors
  // then name the command as it was typed (run_as_subcommand strips it again).
  std::string arg0 = std::string(argv[0]).append("-").append(name);
  std::vector<char*> args = {arg0.data()};
  for (int i = inv.index + 1; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  if (!inv.log_level.empty()) ::setenv("DMOE_LOG_LEVEL", inv.log_level.c_str(), 1);
  ::execv(exe.c_str(), args.data());
  const int err = errno;
  const bool is_known = std::find(known.begin(), known.end(), name) != known.end();
  if (err == ENOENT && !is_known) {
    std::fprintf(stderr, "dmoe: '%s' is not a dmoe subcommand (no executable %s); see dmoe --help\n",
                 name.c_str(), exe.c_str());
    return static_cast<int>(ExitCode::kUsage);
  }
  std::fprintf(stderr, "dmoe: %s: cannot run %s: %s\n", name.c_str(), exe.c_str(),
               err == ENOENT ? "not installed next to dmoe" : std::strerror(err));
  return static_cast<int>(ExitCode::kUnavailable);
}

int run_as_subcommand(const std::string& name, int argc, char** argv, const cli::Registrar& module) {
  // argv[0] as `dmoe` had it: the help reads "Usage: <as typed>/dmoe NAME ...".
  std::string self = argc > 0 ? argv[0] : "dmoe";
  const std::string suffix = "-" + name;
  if (self.size() > suffix.size() && self.compare(self.size() - suffix.size(), suffix.size(), suffix) == 0)
    self.resize(self.size() - suffix.size());
  std::string log_flag(kLogLevel), log_level, sub = name;
  std::vector<char*> args = {self.data()};
  if (const char* l = std::getenv("DMOE_LOG_LEVEL"); l && *l) {
    log_level = l;
    args.push_back(log_flag.data());
    args.push_back(log_level.data());
  }
  args.push_back(sub.data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  const int n = static_cast<int>(args.size());
  args.push_back(nullptr);
  return cli::run_main(n, args.data(), {module});
}

void ensure_passive_openmp(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  ::execv("/proc/self/exe", argv);
  // exec failed (no /proc): go on with the default policy
}

}  // namespace dmoe::app
