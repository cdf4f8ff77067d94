#include "dmoe/eval_model/open_loop.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <torch/torch.h>

#include <ATen/CPUGeneratorImpl.h>
#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <thread>
#include <unordered_map>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/random.h"
#include "dmoe/eval_model/classification.h"
#include "dmoe/eval_model/collision.h"
#include "dmoe/eval_model/model_checkpoint.h"
#include "dmoe/eval_model/report.h"
#include "dmoe/loader/loader.h"
#include "dmoe/model/trajectory_metrics.h"
#include "dmoe/model/validation.h"
#include "dmoe/shards/manifest.h"
#include "dmoe/shards/sample.h"
#include "dmoe/train/recipe.h"

namespace dmoe::eval_model {
namespace fs = std::filesystem;

void OpenLoopOptions::validate() const {
  if (checkpoint.empty()) throw Error(ExitCode::kUsage, "", "CKPT", "a checkpoint or run folder is required");
  if (shards.empty()) throw Error(ExitCode::kUsage, "", "--shards", "a shard folder is required");
  if (out.empty()) throw Error(ExitCode::kUsage, "", "--out", "an output folder is required");
  if (split.empty()) throw Error(ExitCode::kUsage, "", "--split", "must name a split");
  if (batch < 0 || batch > 4096)
    throw Error(ExitCode::kUsage, "", "--batch", "must be in 0..4096 (0: the run's)");
  if (threads < 0) throw Error(ExitCode::kUsage, "", "--threads", "must be >= 0");
  if (euler_steps < 0 || euler_steps > 1000)
    throw Error(ExitCode::kUsage, "", "--euler-steps", "must be in 0..1000 (0: the model config's)");
  if (pictures < 0 || pictures > 100) throw Error(ExitCode::kUsage, "", "--pictures", "must be in 0..100");
  if (limit < 0) throw Error(ExitCode::kUsage, "", "--limit", "must be >= 0 (0: all samples)");
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kReportSeconds[] = {1, 2, 3};   // L2 / collision horizons (§6.1; 3 s needs H > 30)
constexpr std::uint64_t kPictureStream = 0x9c7;  // the report's frame picks
constexpr const char* kCameraClasses[] = {"FL", "FR", "B", "BL", "BR"};  // camera_id 0..4 (§2.1)

struct SampleMeta {
  std::string scenario = "unknown";
  double half_length = 0, half_width = 0;
};

// meta.json of every sample of the split (one pass, images skipped).
std::unordered_map<std::string, SampleMeta> read_metas(const std::vector<fs::path>& shards) {
  std::unordered_map<std::string, SampleMeta> out;
  for (const fs::path& p : shards) {
    shards::SampleReader reader(p);
    shards::RawSample raw;
    while (reader.next(raw, false)) {
      const std::string& text = raw[shards::Member::kMeta];
      Json m;
      try {
        m = Json::parse(text);
      } catch (const Json::exception& e) {
        throw Error(ExitCode::kDataErr, p.string(), raw.key + ".meta.json", e.what());
      }
      SampleMeta s;
      if (m.contains("scenario") && m["scenario"].is_string()) s.scenario = m["scenario"].get<std::string>();
      const Json& ext = m.contains("ego_extent") ? m["ego_extent"] : Json();
      if (!ext.is_array() || ext.size() < 2 || !ext[0].is_number() || !ext[1].is_number())
        throw Error(ExitCode::kDataErr, p.string(), raw.key + ".meta.json: ego_extent",
                    "missing or not [x, y, z] half sizes");
      s.half_length = ext[0].get<double>();
      s.half_width = ext[1].get<double>();
      out[raw.key] = s;
    }
  }
  return out;
}

struct Row {
  std::string key, scenario;
  int cam_gt = -1, view = -1, skill_gt = -1, skill_pred = -1;
  double ade = 0, fde = 0;
  bool collides = false;
  std::vector<float> pred, truth;  // metres (or normalized without stats)
  std::vector<bool> hits;
  double half_length = 0, half_width = 0;
};

struct Group {
  explicit Group(int h) : metrics(h) {}
  model::TrajectoryMetrics metrics;
  std::int64_t collided = 0;
};

Json opt(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }
std::string seconds_key(double s) { return fmt::format("{}s", static_cast<int>(s)); }

Json group_json(const Group& g) {
  const auto& m = g.metrics;
  return {{"samples", m.samples()},
          {"ade", m.ade()},
          {"fde", m.fde()},
          {"l2_1s", opt(m.l2_at_seconds(1))},
          {"l2_2s", opt(m.l2_at_seconds(2))},
          {"l2_1s_avg", opt(m.l2_avg_seconds(1))},
          {"l2_2s_avg", opt(m.l2_avg_seconds(2))},
          {"collision_rate",
           m.samples() > 0 ? static_cast<double>(g.collided) / static_cast<double>(m.samples()) : 0.0}};
}

Json trajectory_json(const model::TrajectoryMetrics& m, bool metres, double fm) {
  Json l2 = {{"uniad", Json::object()}, {"vad", Json::object()}};
  for (const double s : kReportSeconds) {
    l2["uniad"][seconds_key(s)] = opt(m.l2_at_seconds(s));
    l2["vad"][seconds_key(s)] = opt(m.l2_avg_seconds(s));
  }
  Json acc = Json::object();
  for (std::size_t k = 0; k < model::kAccuracyThresholds.size(); ++k)
    acc[fmt::format("{}", model::kAccuracyThresholds[k])] = opt(m.accuracy(k));
  return {{"units", metres ? "m" : "normalized"},
          {"ade", m.ade()},
          {"fde", m.fde()},
          {"fm", fm},
          {"l1", m.l1()},
          {"l2_mse", m.mse()},
          {"l2", l2},
          {"acc_thres", acc},
          {"per_step_l2", m.per_step()}};
}

double percentile(std::vector<double> v, double q) {  // linear interpolation (numpy's default)
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is KiB on Linux
}

// The frames to draw: `n` drawn by the seed, then the `n` worst by FDE not drawn yet (ties by key).
std::vector<std::pair<std::size_t, std::string>> pick_frames(const std::vector<Row>& rows, int n,
                                                             std::uint64_t seed) {
  std::vector<std::pair<std::size_t, std::string>> out;
  if (n <= 0 || rows.empty()) return out;
  std::vector<std::size_t> idx(rows.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  SplitMix64 rng(train::stream_seed(seed, kPictureStream, 0, 0));
  rng.shuffle(idx);
  std::set<std::size_t> taken;
  for (std::size_t i = 0; i < idx.size() && static_cast<int>(taken.size()) < n; ++i) {
    taken.insert(idx[i]);
    out.emplace_back(idx[i], "seeded sample");
  }
  std::vector<std::size_t> worst(rows.size());
  for (std::size_t i = 0; i < worst.size(); ++i) worst[i] = i;
  std::stable_sort(worst.begin(), worst.end(), [&](std::size_t a, std::size_t b) {
    return rows[a].fde != rows[b].fde ? rows[a].fde > rows[b].fde : rows[a].key < rows[b].key;
  });
  int rank = 0, added = 0;
  for (std::size_t i : worst) {
    if (added >= n) break;
    ++rank;
    if (taken.insert(i).second) {
      out.emplace_back(i, fmt::format("worst FDE #{}", rank));
      ++added;
    }
  }
  return out;
}

}  // namespace

OpenLoopResult run_open_loop(const OpenLoopOptions& o) {
  o.validate();
  const auto wall0 = Clock::now();
  ModelCheckpoint ck = load_model_checkpoint(o.checkpoint);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec || !fs::is_directory(o.out))
    throw Error(ExitCode::kCantCreate, o.out.string(), "--out", "cannot create the output folder");
  const model::ModelConfig& cfg = ck.config;
  const Json& recipe = ck.run_config.contains("recipe") ? ck.run_config["recipe"] : Json::object();
  const Json& data = recipe.contains("data") ? recipe["data"] : Json::object();
  const int batch = o.batch > 0 ? o.batch : data.value("micro_batch", 8);
  const std::uint64_t seed = o.seed ? *o.seed : recipe.value("seed", std::uint64_t{42});
  const int workers = std::max(1, data.value("workers", 2));
  const int threads =
      o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(threads);
  const int steps = o.euler_steps > 0 ? o.euler_steps : cfg.flow.steps;

  // The shards: horizon and skill scheme must be the run's.
  const shards::Manifest manifest = shards::Manifest::load(o.shards);
  const std::string mpath = (o.shards / shards::kManifestFile).string();
  if (manifest.horizon() != cfg.horizon)
    throw Error(ExitCode::kDataErr, mpath, "horizon",
                fmt::format("the shards hold {}-step trajectories, the model predicts {}", manifest.horizon(),
                            cfg.horizon));
  int column = -1;
  std::vector<std::string> classes;
  for (std::size_t k = 0; k < manifest.schemes().size(); ++k)
    if (manifest.schemes()[k].name == ck.skill_scheme) {
      column = static_cast<int>(k);
      classes = manifest.schemes()[k].classes;
    }
  if (cfg.has_moe() && column < 0)
    throw Error(ExitCode::kDataErr, mpath, "schemes",
                "the shards hold no skill scheme '" + ck.skill_scheme + "'");
  if (cfg.has_moe() && static_cast<int>(classes.size()) != cfg.action_moe.skill_experts)
    throw Error(ExitCode::kDataErr, mpath, "schemes",
                fmt::format("scheme '{}' has {} classes, the model {} skill experts", ck.skill_scheme,
                            classes.size(), cfg.action_moe.skill_experts));
  const std::vector<fs::path> shard_files = manifest.shard_paths(o.split);
  if (shard_files.empty())
    throw Error(ExitCode::kNoInput, mpath, "--split", "the shards have no '" + o.split + "' split");
  Json warnings = Json::array();
  if (cfg.horizon != 20) {
    const std::string w = fmt::format(
        "horizon {} (the upstream open-loop evaluation needs models trained with H = 20, "
        "drivemoe-implementation.md §6.1); L2 and collisions are reported only where the horizon reaches",
        cfg.horizon);
    spdlog::warn("{}", w);
    warnings.push_back(w);
  }
  const auto metas = read_metas(shard_files);

  // The trainer's validation stream: no shuffle, no augmentation, its decode threads.
  shards::LoaderOptions lo = shards::Loader::for_split(o.shards, o.split);
  const bool metres = lo.stats.has_value();
  const TrajectoryScale scale = trajectory_scale(o.shards / "stats.json");
  lo.batch_size = batch;
  lo.drop_last = false;
  lo.with_boxes = true;
  lo.stream.workers = workers;
  lo.stream.shuffle_buffer = 0;
  lo.stream.shuffle_shards = false;
  lo.stream.width = lo.stream.height = cfg.image_size;
  lo.stream.augment = false;
  shards::Loader loader(std::move(lo));
  loader.set_epoch(0);
  at::Generator gen =
      at::detail::createCPUGenerator(train::stream_seed(seed, train::kValidationStream, 0, 0));
  model::SampleOptions so;
  so.steps = steps;

  const int H = cfg.horizon;
  model::TrajectoryMetrics all(H);
  std::map<std::string, Group> by_skill, by_scenario;
  std::vector<Row> rows;
  std::vector<double> latency;  // seconds per sample
  std::vector<std::int64_t> collide_step(static_cast<std::size_t>(H), 0),
      gt_collide_step(static_cast<std::size_t>(H), 0);
  std::int64_t collided = 0, gt_collided = 0, with_boxes = 0;
  double fm_sum = 0;
  std::int64_t batches = 0;
  int experts = 0;
  std::vector<std::vector<double>> load;  // [GT class][expert]
  std::vector<double> load_all;
  std::vector<std::int64_t> load_rows;
  torch::NoGradGuard ng;
  while (auto b = loader.next()) {
    std::int64_t B = b->size();
    if (o.limit > 0) B = std::min<std::int64_t>(B, o.limit - static_cast<std::int64_t>(rows.size()));
    if (B <= 0) break;
    const auto cut = [&](const torch::Tensor& t) { return t.defined() ? t.narrow(0, 0, B) : t; };
    const torch::Tensor skill =
        column >= 0 ? cut(b->skill_id).select(1, column).contiguous() : torch::full({B}, -1, torch::kInt64);
    model::Inputs in{cut(b->images), cut(b->state), cut(b->nav), cut(b->camera_id), skill};
    const torch::Tensor traj = cut(b->traj);
    const model::ValidationStep v = model::validation_step(ck.net, in, traj, gen, so);
    fm_sum += v.fm;
    ++batches;
    const model::SampleOutput& s = v.sample;
    torch::Tensor pred = s.traj.contiguous(), truth = traj.contiguous();
    torch::Tensor pred_m = pred, truth_m = truth;
    if (scale.defined()) {
      pred_m = model::denormalize(pred, scale.lo, scale.hi).contiguous();
      truth_m = model::denormalize(truth, scale.lo, scale.hi).contiguous();
    }
    const torch::Tensor boxes =
        b->boxes.defined() && b->boxes.numel() > 0 ? cut(b->boxes).contiguous() : torch::Tensor();
    const std::size_t box_count = boxes.defined() ? static_cast<std::size_t>(boxes.size(1)) : 0;
    const torch::Tensor view = s.view.defined() ? s.view.contiguous() : torch::Tensor();
    const torch::Tensor skill_pred =
        s.skill_logits.defined() ? s.skill_logits.argmax(-1).contiguous() : torch::Tensor();
    torch::Tensor chosen;  // [B, decisions * k] expert ids of the last Euler step
    if (s.experts.defined()) {
      chosen = s.experts.reshape({B, -1}).contiguous();
      experts = cfg.action_moe.skill_experts;
      if (load.empty()) {
        load.assign(classes.size(), std::vector<double>(static_cast<std::size_t>(experts), 0.0));
        load_all.assign(static_cast<std::size_t>(experts), 0.0);
        load_rows.assign(classes.size(), 0);
      }
    }
    const auto n2 = static_cast<std::size_t>(2 * H);
    for (std::int64_t r = 0; r < B; ++r) {
      Row row;
      row.key = b->keys[static_cast<std::size_t>(r)];
      const auto it = metas.find(row.key);
      if (it == metas.end())
        throw Error(ExitCode::kDataErr, mpath, row.key, "a sample the metadata pass did not see");
      row.scenario = it->second.scenario;
      row.half_length = it->second.half_length;
      row.half_width = it->second.half_width;
      const float* pm = pred_m.data_ptr<float>() + r * 2 * H;
      const float* tm = truth_m.data_ptr<float>() + r * 2 * H;
      row.pred.assign(pm, pm + n2);
      row.truth.assign(tm, tm + n2);
      const std::span<const float> pn(pred.data_ptr<float>() + r * 2 * H, n2),
          tn(truth.data_ptr<float>() + r * 2 * H, n2);
      const std::vector<double> d = model::step_distances(row.pred, row.truth);
      row.ade = model::average_displacement(d);
      row.fde = model::final_displacement(d);
      row.cam_gt = static_cast<int>(in.camera_id[r].item<std::int64_t>());
      if (view.defined()) row.view = static_cast<int>(view[r].item<std::int64_t>());
      row.skill_gt = static_cast<int>(skill[r].item<std::int64_t>());
      if (skill_pred.defined()) row.skill_pred = static_cast<int>(skill_pred[r].item<std::int64_t>());
      const std::span<const float> bx =
          box_count ? std::span<const float>(
                          boxes.data_ptr<float>() + r * static_cast<std::int64_t>(box_count) * H * 6,
                          box_count * static_cast<std::size_t>(H) * kBoxFields)
                    : std::span<const float>();
      row.hits = collisions_along(row.pred, row.half_length, row.half_width, bx, box_count);
      const std::vector<bool> gt_hits =
          collisions_along(row.truth, row.half_length, row.half_width, bx, box_count);
      with_boxes += box_count > 0;
      bool gt_any = false;
      for (int h = 0; h < H; ++h) {
        collide_step[static_cast<std::size_t>(h)] += row.hits[static_cast<std::size_t>(h)];
        gt_collide_step[static_cast<std::size_t>(h)] += gt_hits[static_cast<std::size_t>(h)];
        row.collides = row.collides || row.hits[static_cast<std::size_t>(h)];
        gt_any = gt_any || gt_hits[static_cast<std::size_t>(h)];
      }
      collided += row.collides;
      gt_collided += gt_any;
      all.add(row.pred, row.truth, pn, tn);
      const std::string skill_name = row.skill_gt >= 0 && row.skill_gt < static_cast<int>(classes.size())
                                         ? classes[static_cast<std::size_t>(row.skill_gt)]
                                         : "unlabelled";
      for (auto* g : {&by_skill.try_emplace(skill_name, H).first->second,
                      &by_scenario.try_emplace(row.scenario, H).first->second}) {
        g->metrics.add(row.pred, row.truth, pn, tn);
        g->collided += row.collides;
      }
      if (chosen.defined()) {
        const std::int64_t* e = chosen.data_ptr<std::int64_t>() + r * chosen.size(1);
        const double decisions = static_cast<double>(chosen.size(1)) /
                                 static_cast<double>(std::max<std::int64_t>(s.experts.size(-1), 1));
        std::vector<double> share(static_cast<std::size_t>(experts), 0.0);
        for (std::int64_t j = 0; j < chosen.size(1); ++j)
          share[static_cast<std::size_t>(e[j])] += 1.0 / decisions;
        for (int k = 0; k < experts; ++k)
          load_all[static_cast<std::size_t>(k)] += share[static_cast<std::size_t>(k)];
        if (row.skill_gt >= 0 && row.skill_gt < static_cast<int>(classes.size())) {
          ++load_rows[static_cast<std::size_t>(row.skill_gt)];
          for (int k = 0; k < experts; ++k)
            load[static_cast<std::size_t>(row.skill_gt)][static_cast<std::size_t>(k)] +=
                share[static_cast<std::size_t>(k)];
        }
      }
      latency.push_back(v.sample_seconds / static_cast<double>(B));
      rows.push_back(std::move(row));
    }
    if (o.limit > 0 && static_cast<std::int64_t>(rows.size()) >= o.limit) break;
  }
  if (rows.empty())
    throw Error(ExitCode::kDataErr, mpath, "--split", "the split '" + o.split + "' has no samples");
  const auto N = static_cast<std::int64_t>(rows.size());
  const auto rate = [&](std::int64_t k) { return static_cast<double>(k) / static_cast<double>(N); };

  // Collision figures: any step, each step, at 1/2/3 s (that step) and within (any step up to it).
  Json per_step = Json::array(), at = Json::object(), within = Json::object();
  for (int h = 0; h < H; ++h) per_step.push_back(rate(collide_step[static_cast<std::size_t>(h)]));
  for (const double sec : kReportSeconds) {
    const int i = model::horizon_index(sec, H);
    at[seconds_key(sec)] = i < 0 ? Json(nullptr) : Json(rate(collide_step[static_cast<std::size_t>(i)]));
    if (i < 0) {
      within[seconds_key(sec)] = nullptr;
      continue;
    }
    std::int64_t any = 0;
    for (const Row& r : rows)
      any += std::any_of(r.hits.begin(), r.hits.begin() + i + 1, [](bool x) { return x; });
    within[seconds_key(sec)] = rate(any);
  }
  Json gt_per_step = Json::array();
  for (int h = 0; h < H; ++h) gt_per_step.push_back(rate(gt_collide_step[static_cast<std::size_t>(h)]));
  const Json collision = {{"rate", rate(collided)},
                          {"at", at},
                          {"within", within},
                          {"per_step", per_step},
                          {"gt_rate", rate(gt_collided)},
                          {"gt_per_step", gt_per_step},
                          {"samples_with_boxes", with_boxes},
                          {"ego_box", "meta.json ego_extent"}};

  // Routers.
  std::vector<int> cam_gt, cam_pred, sk_gt, sk_pred;
  for (const Row& r : rows) {
    cam_gt.push_back(r.cam_gt);
    cam_pred.push_back(r.view);
    sk_gt.push_back(r.skill_gt);
    sk_pred.push_back(r.skill_pred);
  }
  Json routers = Json::object();
  routers["camera"] = cfg.has_camera_router()
                          ? to_json(classification_report(
                                cam_gt, cam_pred, {std::begin(kCameraClasses), std::end(kCameraClasses)}))
                          : Json(nullptr);
  routers["skill"] = cfg.has_moe() ? to_json(classification_report(sk_gt, sk_pred, classes)) : Json(nullptr);
  if (!load.empty()) {
    Json per = Json::object();
    for (std::size_t c = 0; c < classes.size(); ++c) {
      Json row = Json::array();
      for (double v : load[c]) row.push_back(load_rows[c] > 0 ? v / static_cast<double>(load_rows[c]) : 0.0);
      per[classes[c]] = row;
    }
    Json overall = Json::array();
    for (double v : load_all) overall.push_back(v / static_cast<double>(N));
    routers["expert_load"] = {{"experts", experts},
                              {"top_k", cfg.action_moe.top_k},
                              {"routing", model::to_string(cfg.action_moe.routing)},
                              {"overall", overall},
                              {"per_class", per},
                              {"class_samples", load_rows}};
  } else {
    routers["expert_load"] = nullptr;
  }
  Json bd = {{"skill", Json::object()}, {"scenario", Json::object()}};
  for (const auto& [k, g] : by_skill) bd["skill"][k] = group_json(g);
  for (const auto& [k, g] : by_scenario) bd["scenario"][k] = group_json(g);

  Json config = {
      {"shards", fs::absolute(o.shards).lexically_normal().string()},
      {"split", o.split},
      {"batch", batch},
      {"seed", seed},
      {"euler_steps", steps},
      {"limit", o.limit},
      {"pictures", o.pictures},
      {"decode_workers", workers},
      {"horizon", H},
      {"dt", model::kWaypointDt},
      {"image_size", cfg.image_size},
      {"stats", metres ? (fs::absolute(o.shards) / "stats.json").lexically_normal().string() : ""},
      {"shards_config_hash", manifest.json().value("config_hash", "")},
      {"noise", "trainer validation protocol: stream_seed(seed, 0x7a1, 0, 0), per batch FM noise then x0"}};
  Json report = {
      {"format", "dmoe-open-loop-v1"},
      {"checkpoint", ck.info_json()},
      {"config", config},
      {"model",
       {{"parameters", model::count_parameters(cfg)},
        {"extra_views", model::to_string(cfg.extra_views)},
        {"routing", model::to_string(cfg.action_moe.routing)},
        {"model_config", ck.run_config["model"]}}},
      {"samples", N},
      {"warnings", warnings},
      {"trajectory",
       trajectory_json(all, metres, fm_sum / static_cast<double>(std::max<std::int64_t>(batches, 1)))},
      {"collision", collision},
      {"routers", routers},
      {"breakdowns", bd}};
  double lat_sum = 0;
  for (double x : latency) lat_sum += x;
  report["timing"] = {{"latency_ms",
                       {{"mean", 1e3 * lat_sum / static_cast<double>(latency.size())},
                        {"p50", 1e3 * percentile(latency, 0.5)},
                        {"p95", 1e3 * percentile(latency, 0.95)}}},
                      {"latency_definition", "model sample() wall time of a batch / its rows"},
                      {"threads", threads},
                      {"peak_rss_mib", peak_rss_mib()},
                      {"wall_s", std::chrono::duration<double>(Clock::now() - wall0).count()}};

  // Pictures: one more pass over the split for the chosen frames' images and boxes.
  std::vector<FramePicture> frames;
  const auto picks = pick_frames(rows, o.pictures, seed);
  std::unordered_map<std::string, std::size_t> wanted;
  for (std::size_t i = 0; i < picks.size(); ++i) wanted[rows[picks[i].first].key] = i;
  frames.resize(picks.size());
  if (!wanted.empty()) {
    shards::StreamOptions none;
    none.images = shards::ImageOutput::kNone;
    for (const fs::path& p : shard_files) {
      shards::SampleReader reader(p);
      shards::RawSample raw;
      while (reader.next(raw, true)) {
        const auto w = wanted.find(raw.key);
        if (w == wanted.end()) continue;
        const Row& row = rows[picks[w->second].first];
        shards::StreamSample ss;
        shards::decode_sample(raw, none, 0, ss, p.string());
        FramePicture& f = frames[w->second];
        f.key = row.key;
        f.why = picks[w->second].second;
        f.horizon = H;
        f.pred = row.pred;
        f.truth = row.truth;
        f.boxes = ss.boxes;
        f.box_count = ss.box_count;
        f.ego_half_length = row.half_length;
        f.ego_half_width = row.half_width;
        f.collisions = row.hits;
        f.front_jpeg = raw[shards::Member::kFront];
        for (std::size_t c = 0; c < 5; ++c) f.candidate_jpegs[c] = raw[shards::kViews[2 + c]];
        f.view = row.view;
        f.gt_view = row.cam_gt;
        f.facts = {
            {"ade", row.ade},
            {"fde", row.fde},
            {"collides", row.collides},
            {"scenario", row.scenario},
            {"view", row.view >= 0 ? Json(kCameraClasses[row.view]) : Json(nullptr)},
            {"view_label", kCameraClasses[std::clamp(row.cam_gt, 0, 4)]},
            {"skill",
             row.skill_gt >= 0 ? Json(classes[static_cast<std::size_t>(row.skill_gt)]) : Json(nullptr)},
            {"skill_pred",
             row.skill_pred >= 0 ? Json(classes[static_cast<std::size_t>(row.skill_pred)]) : Json(nullptr)}};
      }
    }
  }
  Json pics = Json::array();
  for (const FramePicture& f : frames) pics.push_back({{"key", f.key}, {"why", f.why}});
  report["pictures"] = pics;

  const fs::path json_path = o.out / "open_loop.json", html_path = o.out / "report.html";
  write_file_atomic(json_path, dump_json(report) + "\n");
  write_file_atomic(html_path, open_loop_html(report, frames));

  OpenLoopResult res;
  res.table = open_loop_table(report);
  const Json& t = report["trajectory"];
  res.summary = {{"out", o.out.string()},
                 {"open_loop", json_path.string()},
                 {"report", html_path.string()},
                 {"checkpoint", ck.info.dir.string()},
                 {"samples", N},
                 {"units", t["units"]},
                 {"ade", t["ade"]},
                 {"fde", t["fde"]},
                 {"l2", t["l2"]},
                 {"collision_rate", collision["rate"]},
                 {"cam_acc", routers["camera"].is_object() ? routers["camera"]["accuracy"] : Json(nullptr)},
                 {"skill_acc", routers["skill"].is_object() ? routers["skill"]["accuracy"] : Json(nullptr)},
                 {"latency_ms", report["timing"]["latency_ms"]["mean"]}};
  res.report = std::move(report);
  return res;
}

}  // namespace dmoe::eval_model
