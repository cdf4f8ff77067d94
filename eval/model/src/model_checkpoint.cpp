#include "dmoe/eval_model/model_checkpoint.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <map>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/sha256.h"
#include "dmoe/model/safetensors.h"
#include "dmoe/model/weights.h"
#include "dmoe/shards/stats.h"
#include "dmoe/train/checkpoint.h"

namespace dmoe::eval_model {
namespace fs = std::filesystem;

namespace {

constexpr const char* kWeights = "model.safetensors";

Json read_json(const fs::path& p) {
  if (!fs::is_regular_file(p)) throw Error(ExitCode::kNoInput, p.string(), "", "no such file");
  try {
    return Json::parse(read_file(p, 1 << 26));
  } catch (const Json::exception& e) {
    throw Error(ExitCode::kDataErr, p.string(), "", std::string("not valid JSON: ") + e.what());
  }
}

}  // namespace

fs::path resolve_checkpoint(const fs::path& ckpt) {
  if (!fs::exists(ckpt))
    throw Error(ExitCode::kNoInput, ckpt.string(), "CKPT", "no such checkpoint or run folder");
  if (fs::is_regular_file(ckpt / kWeights)) return ckpt;
  if (!fs::is_regular_file(ckpt / "config.json"))
    throw Error(ExitCode::kNoInput, ckpt.string(), "CKPT",
                "neither a checkpoint folder (model.safetensors) nor a training run (config.json)");
  const std::vector<fs::path> all = train::list_checkpoints(ckpt);
  if (all.empty())
    throw Error(ExitCode::kNoInput, (ckpt / "checkpoints").string(), "CKPT", "the run has no checkpoint");
  std::optional<fs::path> best;
  double best_val = INFINITY;
  for (const fs::path& p : all) {
    const Json s = train::read_checkpoint_state(p);
    if (s.contains("val_loss") && s["val_loss"].is_number() && s["val_loss"].get<double>() < best_val) {
      best_val = s["val_loss"].get<double>();
      best = p;
    }
  }
  return best ? *best : all.back();
}

ModelCheckpoint load_model_checkpoint(const fs::path& ckpt) {
  ModelCheckpoint m;
  CheckpointInfo& info = m.info;
  info.dir = resolve_checkpoint(ckpt);
  info.weights = info.dir / kWeights;
  fs::path dir = fs::absolute(info.dir).lexically_normal();
  if (!dir.has_filename()) dir = dir.parent_path();  // "step-N/" -> "step-N"
  info.dir = dir;
  info.weights = dir / kWeights;
  info.run = dir.parent_path().parent_path();  // RUN/checkpoints/step-N, RUN/stages/NAME
  const fs::path cfg_file = info.run / "config.json";
  m.run_config = read_json(cfg_file);
  if (!m.run_config.contains("model") || !m.run_config["model"].is_object())
    throw Error(ExitCode::kDataErr, cfg_file.string(), "model", "missing: not a dmoe training run");
  // The saved canonical JSON is YAML (flow style); the strict reader rebuilds the config.
  m.config =
      model::parse_model_config(dump_json(m.run_config["model"], false), cfg_file.string() + ": model");
  const std::string hash = model::config_hash(m.config);
  const std::string saved = m.run_config.value("model_config_hash", "");
  if (saved != hash)
    throw Error(
        ExitCode::kDataErr, cfg_file.string(), "model_config_hash",
        "the saved hash " + saved.substr(0, 12) + " differs from the rebuilt config's " + hash.substr(0, 12));
  const model::SafetensorsFile f = model::SafetensorsFile::open(info.weights);
  std::map<std::string, std::string> meta(f.metadata().begin(), f.metadata().end());
  if (meta["model_config_hash"] != hash)
    throw Error(ExitCode::kDataErr, info.weights.string(), "model_config_hash",
                "these weights are of another model config (" +
                    (meta["model_config_hash"].empty() ? std::string("none")
                                                       : meta["model_config_hash"].substr(0, 12)) +
                    ") than the run's " + hash.substr(0, 12));
  info.model_config_hash = hash;
  info.recipe_hash = meta["recipe_hash"];
  info.stage = meta["stage"];
  info.view_mode = meta["view_mode"];
  info.teacher_force_skill = meta["teacher_force_skill"];
  if (!meta["step"].empty()) info.step = std::stoll(meta["step"]);
  info.weights_sha256 = sha256_file(info.weights);
  const Json& recipe = m.run_config.contains("recipe") ? m.run_config["recipe"] : Json::object();
  m.skill_scheme = recipe.value("skill_scheme", "");
  if (m.run_config.contains("skill_classes"))
    m.skill_classes = m.run_config["skill_classes"].get<std::vector<std::string>>();
  m.shards = m.run_config.value("shards", "");
  m.net = model::DriveMoE(m.config);
  model::load_into(*m.net, info.weights);
  m.net->eval();
  spdlog::info("model: {} (stage {}, step {}, {} parameters)", info.weights.string(), info.stage, info.step,
               model::count_parameters(m.config));
  return m;
}

Json ModelCheckpoint::info_json() const {
  return {{"path", info.dir.string()},
          {"run", info.run.string()},
          {"weights", info.weights.string()},
          {"weights_sha256", info.weights_sha256},
          {"step", info.step},
          {"stage", info.stage},
          {"view_mode", info.view_mode},
          {"teacher_force_skill", info.teacher_force_skill},
          {"model_config_hash", info.model_config_hash},
          {"recipe_hash", info.recipe_hash},
          {"skill_scheme", skill_scheme},
          {"skill_classes", skill_classes}};
}

TrajectoryScale trajectory_scale(const fs::path& stats_json) {
  TrajectoryScale s;
  if (!fs::is_regular_file(stats_json)) return s;
  const shards::NormStats st = shards::NormStats::load(stats_json);
  const auto x = static_cast<std::size_t>(shards::Feature::kFurX),
             y = static_cast<std::size_t>(shards::Feature::kFurY);
  s.lo = torch::tensor({st.p1[x], st.p1[y]}, torch::kFloat32);
  s.hi = torch::tensor({st.p99[x], st.p99[y]}, torch::kFloat32);
  return s;
}

}  // namespace dmoe::eval_model
