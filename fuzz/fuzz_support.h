// Helpers shared by the libFuzzer targets (fuzz/README.md): the input as a
// string, the input written to a file for the readers that only take a path,
// and the one exception a parser may throw on bad input (dmoe::Error).
// Anything else that escapes (std::bad_alloc, std::out_of_range, YAML::Exception,
// ...) aborts the run and is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "dmoe/core/error.h"

namespace dmoe::fuzz {

inline std::string input(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A private folder under $TMPDIR (or /tmp), removed when the process exits.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/dmoe-fuzz-XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data())) std::abort();
    path_ = buf.data();
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline const std::filesystem::path& temp_dir() {
  static TempDir dir;
  return dir.path();
}

// Writes `bytes` to <temp dir>/<name> (replacing it) and returns the path.
inline std::filesystem::path write_file(std::string_view name, std::string_view bytes) {
  std::filesystem::path p = temp_dir() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) std::abort();
  return p;
}

// Runs `f`, ignoring a dmoe::Error (the documented refusal of bad input).
template <class F>
void refuse_ok(F&& f) {
  try {
    f();
  } catch (const dmoe::Error& e) {
    // what() must be well-formed (it names the file and field).
    if (std::string_view(e.what()).empty()) std::abort();
  }
}

// Lines of `text` that start with `prefix`, the prefix removed (the YAML
// targets take `--set` assignments from comment lines "#set key=value").
inline std::vector<std::string> prefixed_lines(std::string_view text, std::string_view prefix) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    if (line.substr(0, prefix.size()) == prefix) out.emplace_back(line.substr(prefix.size()));
    pos = end + 1;
  }
  return out;
}

}  // namespace dmoe::fuzz
