// Model benchmarks (issue 16, "Benchmarks"); scripts/bench/model.sh drives them and prints
// the figures as JSON. Each mode prints one JSON document on stdout.
//
//   model_bench train  --config YAML [--set k=v]... [--threads T] [--batch B] [--rounds R]
//                      [--steps S] [--warmup W] [--out DIR]
//       Training steps (forward + backward + AdamW) of the config; DIR receives config.json
//       (model::to_json), weights.safetensors (before the first step), batch.safetensors and
//       options.json for the Python reference (scripts/bench/model_train.py).
//   model_bench infer  --config YAML [--set k=v]... [--threads T] [--rounds R] [--batch B]
//       Euler sampling (flow.steps, KV cache) latency, RSS after the model is built and the
//       peak RSS (getrusage ru_maxrss) of this process.
//   model_bench loader --shards DIR --image-size S [--batch B] [--workers N] [--epochs E]
//       Loader samples/s (the trainer's loader options) over the train split.
#include <sys/resource.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/loader/loader.h"
#include "dmoe/model/config.h"
#include "dmoe/model/drivemoe.h"
#include "dmoe/model/losses.h"
#include "dmoe/model/weights.h"
#include "model_fixtures.h"  // tests/model: the seeded random batch of the model tests

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using dmoe::Json;
namespace model = dmoe::model;

namespace {

struct Args {
  std::string mode, config, out, shards;
  std::vector<std::string> overrides;
  int threads = 2, batch = 8, rounds = 5, steps = 3, warmup = 2, workers = 2, epochs = 2, image_size = 64;
};

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw std::runtime_error("usage: model_bench train|infer|loader [options]");
  a.mode = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) throw std::runtime_error("missing value after " + k);
    const std::string v = argv[++i];
    if (k == "--config")
      a.config = v;
    else if (k == "--set")
      a.overrides.push_back(v);
    else if (k == "--out")
      a.out = v;
    else if (k == "--shards")
      a.shards = v;
    else if (k == "--threads")
      a.threads = std::stoi(v);
    else if (k == "--batch")
      a.batch = std::stoi(v);
    else if (k == "--rounds")
      a.rounds = std::stoi(v);
    else if (k == "--steps")
      a.steps = std::stoi(v);
    else if (k == "--warmup")
      a.warmup = std::stoi(v);
    else if (k == "--workers")
      a.workers = std::stoi(v);
    else if (k == "--epochs")
      a.epochs = std::stoi(v);
    else if (k == "--image-size")
      a.image_size = std::stoi(v);
    else
      throw std::runtime_error("unknown option " + k);
  }
  return a;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

double rss_mb() {  // current resident set
  long pages = 0, resident = 0;
  std::ifstream("/proc/self/statm") >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // KiB on Linux
}

Json train(const Args& a) {
  const model::ModelConfig cfg = model::load_model_config(a.config, a.overrides);
  model::DriveMoE net(cfg);
  net->reset_parameters(1);
  net->train();
  const model::test::Batch b = model::test::make_batch(cfg, a.batch, 7);
  model::LossOptions lo;
  lo.view_mode = model::ViewMode::kGroundTruth;
  lo.teacher_force_skill = false;  // router-driven top-k: every expert path runs
  if (!a.out.empty()) {
    fs::create_directories(a.out);
    model::NamedTensors w;
    for (const auto& p : net->named_parameters()) w.emplace_back(p.key(), p.value().detach());
    model::write_tensors(fs::path(a.out) / "weights.safetensors", w);
    model::write_tensors(fs::path(a.out) / "batch.safetensors",
                         {{"images", b.in.images},
                          {"state", b.in.state},
                          {"nav", b.in.nav},
                          {"camera_id", b.in.camera_id},
                          {"skill_id", b.in.skill_id},
                          {"traj", b.traj},
                          {"x0", b.noise.x0},
                          {"t", b.noise.t}},
                         model::WriteOptions{std::nullopt, {}});
    std::ofstream(fs::path(a.out) / "config.json") << dmoe::dump_json(model::to_json(cfg));
    const Json o = {{"view_mode", "ground_truth"},
                    {"teacher_force_skill", false},
                    {"lambda_cam", lo.lambda_cam},
                    {"lambda_act", lo.lambda_act},
                    {"focal", lo.focal},
                    {"gamma", lo.gamma},
                    {"lr", 1e-4},
                    {"weight_decay", 0.01}};
    std::ofstream(fs::path(a.out) / "options.json") << dmoe::dump_json(o);
  }
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-4).weight_decay(0.01));
  const auto step = [&] {
    opt.zero_grad();
    model::LossOutput out = net->loss(b.in, b.traj, b.noise, lo);
    out.total.backward();
    opt.step();
    return out.total.item<double>();
  };
  for (int i = 0; i < a.warmup; ++i) step();
  std::vector<double> rounds;
  double loss = 0;
  for (int r = 0; r < a.rounds; ++r) {
    const auto t0 = Clock::now();
    for (int s = 0; s < a.steps; ++s) loss = step();
    rounds.push_back(seconds_since(t0) / a.steps);
  }
  const double med = median(rounds);
  return {{"impl", "cpp"},
          {"threads", a.threads},
          {"batch", a.batch},
          {"steps_per_round", a.steps},
          {"rounds_s", rounds},
          {"median_s", med},
          {"samples_per_s", a.batch / med},
          {"last_loss", loss},
          {"parameters", model::count_parameters(cfg)}};
}

Json infer(const Args& a) {
  const double rss_start = rss_mb();
  const model::ModelConfig cfg = model::load_model_config(a.config, a.overrides);
  const auto tb = Clock::now();
  model::DriveMoE net(cfg);
  net->eval();
  const double build_s = seconds_since(tb);
  const model::test::Batch b = model::test::make_batch(cfg, a.batch, 7);
  const torch::Tensor x0 = torch::randn({a.batch, cfg.horizon, cfg.action_dim});
  const double rss_built = rss_mb(), peak_built = peak_rss_mb();
  model::SampleOptions so;
  so.use_cache = true;
  std::vector<double> rounds;
  for (int r = 0; r < a.warmup + a.rounds; ++r) {
    const auto t0 = Clock::now();
    const model::SampleOutput s = net->sample(b.in, x0, so);
    const double dt = seconds_since(t0);
    if (r >= a.warmup) rounds.push_back(dt);
  }
  const double peak = peak_rss_mb();
  return {{"impl", "cpp"},
          {"extra_views", model::to_string(cfg.extra_views)},
          {"images_encoded", cfg.extra_views == model::ExtraViews::kAll    ? 7
                             : cfg.extra_views == model::ExtraViews::kNone ? 2
                                                                           : 3},
          {"vlm_tokens", cfg.vlm_length()},
          {"parameters", model::count_parameters(cfg)},
          {"threads", a.threads},
          {"batch", a.batch},
          {"euler_steps", cfg.flow.steps},
          {"build_s", build_s},
          {"rounds_s", rounds},
          {"median_s", median(rounds)},
          {"rss_start_mb", rss_start},
          {"rss_after_build_mb", rss_built},
          {"peak_rss_after_build_mb", peak_built},
          {"peak_rss_mb", peak},
          {"inference_increment_mb", peak - rss_built}};
}

Json loader(const Args& a) {
  std::vector<double> rates;
  std::size_t samples = 0;
  for (int e = 0; e < a.epochs + 1; ++e) {  // the first pass warms the page cache
    dmoe::shards::LoaderOptions o = dmoe::shards::Loader::for_split(a.shards, "train");
    o.batch_size = a.batch;
    o.drop_last = true;
    o.stream.workers = a.workers;
    o.stream.width = o.stream.height = a.image_size;
    dmoe::shards::Loader l(o);
    l.set_epoch(static_cast<std::uint64_t>(e));
    samples = 0;
    const auto t0 = Clock::now();
    while (auto bt = l.next()) samples += static_cast<std::size_t>(bt->size());
    if (e > 0) rates.push_back(static_cast<double>(samples) / seconds_since(t0));
  }
  return {{"image_size", a.image_size},    {"batch", a.batch},
          {"workers", a.workers},          {"samples", samples},
          {"rounds_samples_per_s", rates}, {"samples_per_s", median(rates)}};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    torch::set_num_threads(a.threads);
    Json j;
    if (a.mode == "train")
      j = train(a);
    else if (a.mode == "infer")
      j = infer(a);
    else if (a.mode == "loader")
      j = loader(a);
    else
      throw std::runtime_error("unknown mode " + a.mode);
    std::cout << dmoe::dump_json(j, false) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "model_bench: " << e.what() << "\n";
    return 1;
  }
}
