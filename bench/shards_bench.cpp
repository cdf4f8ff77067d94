// Shard benchmarks (issue 5), on synthetic Bench2Drive-format clips with
// 1600x900 quality-20 JPEGs (bench2drive-format.md §1.3):
//
//   build   `dmoe dataset build` (in process, --threads T) samples/s, against
//           `tar cf` of the same clips' rgb image files in the same run
//           (target: build >= 0.7x tar);
//   loader  Loader samples/s at 224x224 with 2 decode threads (libjpeg-turbo
//           DCT scaling + resize), against the same pipeline with a full-size
//           decode (cv::imdecode's pixels) then cv::resize (target: >= 2x).
//
// Usage: shards_bench [--clips N] [--frames N] [--threads T] [--shard-size MB] [--rounds R] [--dir DIR]
//                     [--no-loader]
// Prints one JSON object; scripts/bench/shards.sh wraps it.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>

#include "dmoe/core/ordered_json.h"
#include "dmoe/loader/loader.h"
#include "dmoe/shards/dataset_builder.h"
#include "dmoe/shards/manifest.h"
#include "synthetic_clips.h"

namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double loader_rate(const fs::path& dir, dmoe::shards::Decoder decoder, int workers, std::size_t& samples) {
  dmoe::shards::LoaderOptions o = dmoe::shards::Loader::for_split(dir, "train");
  o.stream.workers = workers;
  o.stream.width = 224;
  o.stream.height = 224;
  o.stream.decoder = decoder;
  o.batch_size = 16;
  dmoe::shards::Loader l(o);
  l.set_epoch(0);
  samples = 0;
  const auto t0 = Clock::now();
  while (auto b = l.next()) samples += static_cast<std::size_t>(b->size());
  return static_cast<double>(samples) / seconds_since(t0);
}

}  // namespace

int main(int argc, char** argv) {
  int clips = 8, frames = 150, threads = 2, rounds = 3;
  // 64 MiB: the 307 MB of the default data make 6 shards for the 2 threads.
  // With 3 (128 MiB) one thread writes 44% of the bytes and the other 56%, an
  // imbalance of a tiny dataset that a real build (hundreds of shards) lacks.
  double shard_mb = 64;
  bool loader = true;
  fs::path dir;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--no-loader") loader = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--no-loader") {
      --i;
      continue;
    }
    if (a == "--clips")
      clips = std::atoi(argv[i + 1]);
    else if (a == "--frames")
      frames = std::atoi(argv[i + 1]);
    else if (a == "--threads")
      threads = std::atoi(argv[i + 1]);
    else if (a == "--dir")
      dir = argv[i + 1];
    else if (a == "--rounds")
      rounds = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--shard-size")
      shard_mb = std::atof(argv[i + 1]);
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("shards_bench"));  // stdout carries the JSON
  if (const char* lv = std::getenv("DMOE_BENCH_LOG")) spdlog::set_level(spdlog::level::from_str(lv));
  torch::set_num_threads(threads);  // cpp-stack.md pitfall 3 (the loader itself runs no torch kernels)
  const bool own_dir = dir.empty();
  if (own_dir) dir = fs::temp_directory_path() / ("dmoe-shards-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path data = dir / "data", labels = dir / "labels", out = dir / "shards";
  fs::create_directories(labels / "camera_labels");

  const auto tg = Clock::now();
  const nlohmann::json base =
      dmoe::test::synth_base_frame(fs::path(DMOE_SHARED_DIR) /
                                   "fixtures/bench2drive/KimMinwoo1214_Bench2Drive_dataset_manage/Scenario/"
                                   "Accident_Town03_Route24816_Weather25/00093.json");
  const char* names[] = {"Accident_Town03_Route101_Weather23",      "HighwayCutIn_Town06_Route298_Weather20",
                         "LaneChange_Town06_Route277_Weather9",     "ControlLoss_Town04_Route169_Weather13",
                         "EnterActorFlow_Town03_Route132_Weather2", "HardBreakRoute_Town03_Route36_Weather10",
                         "InvadingTurn_Town02_Route95_Weather9",    "HighwayExit_Town06_Route291_Weather5"};
  // 24 distinct 1600x900 quality-20 images, reused across frames (the build
  // passes bytes through; the decode cost depends on the content, not on which frame).
  std::vector<std::string> pool;
  for (int i = 0; i < 24; ++i) pool.push_back(dmoe::test::synth_textured_jpeg(1600, 900, 20, 1000 + i));
  std::uint64_t image_bytes = 0;
  std::string tar_list;
  for (int c = 0; c < clips; ++c) {
    dmoe::test::SynthClip s;
    s.name = names[c % 8] + std::string(c >= 8 ? std::to_string(c) : "");
    s.frames = frames;
    s.image_width = 1600;
    s.image_height = 900;
    s.jpeg_quality = 20;
    s.image_pool = &pool;
    dmoe::test::write_synth_clip(data, labels, base, s, c);
    // The image files the samples use: frames 0 .. N-1-H of the six cameras.
    for (int k = 0; k < frames - 10; ++k)
      for (const char* cam : dmoe::test::kSynthCameraFolders)
        tar_list += (data / s.name / "camera" / cam / (dmoe::test::synth_stem(k) + ".jpg")).string() + "\n";
  }
  {
    std::ofstream(dir / "files.txt") << tar_list;
    std::size_t p = 0;
    while (p < tar_list.size()) {
      const std::size_t e = tar_list.find('\n', p);
      image_bytes += fs::file_size(tar_list.substr(p, e - p));
      p = e + 1;
    }
  }
  const double gen_s = seconds_since(tg);

  // Warm the page cache for both contenders.
  std::system(("cat $(find '" + data.string() + "' -type f) > /dev/null").c_str());

  // Rounds of the contenders, interleaved (the host is shared; the two builds
  // swap places every round); best of each. Nothing is deleted between timed
  // runs (deleting hundreds of MB on a `discard` mount makes the next runs'
  // journal commits wait for the TRIMs), and each run starts after a `sync`.
  double tar_s = 1e30, tar_sync_s = 1e30, build_s = 1e30, build_nosync_s = 1e30;
  int tar_rc = 0, tar_sync_rc = 0;
  dmoe::Json summary;
  for (int round = 0; round < rounds; ++round) {
    const std::string r = std::to_string(round);
    const std::string tar_to = "tar cf '" + (dir / ("images" + r + ".tar")).string() + "' -P -T '" +
                               (dir / "files.txt").string() + "'";
    std::system("sync");
    const auto tt = Clock::now();
    tar_rc |= std::system(tar_to.c_str());
    tar_s = std::min(tar_s, seconds_since(tt));
    std::system("sync");
    const std::string tar_sync = "tar cf '" + (dir / ("images_sync" + r + ".tar")).string() + "' -P -T '" +
                                 (dir / "files.txt").string() + "' && sync '" +
                                 (dir / ("images_sync" + r + ".tar")).string() + "'";
    const auto ts = Clock::now();  // the same, durable like the shards (fsync of the archive)
    tar_sync_rc |= std::system(tar_sync.c_str());
    tar_sync_s = std::min(tar_sync_s, seconds_since(ts));
    // The builder's own throughput (the library call: without the ~0.1 s of
    // dynamic linking a `dmoe` process pays at start-up).
    dmoe::shards::BuildConfig cfg;
    cfg.data_root = data;
    cfg.labels = labels;
    cfg.threads = threads;
    cfg.shard_size_mb = shard_mb;
    auto build = [&](bool fsync) {
      std::system("sync");
      cfg.out = out / ((fsync ? "round" : "nosync") + r);
      cfg.fsync = fsync;  // false: like for like with `tar cf` (dmoe dataset build --no-fsync)
      const auto tb = Clock::now();
      (void)dmoe::shards::build_dataset(cfg);
      double& best = fsync ? build_s : build_nosync_s;
      best = std::min(best, seconds_since(tb));
    };
    build(round % 2 == 0);
    build(round % 2 != 0);
  }
  summary = dmoe::Json::parse(std::ifstream(out / "round0" / "manifest.json"));
  std::error_code rm_ec;
  for (int round = 0; round < rounds; ++round) {
    const std::string r = std::to_string(round);
    fs::remove(dir / ("images" + r + ".tar"), rm_ec);
    fs::remove(dir / ("images_sync" + r + ".tar"), rm_ec);
    fs::remove_all(out / ("nosync" + r), rm_ec);
    if (round > 0) fs::remove_all(out / ("round" + r), rm_ec);
  }
  const fs::path shards_dir = out / "round0";
  double samples = 0;
  for (const auto& sh : summary["shards"]) samples += sh["samples"].get<double>();

  std::size_t n_fast = 0, n_base = 0;
  double fast = 0, basel = 0;
  if (loader) {
    (void)loader_rate(shards_dir, dmoe::shards::Decoder::kTurboScaled, 2, n_fast);  // warm-up
    fast = loader_rate(shards_dir, dmoe::shards::Decoder::kTurboScaled, 2, n_fast);
    basel = loader_rate(shards_dir, dmoe::shards::Decoder::kOpenCvFull, 2, n_base);
  }

  dmoe::Json j;
  j["clips"] = clips;
  j["frames_per_clip"] = frames;
  j["samples"] = samples;
  j["rounds"] = rounds;
  j["image_files_mb"] = static_cast<double>(image_bytes) / 1e6;
  j["generate_s"] = gen_s;
  j["build"] = {{"threads", threads},
                {"shard_size_mb", shard_mb},
                {"shards", summary["shards"].size()},
                {"seconds", build_s},
                {"samples_per_s", samples / build_s}};
  j["tar_cf"] = {{"rc", tar_rc}, {"seconds", tar_s}, {"samples_per_s", samples / tar_s}};
  j["tar_cf_sync"] = {{"rc", tar_sync_rc}, {"seconds", tar_sync_s}, {"samples_per_s", samples / tar_sync_s}};
  j["build_no_fsync"] = {{"seconds", build_nosync_s}, {"samples_per_s", samples / build_nosync_s}};
  j["build_no_fsync_vs_tar"] = tar_s / build_nosync_s;
  j["build_vs_tar"] = tar_s / build_s;
  j["build_vs_tar_sync"] = tar_sync_s / build_s;
  j["loader_224"] = {{"workers", 2}, {"samples", n_fast}, {"samples_per_s", fast}};
  j["opencv_full_decode_resize_224"] = {{"workers", 2}, {"samples", n_base}, {"samples_per_s", basel}};
  j["loader_vs_opencv"] = basel > 0 ? fast / basel : 0.0;
  std::cout << j.dump(2) << std::endl;
  if (own_dir) fs::remove_all(dir);
  return 0;
}
