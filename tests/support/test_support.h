// Helpers shared by all test binaries: fixture paths, temp dirs, running
// Debian's python3 and the dmoe binary.
#pragma once

#include <filesystem>
#include <string>

namespace dmoe::test {

// ../shared (fixtures and references), resolved from the source tree.
std::filesystem::path shared_dir();
std::filesystem::path fixture(const std::string& relative);  // shared/fixtures/<relative>
// The real anno frame (uncompressed) of the DM fixture clip.
std::filesystem::path real_frame_json();

// A fresh empty directory, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs a shell command line, capturing stdout and stderr.
CommandResult run_command(const std::string& command_line);
// Runs Debian's system python3 on a script text with arguments.
CommandResult run_python(const std::string& script, const std::string& args = "");
// Runs the dmoe binary with arguments.
CommandResult run_dmoe(const std::string& args);

}  // namespace dmoe::test
