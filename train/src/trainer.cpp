#include "dmoe/train/trainer.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <ATen/CPUGeneratorImpl.h>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/model/drivemoe.h"
#include "dmoe/model/losses.h"
#include "dmoe/model/trajectory_metrics.h"
#include "dmoe/model/validation.h"
#include "dmoe/model/weights.h"
#include "dmoe/shards/manifest.h"
#include "dmoe/train/checkpoint.h"
#include "dmoe/train/data_parallel.h"
#include "dmoe/train/metrics.h"
#include "dmoe/train/recipe.h"
#include "dmoe/train/schedule.h"
#include "dmoe/train/train_data.h"

namespace dmoe::train {
namespace fs = std::filesystem;

void TrainJob::validate() const {
  if (recipe.empty()) throw Error(ExitCode::kUsage, "", "CONFIG", "a recipe file is required");
  if (shards.empty()) throw Error(ExitCode::kUsage, "", "--shards", "a shard folder is required");
  if (out.empty()) throw Error(ExitCode::kUsage, "", "--out", "a run folder is required");
}

namespace {

using Clock = std::chrono::steady_clock;

// The VLM side of the two optimizers (§5.5): SigLIP, projector, prompt, camera
// router, view embeddings, the Gemma VLM; everything else is the action side.
bool vlm_side(const std::string& n) {
  for (const char* p : {"vision_tower.", "multi_modal_projector.", "prompt_embeddings", "camera_router.",
                        "view_embeddings.", "joint_model.mixtures.vlm."})
    if (n.rfind(p, 0) == 0) return true;
  return false;
}

model::ViewMode view_mode_of(const std::string& s) {
  if (s == "gumbel") return model::ViewMode::kGumbel;
  if (s == "argmax") return model::ViewMode::kArgmax;
  return model::ViewMode::kGroundTruth;
}

torch::Tensor generator_state(at::Generator& g) {
  std::lock_guard<std::mutex> lock(g.mutex());
  return g.get_state().clone();
}
void set_generator_state(at::Generator& g, const torch::Tensor& t) {
  std::lock_guard<std::mutex> lock(g.mutex());
  g.set_state(t);
}

model::Noise slice_noise(const model::Noise& n, int64_t row, int64_t count) {
  const auto cut = [&](const torch::Tensor& t) { return t.defined() ? t.narrow(0, row, count) : t; };
  return {cut(n.x0), cut(n.t), cut(n.gumbel), cut(n.router_noise)};
}

struct Setup {
  Recipe recipe;
  model::ModelConfig mcfg;
  ShardFacts facts;
  LaunchEnv env;
  int accum = 1;
  std::string recipe_hash, model_hash;
  Json config;
};

Setup prepare(const TrainJob& job) {
  Setup s;
  s.recipe = load_recipe(job.recipe, job.sets);
  s.env = read_launch_env();
  s.facts = read_shard_facts(job.shards, s.recipe.skill_scheme);
  s.mcfg = model::load_model_config(s.recipe.model_config, s.recipe.model_overrides);
  const std::string manifest = (job.shards / shards::kManifestFile).string();
  if (s.mcfg.horizon != s.facts.horizon)
    throw Error(
        ExitCode::kDataErr, manifest, "horizon",
        "the shards hold " + std::to_string(s.facts.horizon) + "-step trajectories but the model config (" +
            s.recipe.model_config.string() + ") has horizon " + std::to_string(s.mcfg.horizon) +
            "; use --set model.horizon=" + std::to_string(s.facts.horizon) + " or shards of that horizon");
  // K = the class count of the chosen skill scheme (issue 16).
  s.mcfg.action_moe.skill_experts = static_cast<int>(s.facts.classes.size());
  if (s.mcfg.action_moe.top_k > s.mcfg.action_moe.skill_experts)
    s.mcfg.action_moe.top_k = s.mcfg.action_moe.skill_experts;
  s.mcfg.validate();
  const int per_step = s.recipe.data.micro_batch * s.env.world_size;
  if (s.recipe.data.global_batch % per_step != 0)
    throw Error(ExitCode::kConfig, s.recipe.source.string(), "data.global_batch",
                std::to_string(s.recipe.data.global_batch) +
                    " is not a multiple of micro_batch x world size = " + std::to_string(per_step));
  s.accum = s.recipe.data.global_batch / per_step;
  s.recipe_hash = recipe_hash(s.recipe);
  s.model_hash = model::config_hash(s.mcfg);
  s.config = {{"recipe", recipe_json(s.recipe)},
              {"recipe_hash", s.recipe_hash},
              {"model", model::to_json(s.mcfg)},
              {"model_config_hash", s.model_hash},
              {"shards", fs::absolute(job.shards).string()},
              {"skill_classes", s.facts.classes},
              {"world_size", s.env.world_size},
              {"accumulation", s.accum}};
  return s;
}

// RUN must be new, empty, or (with --resume) a run of the same config.
void prepare_run_dir(const TrainJob& job, const Setup& s) {
  const fs::path cfg = job.out / "config.json";
  if (job.resume) {
    if (!fs::is_regular_file(cfg))
      throw Error(ExitCode::kNoInput, cfg.string(), "", "--resume: no training run in " + job.out.string());
    const Json old = Json::parse(read_file(cfg, 1 << 24));
    for (const char* k : {"recipe_hash", "model_config_hash"})
      if (old.value(k, "") != s.config[k].get<std::string>())
        throw Error(ExitCode::kConfig, cfg.string(), k,
                    "the run was started with another configuration; resume with the same recipe and --set "
                    "options, or start a new run");
    return;
  }
  if (fs::exists(job.out)) {
    if (!fs::is_directory(job.out))
      throw Error(ExitCode::kCantCreate, job.out.string(), "--out", "exists and is not a folder");
    if (fs::exists(cfg))
      throw Error(ExitCode::kCantCreate, job.out.string(), "--out",
                  "holds a training run; pass --resume to continue it or choose another --out");
    if (!fs::is_empty(job.out))
      throw Error(ExitCode::kCantCreate, job.out.string(), "--out",
                  "holds files that are not a dmoe training run; choose an empty or new folder");
  }
  fs::create_directories(job.out);
  write_file_atomic(cfg, dump_json(s.config));
}

struct Window {  // metrics summed over the steps since the last log line
  double loss = 0, fm = 0, cam = 0, act = 0, grad_norm = 0;
  double cam_ok = 0, cam_n = 0, skill_ok = 0, skill_n = 0;
  double samples = 0;
  int steps = 0;
  std::vector<double> load;
  Clock::time_point t0 = Clock::now();
};

class StageRunner {
 public:
  StageRunner(const TrainJob& job, const Setup& s, DataParallel& dp, model::DriveMoE& net, MetricsLog* log,
              Progress* progress)
      : job_(job), s_(s), dp_(dp), net_(net), log_(log), progress_(progress) {}

  // Runs stage `si` from its start or from `resume` (a checkpoint of this stage).
  Json run(std::size_t si, const std::optional<fs::path>& resume, std::int64_t& global_step);

 private:
  void init_weights(const StageConfig& st, std::size_t si);
  void build_optimizers(const StageConfig& st);
  void micro_step(const StageConfig& st, TrainBatch& tb, const model::Noise& noise, Window& w);
  Json validate(const StageConfig& st);
  model::Metadata weight_metadata(const StageConfig& st, std::int64_t step) const;
  model::NamedTensors weights() const;

  const TrainJob& job_;
  const Setup& s_;
  DataParallel& dp_;
  model::DriveMoE& net_;
  MetricsLog* log_;
  Progress* progress_;
  std::vector<torch::Tensor> trainable_;
  std::vector<std::unique_ptr<torch::optim::AdamW>> opts_;
  std::vector<OptimizerSlot> slots_;
  std::vector<CosineSchedule> schedules_;
  torch::Tensor camera_alpha_, skill_alpha_;
  std::unique_ptr<TrainData> val_;
  std::vector<std::vector<double>> usage_;  // [GT class][expert]
};

model::NamedTensors StageRunner::weights() const {
  model::NamedTensors w;
  for (const auto& p : net_->named_parameters()) w.emplace_back(p.key(), p.value().detach());
  return w;
}

model::Metadata StageRunner::weight_metadata(const StageConfig& st, std::int64_t step) const {
  return {{"dmoe_kind", "drivemoe-weights"},
          {"stage", st.name},
          {"view_mode", st.view_mode},
          {"teacher_force_skill", st.teacher_force_skill ? "true" : "false"},
          {"model_config_hash", s_.model_hash},
          {"recipe_hash", s_.recipe_hash},
          {"step", std::to_string(step)}};
}

void StageRunner::init_weights(const StageConfig& st, std::size_t si) {
  const std::string where = s_.recipe.source.string();
  if (st.init.empty()) return;  // the model's own init (first stage) or the previous stage's weights
  fs::path file;
  if (st.init.rfind("stage:", 0) == 0) {
    file = job_.out / "stages" / st.init.substr(6) / "model.safetensors";
    if (!fs::is_regular_file(file))
      throw Error(ExitCode::kNoInput, file.string(), "stages." + st.name + ".init",
                  "stage '" + st.init.substr(6) + "' has not finished in this run");
  } else {
    file = st.init;
    if (file.is_relative()) file = s_.recipe.source.parent_path() / file;
    if (fs::is_directory(file)) file /= "model.safetensors";
  }
  const model::SafetensorsFile f = model::SafetensorsFile::open(file);
  std::map<std::string, std::string> meta(f.metadata().begin(), f.metadata().end());
  const bool ours = meta.count("model_config_hash") > 0;
  const bool router_driven = st.view_mode == "gumbel" || !st.teacher_force_skill;
  if (ours && meta["model_config_hash"] != s_.model_hash)
    throw Error(ExitCode::kConfig, file.string(), "model_config_hash",
                "these weights are of another model config (" + meta["model_config_hash"].substr(0, 12) +
                    ", this run: " + s_.model_hash.substr(0, 12) +
                    "): another preset or --set model.* options");
  if (router_driven && si > 0 && (!ours || meta["view_mode"] != "ground_truth"))
    throw Error(
        ExitCode::kConfig, file.string(), ours ? "view_mode" : "dmoe_kind",
        "stage '" + st.name + "' is router-driven and starts from a teacher-forced (stage-1) checkpoint; " +
            (ours ? "this one is of stage '" + meta["stage"] + "' (view_mode " + meta["view_mode"] + ")"
                  : std::string("this file is not a dmoe checkpoint")));
  if (ours) {
    model::load_into(*net_, file);
    spdlog::info("stage {}: weights from {}", st.name, file.string());
  } else {
    const model::LoadReport r = model::load_pretrained(*net_, file);
    spdlog::info("stage {}: pretrained weights from {}: {} tensors loaded, {} missing, {} ignored", st.name,
                 file.string(), r.loaded.size(), r.missing.size(), r.ignored.size());
    if (r.loaded.empty())
      throw Error(ExitCode::kDataErr, file.string(), where, "no tensor of this file matches the model");
  }
}

void StageRunner::build_optimizers(const StageConfig& st) {
  trainable_.clear();
  opts_.clear();
  slots_.clear();
  schedules_.clear();
  std::vector<torch::Tensor> groups[2];
  std::vector<std::string> names[2];
  for (auto& p : net_->named_parameters()) {
    bool frozen = false;
    for (const std::string& pat : st.freeze) frozen = frozen || glob_match(pat, p.key());
    p.value().set_requires_grad(!frozen);
    if (frozen) continue;
    const int g = vlm_side(p.key()) ? 0 : 1;
    groups[g].push_back(p.value());
    names[g].push_back(p.key());
    trainable_.push_back(p.value());
  }
  const double lrs[2] = {st.vlm_lr, st.action_lr};
  const char* group_names[2] = {"vlm", "action"};
  for (int g = 0; g < 2; ++g) {
    if (groups[g].empty()) continue;
    torch::optim::AdamWOptions o(lrs[g]);
    o.weight_decay(st.weight_decay);
    opts_.push_back(std::make_unique<torch::optim::AdamW>(groups[g], o));
    slots_.push_back({group_names[g], opts_.back().get(), names[g]});
    CosineSchedule sc{lrs[g], st.min_lr, st.warmup, st.cycle};
    sc.validate();
    schedules_.push_back(sc);
  }
}

void StageRunner::micro_step(const StageConfig& st, TrainBatch& tb, const model::Noise& noise, Window& w) {
  const shards::Batch& b = tb.batch;
  const int64_t B = b.size();
  model::Inputs in{b.images, b.state, b.nav, b.camera_id, tb.skill_id};
  model::LossOptions lo;
  lo.view_mode = view_mode_of(st.view_mode);
  lo.teacher_force_skill = st.teacher_force_skill;
  lo.lambda_cam = st.lambda_cam;
  lo.lambda_act = st.lambda_act;
  lo.focal = st.loss == "focal";
  lo.gamma = st.gamma;
  lo.camera_alpha = camera_alpha_;
  lo.skill_alpha = skill_alpha_;
  model::LossOutput out = net_->loss(in, b.traj, noise, lo);
  (out.total / static_cast<double>(s_.accum)).backward();
  torch::NoGradGuard ng;
  w.loss += out.total.item<double>();
  w.fm += out.fm.item<double>();
  w.cam += out.cam.item<double>();
  w.act += out.act.item<double>();
  w.samples += static_cast<double>(B);
  if (out.cam_logits.defined()) {
    w.cam_ok += (out.cam_logits.argmax(-1) == b.camera_id).sum().item<double>();
    w.cam_n += static_cast<double>(B);
  }
  if (out.skill_logits.defined()) {
    const torch::Tensor lab = tb.skill_id >= 0;
    w.skill_ok += ((out.skill_logits.argmax(-1) == tb.skill_id) & lab).sum().item<double>();
    w.skill_n += lab.sum().item<double>();
  }
  if (out.expert_weights.defined()) {
    // the share of (sample or token) decisions that picked each expert
    torch::Tensor chosen = (out.expert_weights > 0).to(torch::kFloat64);
    const int64_t K = chosen.size(-1);
    chosen = chosen.reshape({B, -1, K}).mean(1);  // [B, K]
    if (w.load.empty()) w.load.assign(static_cast<std::size_t>(K), 0.0);
    const torch::Tensor per = chosen.sum(0);
    for (int64_t k = 0; k < K; ++k) w.load[static_cast<std::size_t>(k)] += per[k].item<double>();
    if (usage_.empty())
      usage_.assign(static_cast<std::size_t>(K), std::vector<double>(static_cast<std::size_t>(K), 0));
    for (int64_t r = 0; r < B; ++r) {
      const int64_t gt = tb.skill_id[r].item<int64_t>();
      if (gt < 0 || gt >= K) continue;
      for (int64_t k = 0; k < K; ++k)
        usage_[static_cast<std::size_t>(gt)][static_cast<std::size_t>(k)] += chosen[r][k].item<double>();
    }
  }
}

Json StageRunner::validate(const StageConfig& st) {
  if (!val_) return nullptr;
  torch::NoGradGuard ng;
  net_->eval();
  at::Generator gen = at::detail::createCPUGenerator(stream_seed(s_.recipe.seed, kValidationStream, 0, 0));
  val_->seek(0, 0);
  const std::int64_t n = std::min<std::int64_t>(s_.recipe.validate_batches, val_->batches_in_epoch(0));
  double fm = 0, cam_ok = 0, cam_n = 0, sk_ok = 0, sk_n = 0;
  // Open-loop metrics (drivemoe-implementation.md §6.1; model/trajectory_metrics.h): ADE,
  // FDE and L2 at 1 s / 2 s under both definitions (UniAD at the timestep, VAD the prefix mean).
  constexpr int kHorizonSeconds[] = {1, 2};
  model::TrajectoryMetrics metrics(s_.mcfg.horizon);
  const auto& stats = val_->stats();
  torch::Tensor lo, hi;
  if (stats) {
    lo = torch::tensor({stats->p1[static_cast<int>(shards::Feature::kFurX)],
                        stats->p1[static_cast<int>(shards::Feature::kFurY)]},
                       torch::kFloat32);
    hi = torch::tensor({stats->p99[static_cast<int>(shards::Feature::kFurX)],
                        stats->p99[static_cast<int>(shards::Feature::kFurY)]},
                       torch::kFloat32);
  }
  for (std::int64_t i = 0; i < n; ++i) {
    TrainBatch tb = val_->next();
    const shards::Batch& b = tb.batch;
    model::Inputs in{b.images, b.state, b.nav, b.camera_id, tb.skill_id};
    const model::ValidationStep v = model::validation_step(net_, in, b.traj, gen);
    fm += v.fm;
    const model::SampleOutput& s = v.sample;
    torch::Tensor pred = s.traj, truth = b.traj;
    if (stats) {
      pred = model::denormalize(pred, lo, hi);
      truth = model::denormalize(truth, lo, hi);
    }
    pred = pred.contiguous();
    truth = truth.contiguous();
    const auto row = static_cast<std::size_t>(pred.size(1) * pred.size(2));
    for (int64_t r = 0; r < pred.size(0); ++r)
      metrics.add({pred.data_ptr<float>() + r * static_cast<int64_t>(row), row},
                  {truth.data_ptr<float>() + r * static_cast<int64_t>(row), row});
    if (s.view.defined()) {
      cam_ok += (s.view == b.camera_id).sum().item<double>();
      cam_n += static_cast<double>(b.size());
    }
    if (s.skill_logits.defined()) {
      const torch::Tensor lab = tb.skill_id >= 0;
      sk_ok += ((s.skill_logits.argmax(-1) == tb.skill_id) & lab).sum().item<double>();
      sk_n += lab.sum().item<double>();
    }
  }
  net_->train();
  Json r = {{"kind", "val"},
            {"stage", st.name},
            {"fm", fm / static_cast<double>(std::max<std::int64_t>(n, 1))},
            {"ade", metrics.ade()},
            {"ade_units", stats ? "m" : "normalized"}};
  r["fde"] = metrics.fde();
  const auto opt = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
  for (const int sec : kHorizonSeconds) {
    const std::string key = "l2_" + std::to_string(sec) + "s";
    r[key] = opt(metrics.l2_at_seconds(sec));            // UniAD: at the timestep
    r[key + "_avg"] = opt(metrics.l2_avg_seconds(sec));  // VAD: prefix mean
  }
  r["cam_acc"] = cam_n > 0 ? Json(cam_ok / cam_n) : Json(nullptr);
  r["skill_acc"] = sk_n > 0 ? Json(sk_ok / sk_n) : Json(nullptr);
  return r;
}

Json StageRunner::run(std::size_t si, const std::optional<fs::path>& resume, std::int64_t& global_step) {
  const StageConfig& st = s_.recipe.stages[si];
  const bool main = dp_.rank() == 0;
  Json state;
  if (resume) {
    state = read_checkpoint_state(*resume);
    model::load_into(*net_, *resume / "model.safetensors");
  } else {
    init_weights(st, si);
  }
  {
    std::vector<torch::Tensor> all;
    for (auto& p : net_->parameters()) all.push_back(p);
    dp_.broadcast(all);
  }
  build_optimizers(st);
  camera_alpha_ = model::alpha_from_counts(s_.facts.camera_counts);
  skill_alpha_ = model::alpha_from_counts(s_.facts.skill_counts);
  usage_.clear();

  DataOptions d;
  d.dir = job_.shards;
  d.split = s_.recipe.data.train_split;
  d.scheme = s_.recipe.skill_scheme;
  d.micro_batch = s_.recipe.data.micro_batch;
  d.rank = dp_.rank();
  d.world_size = dp_.world_size();
  d.workers = s_.recipe.data.workers;
  d.shuffle_buffer = s_.recipe.data.shuffle_buffer;
  d.seed = stream_seed(s_.recipe.seed, si, 0, 0);
  d.image_size = s_.mcfg.image_size;
  d.augment = s_.recipe.data.augment;
  d.prefetch = s_.recipe.data.prefetch;
  TrainData train(d, s_.facts);
  val_.reset();
  const std::uint64_t val_samples =
      s_.recipe.data.val_split == "train" ? s_.facts.train_samples : s_.facts.val_samples;
  if (main && s_.recipe.validate_every > 0 && val_samples >= static_cast<std::uint64_t>(d.micro_batch)) {
    DataOptions v = d;
    v.split = s_.recipe.data.val_split;
    v.rank = 0;
    v.world_size = 1;
    v.shuffle = false;
    v.augment = false;
    v.prefetch = false;
    val_ = std::make_unique<TrainData>(v, s_.facts);
  } else if (main && s_.recipe.validate_every > 0) {
    spdlog::warn(
        "stage {}: the shards have no '{}' split (or fewer samples than a micro-batch): no validation",
        st.name, s_.recipe.data.val_split);
  }

  // the noise stream is the same on every rank (each takes its rows of the global batch)
  at::Generator gen = at::detail::createCPUGenerator(stream_seed(s_.recipe.seed, si, 0, 1));
  torch::manual_seed(stream_seed(s_.recipe.seed, si, dp_.rank() + 1, 2));
  std::int64_t stage_step = 0;
  double best_val = INFINITY;
  if (resume) {
    restore_optimizers(slots_, model::read_tensors(*resume / "optimizer.safetensors"),
                       (*resume / "optimizer.safetensors").string());
    for (auto& [k, t] : model::read_tensors(*resume / "rng.safetensors")) {
      if (k == "noise/rank" + std::to_string(dp_.rank())) set_generator_state(gen, t);
      if (k == "default/rank" + std::to_string(dp_.rank())) {
        at::Generator def = at::detail::getDefaultCPUGenerator();
        set_generator_state(def, t);
      }
    }
    if (state.value("world_size", 1) != dp_.world_size())
      throw Error(ExitCode::kConfig, (*resume / "state.json").string(), "world_size",
                  "the run was saved with " + std::to_string(state.value("world_size", 1)) +
                      " processes; resume it with as many (the data split and generators are per rank)");
    stage_step = state.at("stage_step").get<std::int64_t>();
    train.seek(state.at("data").at("epoch").get<std::uint64_t>(),
               state.at("data").at("index").get<std::int64_t>());
    if (state.contains("best_val_loss") && state["best_val_loss"].is_number())
      best_val = state["best_val_loss"].get<double>();
    spdlog::info("stage {}: resumed at step {} from {}", st.name, stage_step, resume->string());
  }
  const char* exit_hook = std::getenv("DMOE_TRAIN_EXIT_AFTER_STEP");  // tests: a kill -9 at a known step
  const std::int64_t exit_after = exit_hook ? std::atoll(exit_hook) : -1;

  Window w;
  Json last_train, last_val;
  double stage_samples = 0;
  const auto stage_t0 = Clock::now();
  net_->train();
  while (stage_step < st.steps) {
    for (std::size_t g = 0; g < opts_.size(); ++g)
      opts_[g]->param_groups()[0].options().set_lr(schedules_[g].lr(stage_step));
    for (auto& p : trainable_) p.mutable_grad() = torch::Tensor();
    // The noise of the whole global batch is drawn at once from a stream shared by all
    // ranks, and each micro-batch takes its rows: accumulation (and data parallel) then
    // see the same x0 / t / Gumbel draws as one step over the global batch would.
    const model::Noise global =
        model::draw_noise(s_.mcfg, s_.recipe.data.global_batch, gen, st.view_mode == "gumbel");
    for (int m = 0; m < s_.accum; ++m) {
      TrainBatch tb = train.next();
      const int64_t row = (static_cast<int64_t>(dp_.rank()) * s_.accum + m) * s_.recipe.data.micro_batch;
      micro_step(st, tb, slice_noise(global, row, tb.batch.size()), w);
    }
    dp_.average_gradients(trainable_);
    std::vector<torch::Tensor> with_grad;
    for (auto& p : trainable_)
      if (p.grad().defined()) with_grad.push_back(p);
    const double norm = torch::nn::utils::clip_grad_norm_(with_grad, st.clip > 0 ? st.clip : INFINITY);
    w.grad_norm += norm;
    for (auto& o : opts_) o->step();
    ++stage_step;
    ++global_step;
    ++w.steps;
    const bool last = stage_step == st.steps;
    if (progress_) progress_->item_done(static_cast<std::size_t>(s_.recipe.data.global_batch));

    if (stage_step % s_.recipe.log_every == 0 || last) {
      const double dt = std::chrono::duration<double>(Clock::now() - w.t0).count();
      std::vector<double> sums{w.loss,  w.fm,       w.cam,     w.act,    w.cam_ok,
                               w.cam_n, w.skill_ok, w.skill_n, w.samples};
      sums = dp_.sum(sums);
      const double micro = static_cast<double>(w.steps) * s_.accum * dp_.world_size();
      Json rec = {{"kind", "train"},
                  {"stage", st.name},
                  {"step", global_step},
                  {"stage_step", stage_step},
                  {"loss", sums[0] / micro},
                  {"fm", sums[1] / micro},
                  {"cam", sums[2] / micro},
                  {"act", sums[3] / micro},
                  {"lr_vlm", slots_.empty() ? 0.0 : schedules_.front().lr(stage_step - 1)},
                  {"lr_action", schedules_.empty() ? 0.0 : schedules_.back().lr(stage_step - 1)},
                  {"grad_norm", w.grad_norm / w.steps},
                  {"samples_per_s", sums[8] / std::max(dt, 1e-9)}};
      rec["cam_acc"] = sums[5] > 0 ? Json(sums[4] / sums[5]) : Json(nullptr);
      rec["skill_acc"] = sums[7] > 0 ? Json(sums[6] / sums[7]) : Json(nullptr);
      if (!w.load.empty()) {
        Json load = Json::array();
        for (double v : w.load) load.push_back(v / w.samples);
        rec["expert_load"] = load;
      }
      if (main && log_) log_->write(rec);
      if (main && !progress_)
        spdlog::info("{} step {}/{}: loss {:.4f} fm {:.4f} ({:.1f} samples/s)", st.name, stage_step, st.steps,
                     rec["loss"].get<double>(), rec["fm"].get<double>(), rec["samples_per_s"].get<double>());
      stage_samples += sums[8];
      last_train = rec;
      w = Window{};
    }
    Json val_rec = nullptr;
    if (main && val_ && (stage_step % s_.recipe.validate_every == 0 || last)) {
      val_rec = validate(st);
      val_rec["step"] = global_step;
      if (log_) log_->write(val_rec);
      best_val = std::min(best_val, val_rec["fm"].get<double>());
      last_val = val_rec;
    }
    const bool ckpt =
        (s_.recipe.checkpoint_every > 0 && stage_step % s_.recipe.checkpoint_every == 0) || last;
    if (ckpt) {
      // Only rank 0 writes; the generator states of every rank travel to it.
      at::Generator def = at::detail::getDefaultCPUGenerator();
      const auto noise_states = dp_.all_gather(generator_state(gen));
      const auto default_states = dp_.all_gather(generator_state(def));
      if (main) {
        CheckpointFiles f;
        f.weights = weights();
        f.weight_metadata = weight_metadata(st, global_step);
        f.optimizer = optimizer_tensors(slots_);
        for (std::size_t r = 0; r < noise_states.size(); ++r) {
          f.rng.emplace_back("noise/rank" + std::to_string(r), noise_states[r]);
          f.rng.emplace_back("default/rank" + std::to_string(r), default_states[r]);
        }
        f.state = {{"stage", st.name},
                   {"stage_index", si},
                   {"step", global_step},
                   {"stage_step", stage_step},
                   {"data", {{"epoch", train.epoch()}, {"index", train.index()}}},
                   {"world_size", dp_.world_size()},
                   {"val_loss", val_rec.is_object() ? val_rec["fm"] : Json(nullptr)},
                   {"best_val_loss", std::isfinite(best_val) ? Json(best_val) : Json(nullptr)},
                   {"recipe_hash", s_.recipe_hash},
                   {"model_config_hash", s_.model_hash}};
        save_checkpoint(job_.out, global_step, f, s_.recipe.keep_last);
      }
      dp_.barrier();
      if (exit_after >= 0 && global_step >= exit_after) std::_Exit(137);
    }
  }
  // the stage's final weights, for stage:<name> inits and for evaluation
  if (main) {
    const fs::path dir = job_.out / "stages" / st.name;
    fs::create_directories(dir);
    model::WriteOptions wo;
    wo.metadata = weight_metadata(st, global_step);
    model::write_tensors(dir / "model.safetensors", weights(), wo);
    if (log_ && !usage_.empty()) {
      Json counts = Json::array();
      for (const auto& row : usage_) counts.push_back(row);
      log_->write({{"kind", "usage"},
                   {"stage", st.name},
                   {"step", global_step},
                   {"classes", s_.facts.classes},
                   {"counts", counts}});
    }
  }
  dp_.barrier();
  const double secs = std::chrono::duration<double>(Clock::now() - stage_t0).count();
  return {{"name", st.name},
          {"steps", st.steps},
          {"final", last_train},
          {"validation", last_val},
          {"samples_per_s", stage_samples / std::max(secs, 1e-9)},
          {"weights", (job_.out / "stages" / st.name / "model.safetensors").string()}};
}

}  // namespace

Json run_training(const TrainJob& job) {
  job.validate();
  Setup s = prepare(job);
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const int threads =
      s.recipe.threads > 0
          ? s.recipe.threads
          : static_cast<int>(std::max(1u, hw / static_cast<unsigned>(s.env.local_world_size)));
  at::set_num_threads(threads);
  DataParallel dp(s.env);
  const bool main = dp.rank() == 0;
  if (main) prepare_run_dir(job, s);
  dp.barrier();

  std::optional<fs::path> resume;
  Json resume_state;
  if (job.resume) {
    resume = latest_checkpoint(job.out);
    if (resume) resume_state = read_checkpoint_state(*resume);
  }
  model::DriveMoE net(s.mcfg);
  net->reset_parameters(s.recipe.seed);
  std::unique_ptr<MetricsLog> log;
  if (main)
    log = std::make_unique<MetricsLog>(
        job.out / "metrics.jsonl", job.resume ? (resume ? resume_state["step"].get<std::int64_t>() : 0) : -1);
  std::int64_t total = 0;
  for (const auto& st : s.recipe.stages) total += st.steps;
  std::unique_ptr<Progress> progress;
  if (main && job.progress != ProgressMode::kNever)
    progress = std::make_unique<Progress>("train", static_cast<std::size_t>(total),
                                          static_cast<std::size_t>(total * s.recipe.data.global_batch),
                                          "samples", job.progress);
  if (progress && !progress->enabled()) progress.reset();

  std::int64_t global_step = resume ? resume_state["step"].get<std::int64_t>() : 0;
  const std::size_t first = resume ? resume_state["stage_index"].get<std::size_t>() : 0;
  StageRunner runner(job, s, dp, net, log.get(), progress.get());
  Json stages = Json::array();
  for (std::size_t si = first; si < s.recipe.stages.size(); ++si) {
    std::optional<fs::path> from;
    if (resume && si == first) from = resume;
    stages.push_back(runner.run(si, from, global_step));
  }
  Json summary = {
      {"run", job.out.string()},
      {"recipe", s.recipe.name},
      {"recipe_hash", s.recipe_hash},
      {"model_config_hash", s.model_hash},
      {"world_size", dp.world_size()},
      {"threads", threads},
      {"omp_wait_policy", std::getenv("OMP_WAIT_POLICY") ? std::getenv("OMP_WAIT_POLICY") : "default"},
      {"parameters", model::count_parameters(s.mcfg)},
      {"stages", stages}};
  if (main) {
    const fs::path report = job.out / "report.html";
    write_file_atomic(report, curves_html(read_metrics(job.out / "metrics.jsonl"),
                                          "dmoe train: " + s.recipe.name, s.config));
    summary["report"] = report.string();
    if (auto c = latest_checkpoint(job.out)) summary["checkpoint"] = c->string();
  }
  return summary;
}

}  // namespace dmoe::train
