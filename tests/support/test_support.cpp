#include "test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace dmoe::test {
namespace fs = std::filesystem;

fs::path shared_dir() { return fs::path(DMOE_SHARED_DIR); }
fs::path fixture(const std::string& relative) { return shared_dir() / "fixtures" / relative; }
fs::path real_frame_json() {
  return fixture(
      "bench2drive/KimMinwoo1214_Bench2Drive_dataset_manage/Scenario/"
      "Accident_Town03_Route24816_Weather25/00093.json");
}

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  std::random_device rd;
  path_ = fs::temp_directory_path() /
          ("dmoe-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
           std::to_string(rd() % 100000));
  fs::create_directories(path_);
}
TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

static std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CommandResult run_command(const std::string& command_line) {
  TempDir tmp;
  const fs::path out = tmp / "stdout", err = tmp / "stderr";
  const std::string full = "(" + command_line + ") >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
  int status = std::system(full.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

CommandResult run_python(const std::string& script, const std::string& args) {
  TempDir tmp;
  const fs::path py = tmp / "script.py";
  {
    std::ofstream f(py);
    f << script;
  }
  // Keep the temp dir alive during the call: run synchronously here.
  return run_command(std::string(DMOE_PYTHON) + " '" + py.string() + "' " + args);
}

CommandResult run_dmoe(const std::string& args) { return run_command(std::string(DMOE_BINARY) + " " + args); }

}  // namespace dmoe::test
