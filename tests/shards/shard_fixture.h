// A small synthetic dataset (4 clips, one too short) built once per test
// binary, shared by the shard tests.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "dmoe/core/file_io.h"
#include "dmoe/core/sha256.h"
#include "synthetic_clips.h"
#include "test_support.h"

namespace dmoe::test {

inline std::vector<SynthClip> synth_clip_specs() {
  std::vector<SynthClip> v(4);
  v[0].name = "Accident_Town03_Route101_Weather23";
  v[0].frames = 30;
  v[0].nan_theta_frame = 7;
  v[1].name = "HighwayCutIn_Town06_Route298_Weather20";
  v[1].frames = 24;
  v[1].turn = -0.03;
  v[1].theta0 = 6.2;  // the compass crosses north (2 pi -> 0) inside the clip
  v[2].name = "ParkingExit_Town12_Route922_Weather12";  // in the official val split
  v[2].frames = 18;
  v[2].extra_scheme = false;
  v[3].name = "LaneChange_Town06_Route277_Weather9";  // shorter than the window
  v[3].frames = 8;
  return v;
}

// Lazily written once: DATA/, LABELS/.
class SynthDataset {
 public:
  static SynthDataset& get() {
    static SynthDataset d;
    return d;
  }
  std::filesystem::path data() const { return dir_.path() / "data"; }
  std::filesystem::path labels() const { return dir_.path() / "labels"; }
  const std::vector<SynthClip>& clips() const { return clips_; }

 private:
  SynthDataset() : clips_(synth_clip_specs()) {
    const nlohmann::json base = synth_base_frame(real_frame_json());
    std::filesystem::create_directories(labels() / "camera_labels");
    for (std::size_t i = 0; i < clips_.size(); ++i) write_synth_clip(data(), labels(), base, clips_[i], static_cast<int>(i));
  }
  TempDir dir_;
  std::vector<SynthClip> clips_;
};

// Runs the dmoe binary with environment assignments (e.g. "VAR=1") in front.
inline CommandResult run_dmoe_env(const std::string& env, const std::string& args) {
  return run_command(env + " '" + std::string(DMOE_BINARY) + "' " + args);
}

// Runs `dmoe dataset build` on the synthetic dataset into `out`.
inline CommandResult build_synth(const std::filesystem::path& out, const std::string& extra = "",
                                 const std::string& env = "") {
  const SynthDataset& d = SynthDataset::get();
  return run_dmoe_env(env, "dataset build '" + d.data().string() + "' --labels '" + d.labels().string() +
                               "' --out '" + out.string() + "' --shard-size 0.1 " + extra);
}

// sha256 of every regular file under `dir` except .build/tmp, by relative path.
inline std::map<std::string, std::string> tree_hashes(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = std::filesystem::relative(e.path(), dir).string();
    if (rel.rfind(".build/tmp", 0) == 0) continue;
    out[rel] = dmoe::sha256_file(e.path());
  }
  return out;
}

}  // namespace dmoe::test
