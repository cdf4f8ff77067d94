#include "dmoe/model/config.h"

#include <cmath>
#include <string_view>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/sha256.h"
#include "dmoe/core/yaml_reader.h"

namespace dmoe::model {
namespace {

using yaml::fail;
using yaml::Reader;

constexpr int kMaxBaseDepth = 8;

template <class E>
struct EnumName {
  E value;
  const char* name;
};

constexpr EnumName<ExtraViews> kExtraViews[] = {{ExtraViews::kRouted, "routed"},
                                                {ExtraViews::kNone, "none"},
                                                {ExtraViews::kBack, "back"},
                                                {ExtraViews::kAll, "all"}};
constexpr EnumName<SkillRouting> kRoutings[] = {{SkillRouting::kNone, "none"},
                                                {SkillRouting::kTrajectory, "trajectory"},
                                                {SkillRouting::kToken, "token"}};

template <class E, std::size_t N>
void get_enum(Reader& r, const YAML::Node& parent, const std::string& path, std::string_view key,
              const EnumName<E> (&names)[N], E& out) {
  const YAML::Node n = r.child(parent, path, key);
  if (!n) return;
  const std::string field = yaml::join(path, key);
  const std::string s = r.scalar(n, field);
  std::string expected;
  for (const auto& e : names) {
    if (s == e.name) {
      out = e.value;
      return;
    }
    expected += (expected.empty() ? "" : ", ") + std::string(e.name);
  }
  fail(r.source(), field, "expected one of " + expected + ", got '" + s + "'" + yaml::where(n));
}

// Applies the keys present in `root` onto `c` (absent keys keep their values).
void apply(Reader& r, const YAML::Node& root, ModelConfig& c, bool allow_file_keys) {
  r.expect_map(root, "", {"version",     "base",          "image_size",   "patch_size",
                          "vision",      "vlm",           "action",       "prompt_tokens",
                          "pad_to",      "rope_theta",    "attn_softcap", "proprio_dim",
                          "cond_steps",  "action_dim",    "horizon",      "tie_action_proprio",
                          "extra_views", "camera_router", "action_moe",   "flow"});
  if (!allow_file_keys) {
    for (const char* k : {"version", "base"})
      if (root[k]) fail(r.source(), k, "is a file key; it cannot be overridden");
  }
  r.get(root, "", "image_size", c.image_size);
  r.get(root, "", "patch_size", c.patch_size);
  if (const YAML::Node n = r.map(root, "", "vision", {"width", "depth", "heads", "mlp", "ln_eps"})) {
    r.get(n, "vision", "width", c.vision.width);
    r.get(n, "vision", "depth", c.vision.depth);
    r.get(n, "vision", "heads", c.vision.heads);
    r.get(n, "vision", "mlp", c.vision.mlp);
    r.get(n, "vision", "ln_eps", c.vision.ln_eps);
  }
  if (const YAML::Node n =
          r.map(root, "", "vlm", {"width", "depth", "heads", "kv_heads", "head_dim", "mlp", "rms_eps"})) {
    r.get(n, "vlm", "width", c.vlm.width);
    r.get(n, "vlm", "depth", c.vlm.depth);
    r.get(n, "vlm", "heads", c.vlm.heads);
    r.get(n, "vlm", "kv_heads", c.vlm.kv_heads);
    r.get(n, "vlm", "head_dim", c.vlm.head_dim);
    r.get(n, "vlm", "mlp", c.vlm.mlp);
    r.get(n, "vlm", "rms_eps", c.vlm.rms_eps);
  }
  if (const YAML::Node n = r.map(root, "", "action", {"width", "mlp"})) {
    r.get(n, "action", "width", c.action.width);
    r.get(n, "action", "mlp", c.action.mlp);
  }
  r.get(root, "", "prompt_tokens", c.prompt_tokens);
  r.get(root, "", "pad_to", c.pad_to);
  r.get(root, "", "rope_theta", c.rope_theta);
  r.get(root, "", "attn_softcap", c.attn_softcap);
  r.get(root, "", "proprio_dim", c.proprio_dim);
  r.get(root, "", "cond_steps", c.cond_steps);
  r.get(root, "", "action_dim", c.action_dim);
  r.get(root, "", "horizon", c.horizon);
  r.get(root, "", "tie_action_proprio", c.tie_action_proprio);
  get_enum(r, root, "", "extra_views", kExtraViews, c.extra_views);
  if (const YAML::Node n =
          r.map(root, "", "camera_router", {"waypoint_hidden", "heads", "hidden", "dropout"})) {
    r.get(n, "camera_router", "waypoint_hidden", c.camera_router.waypoint_hidden);
    r.get(n, "camera_router", "heads", c.camera_router.heads);
    r.get(n, "camera_router", "hidden", c.camera_router.hidden);
    r.get(n, "camera_router", "dropout", c.camera_router.dropout);
  }
  if (const YAML::Node n =
          r.map(root, "", "action_moe",
                {"routing", "moe_layers", "shared_experts", "skill_experts", "top_k", "router_noise"})) {
    get_enum(r, n, "action_moe", "routing", kRoutings, c.action_moe.routing);
    r.get(n, "action_moe", "moe_layers", c.action_moe.moe_layers);
    r.get(n, "action_moe", "shared_experts", c.action_moe.shared_experts);
    r.get(n, "action_moe", "skill_experts", c.action_moe.skill_experts);
    r.get(n, "action_moe", "top_k", c.action_moe.top_k);
    r.get(n, "action_moe", "router_noise", c.action_moe.router_noise);
  }
  if (const YAML::Node n = r.map(root, "", "flow", {"sigma", "beta_alpha", "beta_beta", "steps", "clip"})) {
    r.get(n, "flow", "sigma", c.flow.sigma);
    r.get(n, "flow", "beta_alpha", c.flow.beta_alpha);
    r.get(n, "flow", "beta_beta", c.flow.beta_beta);
    r.get(n, "flow", "steps", c.flow.steps);
    r.get(n, "flow", "clip", c.flow.clip);
  }
}

// One file (and, first, its `base:` chain) onto `c`.
void apply_file_text(const std::string& text, const std::string& source,
                     const std::filesystem::path& base_dir, ModelConfig& c, int depth, bool overlay = false) {
  const YAML::Node root = yaml::load(text, source);
  Reader r(source);
  if (!root || root.IsNull()) fail(source, "version", "the config is empty; version is required");
  if (!root.IsMap()) fail(source, "", "expected a mapping" + yaml::where(root));
  if (!r.child(root, "", "version")) fail(source, "version", "is required");
  int version = 0;
  r.get(root, "", "version", version);
  if (version != kModelConfigVersion)
    fail(source, "version",
         "unsupported version " + std::to_string(version) + "; this build reads version " +
             std::to_string(kModelConfigVersion));
  if (const YAML::Node b = r.child(root, "", "base")) {
    if (overlay) fail(source, "base", "an overlay applied onto a preset must not name a base");
    if (depth >= kMaxBaseDepth) fail(source, "base", "more than 8 nested base files");
    const std::filesystem::path p = base_dir / r.scalar(b, "base");
    if (!std::filesystem::exists(p)) fail(source, "base", "no such file: " + p.string());
    apply_file_text(read_file(p, std::uint64_t{1} << 20), p.string(), p.parent_path(), c, depth + 1);
  }
  apply(r, root, c, true);
  c.source = source;
}

bool finite_positive(double v) { return std::isfinite(v) && v > 0; }

class Check {
 public:
  explicit Check(const std::string& source) : source_(source) {}
  void positive(int v, const char* field) const {
    if (v <= 0) fail(source_, field, "must be positive, got " + std::to_string(v));
  }
  void non_negative(int v, const char* field) const {
    if (v < 0) fail(source_, field, "must not be negative, got " + std::to_string(v));
  }
  void positive(double v, const char* field) const {
    if (!finite_positive(v)) fail(source_, field, "must be finite and positive, got " + std::to_string(v));
  }
  void non_negative(double v, const char* field) const {
    if (!std::isfinite(v) || v < 0) fail(source_, field, "must be finite and >= 0, got " + std::to_string(v));
  }
  void divides(int d, int n, const char* field, const std::string& what) const {
    if (d <= 0 || n % d != 0)
      fail(source_, field,
           std::to_string(n) + " is not divisible by " + std::to_string(d) + " (" + what + ")");
  }
  [[noreturn]] void bad(const char* field, const std::string& msg) const { fail(source_, field, msg); }

 private:
  const std::string& source_;
};

}  // namespace

const char* to_string(ExtraViews v) {
  for (const auto& e : kExtraViews)
    if (e.value == v) return e.name;
  return "?";
}
const char* to_string(SkillRouting r) {
  for (const auto& e : kRoutings)
    if (e.value == r) return e.name;
  return "?";
}
const char* to_string(ViewMode m) {
  switch (m) {
    case ViewMode::kGroundTruth:
      return "ground_truth";
    case ViewMode::kGumbel:
      return "gumbel";
    case ViewMode::kArgmax:
      return "argmax";
  }
  return "?";
}

int64_t ModelConfig::tokens_per_image() const {
  const int64_t g = patch_size > 0 ? image_size / patch_size : 0;
  return g * g;
}

int64_t ModelConfig::images_in_sequence() const {
  switch (extra_views) {
    case ExtraViews::kRouted:
    case ExtraViews::kBack:
      return 3;
    case ExtraViews::kNone:
      return 2;
    case ExtraViews::kAll:
      return 2 + kNumCandidates;
  }
  return 2;
}

int64_t ModelConfig::vlm_valid_length() const {
  return images_in_sequence() * tokens_per_image() + prompt_tokens;
}
int64_t ModelConfig::vlm_length() const { return pad_to > 0 ? pad_to : vlm_valid_length(); }
int64_t ModelConfig::moe_layer_count() const { return has_moe() ? action_moe.moe_layers : 0; }
int64_t ModelConfig::first_moe_layer() const { return vlm.depth - moe_layer_count(); }

void ModelConfig::validate() const {
  const Check k{source};
  if (version != kModelConfigVersion) k.bad("version", "must be " + std::to_string(kModelConfigVersion));
  k.positive(image_size, "image_size");
  k.positive(patch_size, "patch_size");
  k.divides(patch_size, image_size, "image_size", "patch_size");
  k.positive(vision.width, "vision.width");
  k.positive(vision.depth, "vision.depth");
  k.positive(vision.heads, "vision.heads");
  k.positive(vision.mlp, "vision.mlp");
  k.positive(vision.ln_eps, "vision.ln_eps");
  k.divides(vision.heads, vision.width, "vision.width", "vision.heads");
  k.positive(vlm.width, "vlm.width");
  k.positive(vlm.depth, "vlm.depth");
  k.positive(vlm.heads, "vlm.heads");
  k.positive(vlm.kv_heads, "vlm.kv_heads");
  k.positive(vlm.head_dim, "vlm.head_dim");
  k.positive(vlm.mlp, "vlm.mlp");
  k.positive(vlm.rms_eps, "vlm.rms_eps");
  k.divides(vlm.kv_heads, vlm.heads, "vlm.heads", "vlm.kv_heads");
  k.divides(2, vlm.head_dim, "vlm.head_dim", "RoPE rotates halves");
  k.positive(action.width, "action.width");
  k.positive(action.mlp, "action.mlp");
  k.divides(2, action.width, "action.width", "the sinusoidal time embedding has sin and cos halves");
  if (action.width < 4) k.bad("action.width", "must be at least 4 (time embedding)");
  k.positive(prompt_tokens, "prompt_tokens");
  k.non_negative(pad_to, "pad_to");
  if (pad_to != 0 && pad_to < vlm_valid_length())
    k.bad("pad_to", "must be 0 or at least the unpadded VLM length " + std::to_string(vlm_valid_length()) +
                        ", got " + std::to_string(pad_to));
  k.positive(rope_theta, "rope_theta");
  k.non_negative(attn_softcap, "attn_softcap");
  k.positive(proprio_dim, "proprio_dim");
  k.positive(cond_steps, "cond_steps");
  k.positive(action_dim, "action_dim");
  k.positive(horizon, "horizon");
  if (has_camera_router()) {
    k.positive(camera_router.waypoint_hidden, "camera_router.waypoint_hidden");
    k.positive(camera_router.heads, "camera_router.heads");
    k.positive(camera_router.hidden, "camera_router.hidden");
    k.divides(camera_router.heads, vlm.width, "vlm.width", "camera_router.heads");
  }
  if (!std::isfinite(camera_router.dropout) || camera_router.dropout < 0 || camera_router.dropout >= 1)
    k.bad("camera_router.dropout", "must be in [0, 1), got " + std::to_string(camera_router.dropout));
  if (has_moe()) {
    k.positive(action_moe.moe_layers, "action_moe.moe_layers");
    if (action_moe.moe_layers >= vlm.depth)
      k.bad("action_moe.moe_layers", "must be less than vlm.depth " + std::to_string(vlm.depth) + ", got " +
                                         std::to_string(action_moe.moe_layers));
    k.non_negative(action_moe.shared_experts, "action_moe.shared_experts");
    k.positive(action_moe.skill_experts, "action_moe.skill_experts");
    if (action_moe.top_k < 1 || action_moe.top_k > action_moe.skill_experts)
      k.bad("action_moe.top_k", "must be in 1.." + std::to_string(action_moe.skill_experts) + ", got " +
                                    std::to_string(action_moe.top_k));
  }
  k.non_negative(action_moe.router_noise, "action_moe.router_noise");
  if (!std::isfinite(flow.sigma) || flow.sigma < 0 || flow.sigma >= 1)
    k.bad("flow.sigma", "must be in [0, 1), got " + std::to_string(flow.sigma));
  k.positive(flow.beta_alpha, "flow.beta_alpha");
  k.positive(flow.beta_beta, "flow.beta_beta");
  k.positive(flow.steps, "flow.steps");
  k.positive(flow.clip, "flow.clip");
}

void apply_overrides(ModelConfig& c, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    const std::string source = "override '" + o + "'";
    // a tree holding just this key (core/yaml_reader.h), read like an overlay file
    YAML::Node root(YAML::NodeType::Map);
    yaml::apply_assignment(root, o, source);
    Reader r(source);
    apply(r, root, c, false);
  }
}

ModelConfig parse_model_config(const std::string& text, const std::string& source,
                               const std::vector<std::string>& overrides,
                               const std::filesystem::path& base_dir) {
  ModelConfig c;
  apply_file_text(text, source, base_dir, c, 0);
  c.validate();
  if (!overrides.empty()) {
    apply_overrides(c, overrides);
    c.validate();
  }
  return c;
}

void apply_overlay(ModelConfig& c, const std::filesystem::path& overlay) {
  if (!std::filesystem::exists(overlay)) throw_no_input(overlay.string(), "no such model config overlay");
  const std::string source = c.source;
  apply_file_text(read_file(overlay, std::uint64_t{1} << 20), overlay.string(), overlay.parent_path(), c, 0,
                  true);
  c.validate();
  c.source = source + " + " + overlay.string();
}

ModelConfig load_model_config(const std::filesystem::path& yaml, const std::vector<std::string>& overrides,
                              const std::vector<std::filesystem::path>& overlays) {
  if (!std::filesystem::exists(yaml)) throw_no_input(yaml.string(), "no such model config");
  ModelConfig c =
      parse_model_config(read_file(yaml, std::uint64_t{1} << 20), yaml.string(), {}, yaml.parent_path());
  for (const auto& o : overlays) apply_overlay(c, o);
  if (!overrides.empty()) {
    apply_overrides(c, overrides);
    c.validate();
  }
  return c;
}

Json to_json(const ModelConfig& c) {
  Json j;
  j["version"] = c.version;
  j["image_size"] = c.image_size;
  j["patch_size"] = c.patch_size;
  j["vision"] = {{"width", c.vision.width},
                 {"depth", c.vision.depth},
                 {"heads", c.vision.heads},
                 {"mlp", c.vision.mlp},
                 {"ln_eps", c.vision.ln_eps}};
  j["vlm"] = {{"width", c.vlm.width},       {"depth", c.vlm.depth},       {"heads", c.vlm.heads},
              {"kv_heads", c.vlm.kv_heads}, {"head_dim", c.vlm.head_dim}, {"mlp", c.vlm.mlp},
              {"rms_eps", c.vlm.rms_eps}};
  j["action"] = {{"width", c.action.width}, {"mlp", c.action.mlp}};
  j["prompt_tokens"] = c.prompt_tokens;
  j["pad_to"] = c.pad_to;
  j["rope_theta"] = c.rope_theta;
  j["attn_softcap"] = c.attn_softcap;
  j["proprio_dim"] = c.proprio_dim;
  j["cond_steps"] = c.cond_steps;
  j["action_dim"] = c.action_dim;
  j["horizon"] = c.horizon;
  j["tie_action_proprio"] = c.tie_action_proprio;
  j["extra_views"] = to_string(c.extra_views);
  j["camera_router"] = {{"waypoint_hidden", c.camera_router.waypoint_hidden},
                        {"heads", c.camera_router.heads},
                        {"hidden", c.camera_router.hidden},
                        {"dropout", c.camera_router.dropout}};
  j["action_moe"] = {{"routing", to_string(c.action_moe.routing)},
                     {"moe_layers", c.action_moe.moe_layers},
                     {"shared_experts", c.action_moe.shared_experts},
                     {"skill_experts", c.action_moe.skill_experts},
                     {"top_k", c.action_moe.top_k},
                     {"router_noise", c.action_moe.router_noise}};
  j["flow"] = {{"sigma", c.flow.sigma},
               {"beta_alpha", c.flow.beta_alpha},
               {"beta_beta", c.flow.beta_beta},
               {"steps", c.flow.steps},
               {"clip", c.flow.clip}};
  return j;
}

std::string config_hash(const ModelConfig& c) { return sha256_hex(dump_json(to_json(c), false)); }

int64_t count_parameters(const ModelConfig& c) {
  const int64_t V = c.vision.width, Vm = c.vision.mlp, p = c.patch_size, n = c.tokens_per_image();
  const int64_t W = c.vlm.width, A = c.action.width, H = c.vlm.heads, KV = c.vlm.kv_heads,
                hd = c.vlm.head_dim;
  const int64_t D = c.vlm.depth, L = c.moe_layer_count(), K = c.action_moe.skill_experts;
  int64_t total = 0;
  // SigLIP.
  total += V * 3 * p * p + V + n * V;
  total += c.vision.depth * (4 * (V * V + V) + 4 * V + (Vm * V + Vm) + (V * Vm + V));
  total += 2 * V;
  total += W * V + W;                     // projector
  total += int64_t{c.prompt_tokens} * W;  // prompt
  const auto attn = [&](int64_t w) { return 2 * H * hd * w + 2 * KV * hd * w + 2 * w; };
  const auto mlp = [](int64_t w, int64_t m) { return 3 * w * m; };
  total += D * (attn(W) + mlp(W, c.vlm.mlp));                                         // vlm
  total += (D - L) * (attn(A) + mlp(A, c.action.mlp));                                // action, dense
  total += L * (attn(A) + (c.action_moe.shared_experts + K) * mlp(A, c.action.mlp));  // action, MoE
  total += A;                                                                         // action norm
  const int64_t proprio_layers = c.tie_action_proprio ? L : D;
  total += proprio_layers * (attn(A) + mlp(A, c.action.mlp));
  if (c.action_moe.routing == SkillRouting::kTrajectory) total += K * A + 1;
  if (c.action_moe.routing == SkillRouting::kToken) total += L * (K * A + 1);
  const int64_t ad = c.action_dim;
  total += (A * ad + A) + (A * 2 * A + A) + (A * A + A);  // action encoder
  total += A * c.proprio_dim + A;                         // proprio encoder
  total += ad * A + ad;                                   // action decoder
  if (c.has_camera_router()) {
    const int64_t wh = c.camera_router.waypoint_hidden, ch = c.camera_router.hidden;
    total += (wh * kNavDim + wh) + (W * wh + W);  // waypoint projector
    total += W;                                   // router query
    total += 3 * W * W + 3 * W + W * W + W;       // cross attention
    total += 2 * W;                               // ln
    total += (ch * W + ch) + (kNumCandidates * ch + kNumCandidates);
  }
  if (c.has_view_embeddings()) total += kNumCandidates * W;
  return total;
}

}  // namespace dmoe::model
