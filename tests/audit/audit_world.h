// A small synthetic world for the audit tests: `dmoe synth --preset mini`
// restricted to six scenario types (every camera rule fires, the truth
// sidecar has turn / parking-exit / emergency-vehicle / cut-in frames), then
// `dmoe annotate`. Generated once per test process (ctest runs each test in
// its own process) into a temp folder removed at exit.
#pragma once

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace dmoe::audit_test {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

struct World {
  fs::path data, labels;
  std::vector<std::string> clips;  // sorted
};

inline const World& world() {
  static dmoe::test::TempDir dir;
  static const World w = [] {
    World x;
    x.data = dir / "world";
    x.labels = dir / "labels";
    const auto syn = dmoe::test::run_dmoe(
        "synth --out " + x.data.string() +
        " --preset mini --seed 1 --resolution 160x90 --progress never --clips 6 --workers 2"
        " --scenarios Accident,AccidentTwoWays,SignalizedJunctionLeftTurn,HighwayCutIn,ParkingExit,"
        "YieldToEmergencyVehicle");
    if (syn.exit_code != 0) throw std::runtime_error("dmoe synth failed: " + syn.err);
    const auto ann = dmoe::test::run_dmoe("annotate " + x.data.string() + " --out " + x.labels.string() +
                                          " --workers 2 --no-progress --compact");
    if (ann.exit_code != 0) throw std::runtime_error("dmoe annotate failed: " + ann.err);
    for (const auto& e : fs::directory_iterator(x.data))
      if (e.is_directory() && fs::exists(e.path() / "anno")) x.clips.push_back(e.path().filename().string());
    std::sort(x.clips.begin(), x.clips.end());
    return x;
  }();
  return w;
}

// A label file read directly (independently of the audit's reader): values in key order.
inline std::vector<std::string> read_labels(const fs::path& p) {
  const Json j = Json::parse(dmoe::read_file(p));
  std::vector<std::string> v;
  for (const auto& [k, val] : j.items()) v.push_back(val.get<std::string>());
  return v;
}

inline void write_labels(const fs::path& p, const std::vector<std::string>& v) {
  // Python's json.dumps(d, indent=4) layout (annotate/README.md).
  std::string s = "{";
  for (std::size_t i = 0; i < v.size(); ++i)
    s += std::string(i ? "," : "") + "\n    \"" + std::to_string(i) + "\": \"" + v[i] + "\"";
  s += v.empty() ? "}" : "\n}";
  dmoe::write_file_atomic(p, s);
}

inline Json read_json(const fs::path& p) { return Json::parse(dmoe::read_file(p)); }

}  // namespace dmoe::audit_test
