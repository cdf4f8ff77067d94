#include "dmoe/train/checkpoint.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"

namespace dmoe::train {
namespace fs = std::filesystem;

namespace {
std::string state_key(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }
}  // namespace

model::NamedTensors optimizer_tensors(const std::vector<OptimizerSlot>& slots) {
  model::NamedTensors out;
  for (const OptimizerSlot& s : slots) {
    auto& state = s.optimizer->state();
    const auto& params = s.optimizer->param_groups().at(0).params();
    for (std::size_t i = 0; i < params.size(); ++i) {
      const auto it = state.find(state_key(params[i]));
      if (it == state.end()) continue;  // never stepped (frozen or no gradient yet)
      const auto& st = static_cast<const torch::optim::AdamWParamState&>(*it->second);
      const std::string base = s.name + "/" + s.param_names.at(i);
      out.emplace_back(base + ".exp_avg", st.exp_avg());
      out.emplace_back(base + ".exp_avg_sq", st.exp_avg_sq());
      out.emplace_back(base + ".step", torch::tensor(st.step(), torch::kInt64));
    }
  }
  return out;
}

void restore_optimizers(const std::vector<OptimizerSlot>& slots, const model::NamedTensors& saved,
                        const std::string& source) {
  std::map<std::string, torch::Tensor> by_name;
  for (const auto& [k, v] : saved) by_name.emplace(k, v);
  for (const OptimizerSlot& s : slots) {
    auto& state = s.optimizer->state();
    const auto& params = s.optimizer->param_groups().at(0).params();
    for (std::size_t i = 0; i < params.size(); ++i) {
      const std::string base = s.name + "/" + s.param_names.at(i);
      const auto m = by_name.find(base + ".exp_avg");
      if (m == by_name.end()) continue;  // had no state when saved
      const auto v = by_name.find(base + ".exp_avg_sq");
      const auto st = by_name.find(base + ".step");
      if (v == by_name.end() || st == by_name.end())
        throw Error(ExitCode::kDataErr, source, base, "incomplete AdamW state");
      if (m->second.sizes() != params[i].sizes() || v->second.sizes() != params[i].sizes())
        throw Error(ExitCode::kDataErr, source, base,
                    "AdamW moments of shape " + c10::str(m->second.sizes()) + " for a parameter of shape " +
                        c10::str(params[i].sizes()));
      auto ps = std::make_unique<torch::optim::AdamWParamState>();
      ps->step(st->second.item<std::int64_t>());
      ps->exp_avg(m->second.to(params[i].options()).clone());
      ps->exp_avg_sq(v->second.to(params[i].options()).clone());
      state[state_key(params[i])] = std::move(ps);
    }
  }
}

std::vector<fs::path> list_checkpoints(const fs::path& run) {
  std::vector<std::pair<std::int64_t, fs::path>> found;
  const fs::path dir = run / "checkpoints";
  if (!fs::is_directory(dir)) return {};
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("step-", 0) != 0 || !fs::is_regular_file(e.path() / "state.json")) continue;
    try {
      found.emplace_back(std::stoll(n.substr(5)), e.path());
    } catch (const std::exception&) {
    }
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> out;
  for (auto& [s, p] : found) out.push_back(p);
  return out;
}

std::optional<fs::path> latest_checkpoint(const fs::path& run) {
  auto all = list_checkpoints(run);
  if (all.empty()) return std::nullopt;
  return all.back();
}

Json read_checkpoint_state(const fs::path& checkpoint) {
  const fs::path p = checkpoint / "state.json";
  try {
    return Json::parse(read_file(p, 1 << 24));
  } catch (const Json::exception& e) {
    throw Error(ExitCode::kDataErr, p.string(), "", std::string("not valid JSON: ") + e.what());
  }
}

namespace {

double val_of(const fs::path& ckpt) {
  const Json s = read_checkpoint_state(ckpt);
  return s.contains("val_loss") && s["val_loss"].is_number() ? s["val_loss"].get<double>() : INFINITY;
}

}  // namespace

fs::path save_checkpoint(const fs::path& run, std::int64_t step, const CheckpointFiles& files,
                         int keep_last) {
  const fs::path dir = run / "checkpoints";
  fs::create_directories(dir);
  const std::string name = fmt::format("step-{:09d}", step);
  const fs::path tmp = dir / fmt::format(".tmp-{}-{}", name, static_cast<long>(getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  model::WriteOptions wo;
  wo.metadata = files.weight_metadata;
  model::write_tensors(tmp / "model.safetensors", files.weights, wo);
  model::write_tensors(tmp / "optimizer.safetensors", files.optimizer);
  model::write_tensors(tmp / "rng.safetensors", files.rng, model::WriteOptions{std::nullopt, {}});
  write_file_atomic(tmp / "state.json", dump_json(files.state));
  // (write_tensors / write_file_atomic fsync each file; the rename publishes the folder.)
  const fs::path final_dir = dir / name;
  if (fs::exists(final_dir)) fs::remove_all(final_dir);  // a rerun of the same step after a resume
  fs::rename(tmp, final_dir);
  sync_filesystem(dir);
  // Retention: the last keep_last, plus the best by validation loss.
  const auto all = list_checkpoints(run);
  if (static_cast<int>(all.size()) > keep_last) {
    fs::path best;
    double best_val = INFINITY;
    for (const fs::path& p : all) {
      const double v = val_of(p);
      if (v < best_val) {
        best_val = v;
        best = p;
      }
    }
    for (std::size_t i = 0; i + static_cast<std::size_t>(keep_last) < all.size(); ++i)
      if (all[i] != best) fs::remove_all(all[i]);
  }
  return final_dir;
}

}  // namespace dmoe::train
