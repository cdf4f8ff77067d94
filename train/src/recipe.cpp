#include "dmoe/train/recipe.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/sha256.h"
#include "dmoe/core/stable_hash.h"
#include "dmoe/core/yaml_reader.h"

namespace dmoe::train {

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  const std::uint64_t abc = (a * 0x9E3779B97F4A7C15ULL) ^ fmix64((b + 0x632BE59BD9B4E019ULL) ^ fmix64(c + 1));
  return fmix64(seed ^ fmix64(abc));
}

bool glob_match(std::string_view p, std::string_view s) {
  // iterative '*' backtracking
  std::size_t pi = 0, si = 0, star = std::string_view::npos, mark = 0;
  while (si < s.size()) {
    if (pi < p.size() && (p[pi] == '?' || p[pi] == s[si])) {
      ++pi;
      ++si;
    } else if (pi < p.size() && p[pi] == '*') {
      star = pi++;
      mark = si;
    } else if (star != std::string_view::npos) {
      pi = star + 1;
      si = ++mark;
    } else {
      return false;
    }
  }
  while (pi < p.size() && p[pi] == '*') ++pi;
  return pi == p.size();
}

namespace {

// A YAML value written back as text for an assignment ("[a, b]" in flow style).
std::string yaml_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// model: {a: {b: 1}} -> "a.b=1"
void flatten(const YAML::Node& n, const std::string& path, std::vector<std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) flatten(kv.second, yaml::join(path, kv.first.as<std::string>()), out);
  } else {
    out.push_back(path + "=" + yaml_text(n));
  }
}

void read_stage(yaml::Reader& rd, const YAML::Node& n, const std::string& path, StageConfig& s) {
  rd.expect_map(n, path,
                {"name", "init", "steps", "view_mode", "teacher_force_skill", "lambda_cam", "lambda_act",
                 "loss", "gamma", "lr", "weight_decay", "warmup", "cycle", "min_lr", "clip", "freeze"});
  rd.get(n, path, "name", s.name);
  rd.get(n, path, "init", s.init);
  int steps = static_cast<int>(s.steps), warmup = static_cast<int>(s.warmup),
      cycle = static_cast<int>(s.cycle);
  rd.get(n, path, "steps", steps);
  rd.get(n, path, "warmup", warmup);
  rd.get(n, path, "cycle", cycle);
  s.steps = steps;
  s.warmup = warmup;
  s.cycle = cycle;
  rd.get(n, path, "view_mode", s.view_mode);
  rd.get(n, path, "teacher_force_skill", s.teacher_force_skill);
  rd.get(n, path, "lambda_cam", s.lambda_cam);
  rd.get(n, path, "lambda_act", s.lambda_act);
  rd.get(n, path, "loss", s.loss);
  rd.get(n, path, "gamma", s.gamma);
  const YAML::Node lr = rd.map(n, path, "lr", {"vlm", "action"});
  rd.get(lr, yaml::join(path, "lr"), "vlm", s.vlm_lr);
  rd.get(lr, yaml::join(path, "lr"), "action", s.action_lr);
  rd.get(n, path, "weight_decay", s.weight_decay);
  rd.get(n, path, "min_lr", s.min_lr);
  rd.get(n, path, "clip", s.clip);
  rd.get(n, path, "freeze", s.freeze);
}

void read_recipe(yaml::Reader& rd, const YAML::Node& root, Recipe& r) {
  rd.expect_map(root, "",
                {"version", "name", "preset", "model", "skill_scheme", "seed", "threads", "data", "log",
                 "validation", "checkpoint", "stages", "presets"});
  rd.get(root, "", "version", r.version);
  if (r.version != 1)
    yaml::fail(rd.source(), "version", "unsupported recipe version " + std::to_string(r.version));
  rd.get(root, "", "name", r.name);
  rd.get(root, "", "preset", r.preset);
  if (const YAML::Node m = rd.child(root, "", "model")) {
    if (!m.IsMap()) yaml::fail(rd.source(), "model", "expected a mapping of model-config keys");
    flatten(m, "", r.model_overrides);
  }
  rd.get(root, "", "skill_scheme", r.skill_scheme);
  int seed = static_cast<int>(r.seed);
  rd.get(root, "", "seed", seed);
  if (seed < 0) yaml::fail(rd.source(), "seed", "must be >= 0");
  r.seed = static_cast<std::uint64_t>(seed);
  rd.get(root, "", "threads", r.threads);
  const YAML::Node d = rd.map(root, "", "data",
                              {"micro_batch", "global_batch", "workers", "shuffle_buffer", "augment",
                               "prefetch", "train_split", "val_split"});
  rd.get(d, "data", "micro_batch", r.data.micro_batch);
  rd.get(d, "data", "global_batch", r.data.global_batch);
  rd.get(d, "data", "workers", r.data.workers);
  rd.get(d, "data", "shuffle_buffer", r.data.shuffle_buffer);
  rd.get(d, "data", "augment", r.data.augment);
  rd.get(d, "data", "prefetch", r.data.prefetch);
  rd.get(d, "data", "train_split", r.data.train_split);
  rd.get(d, "data", "val_split", r.data.val_split);
  rd.get(rd.map(root, "", "log", {"every"}), "log", "every", r.log_every);
  const YAML::Node v = rd.map(root, "", "validation", {"every", "batches"});
  rd.get(v, "validation", "every", r.validate_every);
  rd.get(v, "validation", "batches", r.validate_batches);
  const YAML::Node c = rd.map(root, "", "checkpoint", {"every", "keep_last"});
  rd.get(c, "checkpoint", "every", r.checkpoint_every);
  rd.get(c, "checkpoint", "keep_last", r.keep_last);
  const YAML::Node st = rd.child(root, "", "stages");
  if (!st || !st.IsSequence() || st.size() == 0)
    yaml::fail(rd.source(), "stages", "expected a non-empty list of stages");
  for (std::size_t i = 0; i < st.size(); ++i) {
    StageConfig s;
    read_stage(rd, st[i], "stages." + std::to_string(i), s);
    r.stages.push_back(std::move(s));
  }
}

}  // namespace

void Recipe::validate() const {
  const std::string src = source.string();
  const auto bad = [&](const std::string& field, const std::string& why) {
    throw Error(ExitCode::kConfig, src, field, why);
  };
  if (name.empty()) bad("name", "must not be empty");
  if (preset.empty() || preset.find('/') != std::string::npos)
    bad("preset", "must name a file of train/configs/model/");
  if (skill_scheme.empty()) bad("skill_scheme", "must not be empty");
  if (threads < 0) bad("threads", "must be >= 0 (0 = all cores)");
  if (data.micro_batch < 1) bad("data.micro_batch", "must be >= 1");
  if (data.global_batch < data.micro_batch || data.global_batch % data.micro_batch != 0)
    bad("data.global_batch", "must be a positive multiple of data.micro_batch");
  if (data.workers < 1) bad("data.workers", "must be >= 1");
  if (data.shuffle_buffer < 0) bad("data.shuffle_buffer", "must be >= 0");
  if (log_every < 1) bad("log.every", "must be >= 1");
  if (validate_every < 0) bad("validation.every", "must be >= 0 (0 = off)");
  if (validate_batches < 1) bad("validation.batches", "must be >= 1");
  if (checkpoint_every < 0) bad("checkpoint.every", "must be >= 0 (0 = only at the end of a stage)");
  if (keep_last < 1) bad("checkpoint.keep_last", "must be >= 1");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const StageConfig& s = stages[i];
    const std::string at = "stages." + (s.name.empty() ? std::to_string(i) : s.name);
    const auto finite_ge0 = [&](double v, const char* f) {
      if (!std::isfinite(v) || v < 0) bad(at + "." + f, "must be a finite number >= 0");
    };
    if (s.name.empty()) bad(at + ".name", "every stage needs a name");
    if (!seen.insert(s.name).second) bad(at + ".name", "stage names must be unique");
    if (s.init.rfind("stage:", 0) == 0 && !seen.count(s.init.substr(6)))
      bad(at + ".init", "'" + s.init + "' does not name an earlier stage");
    if (s.init.rfind("stage:", 0) == 0 && s.init.substr(6) == s.name)
      bad(at + ".init", "a stage cannot start from itself");
    if (s.steps < 1) bad(at + ".steps", "must be >= 1");
    if (s.view_mode != "ground_truth" && s.view_mode != "gumbel" && s.view_mode != "argmax")
      bad(at + ".view_mode", "must be ground_truth, gumbel or argmax");
    if (s.loss != "focal" && s.loss != "ce") bad(at + ".loss", "must be focal or ce");
    finite_ge0(s.lambda_cam, "lambda_cam");
    finite_ge0(s.lambda_act, "lambda_act");
    finite_ge0(s.gamma, "gamma");
    finite_ge0(s.vlm_lr, "lr.vlm");
    finite_ge0(s.action_lr, "lr.action");
    finite_ge0(s.weight_decay, "weight_decay");
    finite_ge0(s.min_lr, "min_lr");
    finite_ge0(s.clip, "clip");
    if (s.min_lr > std::min(s.vlm_lr, s.action_lr)) bad(at + ".min_lr", "must be <= both learning rates");
    if (s.cycle < 1) bad(at + ".cycle", "must be >= 1");
    if (s.warmup < 0 || s.warmup >= s.cycle) bad(at + ".warmup", "must be >= 0 and < cycle");
  }
}

namespace {

// A recipe file's tree: with `base: FILE` (relative to this file), the base's
// tree with this file's `set:` assignments applied (an ablation is its base
// recipe plus a few keys). Other keys beside base/set are refused.
YAML::Node load_tree(const std::filesystem::path& file, int depth) {
  const std::string src = file.string();
  if (depth > 8) yaml::fail(src, "base", "more than 8 levels of base recipes (a cycle?)");
  YAML::Node root = yaml::load(read_file(file, 1 << 20), src);
  if (!root.IsMap()) yaml::fail(src, "<root>", "expected a mapping");
  if (!root["base"]) return root;
  yaml::Reader rd(src);
  rd.expect_map(root, "", {"version", "base", "name", "set"});
  std::string base;
  rd.get(root, "", "base", base);
  YAML::Node tree = load_tree(file.parent_path() / base, depth + 1);
  std::vector<std::string> assignments;
  rd.get(root, "", "set", assignments);
  if (root["name"]) tree["name"] = root["name"].Scalar();
  for (const std::string& a : assignments) yaml::apply_assignment(tree, a, src + ": set");
  return tree;
}

// model/<preset>.yaml beside the recipe or in a folder above it (ablations/ sit below train/configs/).
std::filesystem::path find_model_preset(const std::filesystem::path& recipe, const std::string& preset) {
  std::filesystem::path dir = recipe.parent_path();
  for (int i = 0; i < 3; ++i) {
    const std::filesystem::path p = dir / "model" / (preset + ".yaml");
    if (std::filesystem::is_regular_file(p)) return p;
    if (!dir.has_parent_path() || dir.parent_path() == dir) break;
    dir = dir.parent_path();
  }
  return recipe.parent_path() / "model" / (preset + ".yaml");
}

}  // namespace

Recipe load_recipe(const std::filesystem::path& file, const std::vector<std::string>& sets) {
  const std::string src = file.string();
  YAML::Node root = load_tree(file, 0);
  // The preset first: --set preset=... wins over the file's.
  std::string preset = root["preset"] && root["preset"].IsScalar() ? root["preset"].Scalar() : "tiny";
  std::vector<std::string> preset_model_sets, model_sets, recipe_sets;
  for (const std::string& a : sets) {
    if (a.rfind("preset=", 0) == 0) preset = a.substr(7);
    if (a.rfind("model.", 0) == 0) {
      model_sets.push_back(a.substr(6));
    } else {
      recipe_sets.push_back(a);
    }
  }
  if (const YAML::Node ps = root["presets"]) {
    if (!ps.IsMap()) yaml::fail(src, "presets", "expected a mapping of preset name to a list of key=value");
    if (const YAML::Node p = ps[preset]) {
      if (!p.IsSequence()) yaml::fail(src, "presets." + preset, "expected a list of key=value");
      for (const auto& a : p) {
        if (!a.IsScalar()) yaml::fail(src, "presets." + preset, "expected key=value strings");
        const std::string s = a.Scalar();
        if (s.rfind("model.", 0) == 0) {
          preset_model_sets.push_back(s.substr(6));
        } else {
          yaml::apply_assignment(root, s, src + ": presets." + preset);
        }
      }
    }
  }
  for (const std::string& a : recipe_sets) yaml::apply_assignment(root, a, "--set");
  Recipe r;
  r.source = file;
  yaml::Reader rd(src);
  read_recipe(rd, root, r);
  // file's model: map, then the preset's, then --set
  r.model_overrides.insert(r.model_overrides.end(), preset_model_sets.begin(), preset_model_sets.end());
  r.model_overrides.insert(r.model_overrides.end(), model_sets.begin(), model_sets.end());
  r.model_config = find_model_preset(file, r.preset);
  r.validate();
  if (!std::filesystem::is_regular_file(r.model_config))
    throw Error(ExitCode::kConfig, src, "preset", "no model preset file " + r.model_config.string());
  return r;
}

Json recipe_json(const Recipe& r) {
  Json stages = Json::array();
  for (const StageConfig& s : r.stages) {
    stages.push_back({{"name", s.name},
                      {"init", s.init},
                      {"steps", s.steps},
                      {"view_mode", s.view_mode},
                      {"teacher_force_skill", s.teacher_force_skill},
                      {"lambda_cam", s.lambda_cam},
                      {"lambda_act", s.lambda_act},
                      {"loss", s.loss},
                      {"gamma", s.gamma},
                      {"lr", {{"vlm", s.vlm_lr}, {"action", s.action_lr}}},
                      {"weight_decay", s.weight_decay},
                      {"warmup", s.warmup},
                      {"cycle", s.cycle},
                      {"min_lr", s.min_lr},
                      {"clip", s.clip},
                      {"freeze", s.freeze}});
  }
  return {{"version", r.version},
          {"name", r.name},
          {"preset", r.preset},
          {"model_overrides", r.model_overrides},
          {"skill_scheme", r.skill_scheme},
          {"seed", r.seed},
          {"threads", r.threads},
          {"data",
           {{"micro_batch", r.data.micro_batch},
            {"global_batch", r.data.global_batch},
            {"workers", r.data.workers},
            {"shuffle_buffer", r.data.shuffle_buffer},
            {"augment", r.data.augment},
            {"prefetch", r.data.prefetch},
            {"train_split", r.data.train_split},
            {"val_split", r.data.val_split}}},
          {"log", {{"every", r.log_every}}},
          {"validation", {{"every", r.validate_every}, {"batches", r.validate_batches}}},
          {"checkpoint", {{"every", r.checkpoint_every}, {"keep_last", r.keep_last}}},
          {"stages", stages}};
}

std::string recipe_hash(const Recipe& r) { return sha256_hex(dump_json(recipe_json(r), false)); }

}  // namespace dmoe::train
