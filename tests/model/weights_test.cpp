// Named torch tensors <-> safetensors, load_into and load_pretrained (tiny
// shapes; PaliGemma / pi0 files written by tests/model/py/safetensors_np.py).
#include "dmoe/model/weights.h"

#include <gtest/gtest.h>
#include <torch/nn/module.h>

#include <nlohmann/json.hpp>
#include <set>

#include "dmoe/core/error.h"
#include "dmoe/model/pretrained.h"
#include "safetensors_support.h"
#include "test_support.h"

namespace dmoe::model {
namespace {

namespace fs = std::filesystem;
using test::expect_data_error;
using test::TempDir;

// Runs the numpy helper with `args`; its stdout.
std::string run_helper(const std::string& args) {
  const auto r = test::run_safetensors_np(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out;
}

torch::Tensor longs(std::vector<std::int64_t> v) { return torch::tensor(v, torch::kLong); }

// A module tree holding parameters (or buffers) at dotted names.
class Tree : public torch::nn::Module {
 public:
  void add(const std::string& dotted, std::vector<std::int64_t> shape, bool buffer = false,
           torch::ScalarType type = torch::kFloat) {
    torch::nn::Module* m = this;
    std::size_t start = 0;
    for (std::size_t dot; (dot = dotted.find('.', start)) != std::string::npos; start = dot + 1) {
      const std::string part = dotted.substr(start, dot - start);
      const auto kids = m->named_children();
      if (const auto* child = kids.find(part))
        m = child->get();
      else
        m = m->register_module(part, std::make_shared<torch::nn::Module>()).get();
    }
    const std::string leaf = dotted.substr(start);
    const torch::Tensor t = torch::zeros(shape, torch::TensorOptions().dtype(type));
    if (buffer)
      m->register_buffer(leaf, t);
    else
      m->register_parameter(leaf, t);
  }
  torch::Tensor get(const std::string& name) const {
    for (const auto& [n, t] : state_tensors(*this))
      if (n == name) return t;
    return {};
  }
};

TEST(ModelWeights, WriteThenReadKeepsNamesValuesAndTypes) {
  TempDir dir;
  torch::manual_seed(1);
  const torch::Tensor base = torch::randn({3, 4});
  const NamedTensors in{{"t", base.t()},  // not contiguous
                        {"d", torch::randn({2}, torch::kDouble)},
                        {"h", torch::randn({5}).to(torch::kBFloat16)},
                        {"n", longs({-3, std::int64_t{1} << 50})},
                        {"b", torch::tensor({true, false, true})},
                        {"u", torch::tensor({0, 200}, torch::kByte)},
                        {"s", torch::tensor(2.5f)}};
  write_tensors(dir / "a.safetensors", in);
  const NamedTensors out = read_tensors(dir / "a.safetensors");
  std::map<std::string, torch::Tensor> got(out.begin(), out.end());
  ASSERT_EQ(got.size(), in.size());
  // Float32 is the default for every floating tensor.
  EXPECT_EQ(got["t"].scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::equal(got["t"], base.t()));
  EXPECT_EQ(got["d"].scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::equal(got["d"], in[1].second.to(torch::kFloat)));
  EXPECT_EQ(got["h"].scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::equal(got["h"], in[2].second.to(torch::kFloat)));
  EXPECT_TRUE(torch::equal(got["n"], in[3].second));
  EXPECT_TRUE(torch::equal(got["b"], in[4].second));
  EXPECT_TRUE(torch::equal(got["u"], in[5].second));
  EXPECT_EQ(got["s"].dim(), 0);
  EXPECT_EQ(got["s"].item<float>(), 2.5f);

  // Keeping the types.
  write_tensors(dir / "k.safetensors", in,
                WriteOptions{.float_type = std::nullopt, .metadata = {{"step", "9"}}});
  const auto f = SafetensorsFile::open(dir / "k.safetensors");
  EXPECT_EQ(f.find("h")->dtype, Dtype::kBF16);
  EXPECT_EQ(f.find("d")->dtype, Dtype::kF64);
  EXPECT_EQ(f.metadata(), (Metadata{{"format", "pt"}, {"step", "9"}}));
  EXPECT_TRUE(torch::equal(read_tensor(f, *f.find("h")), in[2].second));
  EXPECT_EQ(read_tensor(f, *f.find("h"), ReadOptions{.to_float32 = true}).scalar_type(), torch::kFloat);

  expect_data_error(
      [&] {
        write_tensors(dir / "x.safetensors", {{"a", base}, {"a", base}});
      },
      "a", {"duplicate"});
}

TEST(ModelWeights, ReadsANumpyFileWithFloat32Conversion) {
  TempDir dir;
  const fs::path p = dir / "np.safetensors";
  run_helper("values '" + p.string() + "'");
  const NamedTensors raw = read_tensors(p);
  std::map<std::string, torch::Tensor> r(raw.begin(), raw.end());
  EXPECT_EQ(r["f16"].scalar_type(), torch::kHalf);
  EXPECT_EQ(r["bf16"].scalar_type(), torch::kBFloat16);
  EXPECT_EQ(r["i64"].scalar_type(), torch::kLong);
  EXPECT_EQ(r["i32"].scalar_type(), torch::kInt);
  EXPECT_EQ(r["u8"].scalar_type(), torch::kByte);
  EXPECT_EQ(r["bool"].scalar_type(), torch::kBool);

  const NamedTensors conv = read_tensors(p, ReadOptions{.to_float32 = true});
  std::map<std::string, torch::Tensor> c(conv.begin(), conv.end());
  auto floats = [](const torch::Tensor& t) {
    EXPECT_EQ(t.scalar_type(), torch::kFloat);
    const torch::Tensor f = t.contiguous();
    return std::vector<float>(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
  };
  EXPECT_EQ(floats(c["f32"]), (std::vector<float>{-1.5f, 0.f, 0.25f, 3.5f, 1e-3f, 65504.f}));
  EXPECT_EQ(c["f32"].sizes(), (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(floats(c["f16"]),
            (std::vector<float>{1.f, -2.5f, 0.0999755859375f, 65504.f, 5.9604644775390625e-08f}));
  EXPECT_EQ(floats(c["bf16"]), (std::vector<float>{1.f, -3.140625f, 0.0078125f, 256.f}));
  EXPECT_EQ(c["bf16"].sizes(), (std::vector<std::int64_t>{2, 2}));
  EXPECT_EQ(c["i64"].scalar_type(), torch::kLong);  // integers are kept
  EXPECT_EQ(c["i64"][0].item<std::int64_t>(), -(std::int64_t{1} << 40));
  EXPECT_EQ(c["i64"][2].item<std::int64_t>(), (std::int64_t{1} << 62) + 1);
  EXPECT_EQ(c["i32"][1].item<std::int32_t>(), 2147483647);
  EXPECT_EQ(c["u8"][2].item<std::uint8_t>(), 255);
  EXPECT_TRUE(torch::equal(c["bool"], torch::tensor({true, false, false, true})));
  EXPECT_EQ(c["scalar"].dim(), 0);
  EXPECT_EQ(c["scalar"].item<float>(), 42.f);
  EXPECT_EQ(c["empty"].sizes(), (std::vector<std::int64_t>{0, 3}));
}

TEST(ModelWeights, NumpyReadsWriteTensorsExactly) {
  TempDir dir;
  const fs::path p = dir / "w.safetensors";
  const torch::Tensor h = torch::tensor({1.f, -3.140625f, 0.0078125f}).to(torch::kBFloat16);
  write_tensors(p, {{"h", h}, {"f", torch::tensor({0.1f, 1e-30f})}, {"n", longs({7})}},
                WriteOptions{.float_type = std::nullopt, .metadata = {}});
  const auto j = nlohmann::json::parse(run_helper("dump '" + p.string() + "'"));
  std::map<std::string, nlohmann::json> t;
  for (const auto& e : j["tensors"]) t[e["name"]] = e;
  EXPECT_EQ(t["h"]["dtype"], "BF16");
  EXPECT_EQ(t["h"]["values"], (nlohmann::json{1.0, -3.140625, 0.0078125}));
  EXPECT_EQ(t["f"]["dtype"], "F32");
  EXPECT_EQ(static_cast<float>(t["f"]["values"][0].get<double>()), 0.1f);
  EXPECT_EQ(static_cast<float>(t["f"]["values"][1].get<double>()), 1e-30f);
  EXPECT_EQ(t["n"]["values"], (nlohmann::json{7}));
}

TEST(ModelWeights, RefusesDtypesLibTorchLacksAndBadBools) {
  TempDir dir;
  write_safetensors(dir / "u.safetensors", {{"u", Dtype::kU16, {2}, std::string(4, '\0')}});
  expect_data_error([&] { read_tensors(dir / "u.safetensors"); }, "u.dtype", {"U16", "no LibTorch"});
  write_safetensors(dir / "b.safetensors", {{"flag", Dtype::kBool, {2}, std::string("\x01\x02", 2)}});
  expect_data_error([&] { read_tensors(dir / "b.safetensors"); }, "flag", {"not 0 or 1"});
}

// A small module: a.weight [2,3], a.bias [3], a buffer b.count [1] int64.
std::shared_ptr<Tree> small_module() {
  auto m = std::make_shared<Tree>();
  m->add("a.weight", {2, 3});
  m->add("a.bias", {3});
  m->add("b.count", {1}, true, torch::kLong);
  return m;
}

TEST(ModelWeights, LoadIntoStrictCopiesParametersAndBuffers) {
  TempDir dir;
  const fs::path p = dir / "m.safetensors";
  const torch::Tensor w = torch::arange(6, torch::kFloat).reshape({2, 3});
  write_tensors(p, {{"a.weight", w}, {"a.bias", torch::tensor({1.f, 2.f, 3.f})}, {"b.count", longs({5})}});
  auto m = small_module();
  const LoadReport r = load_into(*m, p);
  EXPECT_EQ(r.loaded, (std::vector<std::string>{"a.weight", "a.bias", "b.count"}));
  EXPECT_TRUE(r.missing.empty() && r.unexpected.empty() && r.ignored.empty());
  EXPECT_TRUE(torch::equal(m->get("a.weight"), w));
  EXPECT_TRUE(torch::equal(m->get("a.bias"), torch::tensor({1.f, 2.f, 3.f})));
  EXPECT_EQ(m->get("b.count").item<std::int64_t>(), 5);
  EXPECT_TRUE(m->get("a.weight").requires_grad());

  // Round trip of a module's own state.
  auto m2 = small_module();
  write_tensors(dir / "s.safetensors", state_tensors(*m));
  load_into(*m2, dir / "s.safetensors");
  EXPECT_TRUE(torch::equal(m2->get("a.weight"), w));
}

TEST(ModelWeights, LoadIntoNamesMissingMisshapedAndUnexpectedTensors) {
  TempDir dir;
  const fs::path p = dir / "m.safetensors";
  auto m = small_module();
  write_tensors(p, {{"a.weight", torch::ones({2, 3})}, {"b.count", longs({1})}});
  expect_data_error([&] { load_into(*m, p); }, "a.bias", {"missing", "strict"});
  EXPECT_EQ(m->get("a.weight").sum().item<float>(), 0.f);  // nothing changed

  write_tensors(p,
                {{"a.weight", torch::ones({3, 2})}, {"a.bias", torch::ones({3})}, {"b.count", longs({1})}});
  expect_data_error([&] { load_into(*m, p); }, "a.weight", {"[3, 2] in the file", "[2, 3] in the module"});
  expect_data_error([&] { load_into(*m, p, {}, LoadOptions{.strict = false}); }, "a.weight",
                    {"[3, 2]", "[2, 3]"});

  write_tensors(p, {{"a.weight", torch::ones({2, 3})},
                    {"a.bias", torch::ones({3})},
                    {"b.count", longs({1})},
                    {"extra", torch::ones({1})}});
  expect_data_error([&] { load_into(*m, p); }, "extra", {"module lacks"});

  // Partial: the lists, and what could be loaded is loaded.
  write_tensors(p, {{"a.weight", torch::ones({2, 3})}, {"extra", torch::ones({1})}});
  const LoadReport r = load_into(*m, p, {}, LoadOptions{.strict = false});
  EXPECT_EQ(r.loaded, (std::vector<std::string>{"a.weight"}));
  EXPECT_EQ(r.missing, (std::vector<std::string>{"a.bias", "b.count"}));
  EXPECT_EQ(r.unexpected, (std::vector<std::string>{"extra"}));
  EXPECT_EQ(m->get("a.weight").sum().item<float>(), 6.f);
}

TEST(ModelWeights, LoadIntoMapsNamesAndConvertsFloatTypes) {
  TempDir dir;
  const fs::path p = dir / "m.safetensors";
  write_tensors(p,
                {{"old.a.weight", torch::full({2, 3}, 0.5f).to(torch::kBFloat16)},
                 {"old.a.bias", torch::tensor({1.0, 2.0, 3.0}, torch::kDouble)},
                 {"old.b.count", longs({4})},
                 {"skip.me", torch::ones({7})}},
                WriteOptions{.float_type = std::nullopt, .metadata = {}});
  auto m = small_module();
  const NameMap strip = [](std::string_view n) -> std::optional<std::string> {
    if (n.starts_with("skip.")) return std::nullopt;
    return std::string(n.substr(n.find('.') + 1));  // drops the first component
  };
  const LoadReport r = load_into(*m, p, strip);
  EXPECT_EQ(r.ignored, (std::vector<std::string>{"skip.me"}));
  EXPECT_EQ(r.loaded.size(), 3u);
  EXPECT_EQ(m->get("a.weight").scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::equal(m->get("a.weight"), torch::full({2, 3}, 0.5f)));
  EXPECT_TRUE(torch::equal(m->get("a.bias"), torch::tensor({1.f, 2.f, 3.f})));
  EXPECT_EQ(m->get("b.count").item<std::int64_t>(), 4);

  // Integers do not become floats; two names mapped to one tensor are refused.
  write_tensors(p, {{"a.weight", torch::ones({2, 3}, torch::kLong)}, {"a.bias", torch::ones({3})}});
  expect_data_error([&] { load_into(*m, p, {}, LoadOptions{.strict = false}); }, "a.weight",
                    {"dtype I64", "cannot be loaded into Float"});
  write_tensors(p, {{"x.a.bias", torch::ones({3})}, {"y.a.bias", torch::ones({3})}});
  expect_data_error([&] { load_into(*m, p, strip, LoadOptions{.strict = false}); }, "y.a.bias",
                    {"maps to 'a.bias'", "x.a.bias"});
}

// ---- pretrained checkpoints -------------------------------------------------
// The tiny dimensions of safetensors_np.py: SigLIP 8 wide, patch 2, 4 positions,
// mlp 16, 1 layer; Gemma 16 wide, 2 layers, q 16 / kv 8 outputs, mlp 32; the
// action expert 8 wide, mlp 12, layer 1 an MoE layer (1 shared + 2 skill experts).
constexpr std::int64_t V = 8, P = 2, NPOS = 4, VMLP = 16, W = 16, Q = 16, KV = 8, MLP = 32, A = 8, AMLP = 12;

using Shapes = std::vector<std::pair<std::string, std::vector<std::int64_t>>>;

Shapes gemma_layer(const std::string& prefix, std::int64_t width, std::int64_t mlp, bool moe) {
  Shapes s{{prefix + "self_attn.q_proj.weight", {Q, width}},
           {prefix + "self_attn.k_proj.weight", {KV, width}},
           {prefix + "self_attn.v_proj.weight", {KV, width}},
           {prefix + "self_attn.o_proj.weight", {width, Q}},
           {prefix + "input_layernorm.weight", {width}},
           {prefix + "post_attention_layernorm.weight", {width}}};
  std::vector<std::string> mlps{prefix + "mlp."};
  if (moe)
    mlps = {prefix + "mlp.shared_experts.0.", prefix + "mlp.skill_experts.0.",
            prefix + "mlp.skill_experts.1."};
  for (const auto& m : mlps)
    s.insert(s.end(), {{m + "gate_proj.weight", {mlp, width}},
                       {m + "up_proj.weight", {mlp, width}},
                       {m + "down_proj.weight", {width, mlp}}});
  return s;
}

// Parameter names of the model spec (model-spec.md "Parameter names"), tiny.
Shapes spec_model() {
  const std::string vt = "vision_tower.vision_model.";
  Shapes s{{vt + "embeddings.patch_embedding.weight", {V, 3, P, P}},
           {vt + "embeddings.patch_embedding.bias", {V}},
           {vt + "embeddings.position_embedding.weight", {NPOS, V}}};
  const std::string l = vt + "encoder.layers.0.";
  for (const char* p : {"q", "k", "v", "out"})
    s.insert(s.end(),
             {{l + "self_attn." + p + "_proj.weight", {V, V}}, {l + "self_attn." + p + "_proj.bias", {V}}});
  for (const char* n : {"layer_norm1", "layer_norm2"})
    s.insert(s.end(), {{l + n + ".weight", {V}}, {l + n + ".bias", {V}}});
  s.insert(s.end(), {{l + "mlp.fc1.weight", {VMLP, V}},
                     {l + "mlp.fc1.bias", {VMLP}},
                     {l + "mlp.fc2.weight", {V, VMLP}},
                     {l + "mlp.fc2.bias", {V}},
                     {vt + "post_layernorm.weight", {V}},
                     {vt + "post_layernorm.bias", {V}},
                     {"multi_modal_projector.linear.weight", {W, V}},
                     {"multi_modal_projector.linear.bias", {W}},
                     {"prompt_embeddings", {4, W}}});
  for (int i = 0; i < 2; ++i) {
    const auto vlm = gemma_layer("joint_model.mixtures.vlm.layers." + std::to_string(i) + ".", W, MLP, false);
    s.insert(s.end(), vlm.begin(), vlm.end());
    const auto act =
        gemma_layer("joint_model.mixtures.action.layers." + std::to_string(i) + ".", A, AMLP, i == 1);
    s.insert(s.end(), act.begin(), act.end());
  }
  const auto proprio = gemma_layer("joint_model.mixtures.proprio.layers.1.", A, AMLP, false);
  s.insert(s.end(), proprio.begin(), proprio.end());
  s.insert(s.end(), {{"joint_model.mixtures.action.norm.weight", {A}},
                     {"joint_model.action_router.router_linear.weight", {2, A}},
                     {"joint_model.action_router.temperature", {1}},
                     {"action_encoder.linear_1.weight", {A, 2}},
                     {"action_encoder.linear_1.bias", {A}},
                     {"proprio_encoder.weight", {A, 10}},
                     {"proprio_encoder.bias", {A}},
                     {"action_decoder.weight", {2, A}},
                     {"action_decoder.bias", {2}}});
  return s;
}

std::shared_ptr<Tree> spec_module() {
  auto m = std::make_shared<Tree>();
  for (const auto& [name, shape] : spec_model()) m->add(name, shape);
  return m;
}

// safetensors_np.py pattern(): the values the helper wrote under `file_name`.
torch::Tensor pattern(const std::string& file_name, c10::IntArrayRef shape) {
  int k = 0;
  for (unsigned char c : file_name) k += c;
  k %= 13;
  std::int64_t numel = 1;
  for (std::int64_t d : shape) numel *= d;
  const torch::Tensor i = torch::arange(numel, torch::kLong);
  return ((i * 7 + k * 3).remainder(61) - 30).to(torch::kFloat).div(8).reshape(shape);
}

// Every loaded module tensor holds the helper's values of its file tensor.
void expect_pattern_values(const Tree& m, const fs::path& file, const LoadReport& r) {
  const auto c = SafetensorsCheckpoint::open(file);
  std::set<std::string> checked;
  for (const auto& e : c.tensors()) {
    const auto to = map_pretrained_name(e.info->name);
    if (!to || !m.get(*to).defined()) continue;
    const torch::Tensor t = m.get(*to);
    EXPECT_TRUE(torch::equal(t, pattern(e.info->name, t.sizes()))) << e.info->name << " -> " << *to;
    checked.insert(*to);
  }
  EXPECT_EQ(checked, std::set<std::string>(r.loaded.begin(), r.loaded.end()));
}

constexpr std::size_t kVisionAndProjector = 3 + 16 + 2 + 2, kVlmLayers = 2 * 9;

struct Loaded {
  std::shared_ptr<Tree> module;
  LoadReport report;
};

// The helper's tiny checkpoint of `layout` (an index.json when shards > 1)
// loaded into a fresh spec module, its values checked.
Loaded load_layout(const std::string& layout, const std::string& dtype, int shards) {
  TempDir dir;
  const fs::path p = dir / (shards > 1 ? "model.safetensors.index.json" : "model.safetensors");
  run_helper("paligemma '" + p.string() + "' " + layout + " " + dtype + " " + std::to_string(shards));
  Loaded l{spec_module(), {}};
  l.report = load_pretrained(*l.module, p);
  expect_pattern_values(*l.module, p, l.report);
  return l;
}

TEST(ModelWeights, LoadsAShardedBf16PaliGemmaHubCheckpoint) {
  const auto [m, r] = load_layout("hf-v4", "BF16", 2);
  EXPECT_EQ(r.loaded.size(), kVisionAndProjector + kVlmLayers);
  EXPECT_EQ(r.missing.size(), spec_model().size() - r.loaded.size());
  EXPECT_NE(std::find(r.missing.begin(), r.missing.end(), "prompt_embeddings"), r.missing.end());
  EXPECT_TRUE(r.unexpected.empty()) << r.unexpected.front();
  EXPECT_EQ(std::set<std::string>(r.ignored.begin(), r.ignored.end()),
            (std::set<std::string>{"language_model.model.embed_tokens.weight",
                                   "language_model.model.norm.weight", "language_model.lm_head.weight"}));
  EXPECT_EQ(m->get("joint_model.mixtures.vlm.layers.1.self_attn.k_proj.weight").scalar_type(), torch::kFloat);
  // Untouched: what the checkpoint does not have.
  EXPECT_EQ(m->get("prompt_embeddings").abs().sum().item<float>(), 0.f);
}

TEST(ModelWeights, LoadsNewerTransformersLayouts) {
  for (const char* layout : {"hf-v452", "hf-v56"}) {
    const LoadReport r = load_layout(layout, "F32", 1).report;
    EXPECT_EQ(r.loaded.size(), kVisionAndProjector + kVlmLayers) << layout;
    EXPECT_TRUE(r.unexpected.empty()) << layout;
    EXPECT_EQ(r.ignored.size(), 3u) << layout;
  }
}

TEST(ModelWeights, LoadsPi0VlmAndTheDenseActionExpert) {
  for (const std::string layout : {"openpi", "lerobot"}) {
    const auto [m, r] = load_layout(layout, "F32", 1);
    // Action layer 0 whole, layer 1 (MoE here) without its MLP, the final norm.
    EXPECT_EQ(r.loaded.size(), kVisionAndProjector + kVlmLayers + 9 + 6 + 1) << layout;
    const std::string ex = std::string(layout == "lerobot" ? "model." : "") +
                           "paligemma_with_expert.gemma_expert.model.layers.1.mlp.";
    EXPECT_EQ(
        std::set<std::string>(r.unexpected.begin(), r.unexpected.end()),
        (std::set<std::string>{ex + "gate_proj.weight", ex + "up_proj.weight", ex + "down_proj.weight"}))
        << layout;
    EXPECT_EQ(r.ignored.size(), 3u + 10u) << layout;  // embed, norm, lm_head, pi0's 5 projections
    EXPECT_GT(m->get("joint_model.mixtures.action.norm.weight").abs().sum().item<float>(), 0.f);
  }
}

TEST(ModelWeights, PretrainedMisshapedTensorIsNamedWithBothShapes) {
  TempDir dir;
  const fs::path p = dir / "bad.safetensors";
  write_tensors(p, {{"language_model.model.layers.0.self_attn.k_proj.weight", torch::zeros({4, W})},
                    {"language_model.model.layers.0.mlp.up_proj.weight", torch::zeros({MLP, W})},
                    {"some.unknown.tensor", torch::zeros({1})}});
  auto m = spec_module();
  expect_data_error([&] { load_pretrained(*m, p); }, "language_model.model.layers.0.self_attn.k_proj.weight",
                    {"[4, 16] in the file", "[8, 16] in the module",
                     "joint_model.mixtures.vlm.layers.0.self_attn.k_proj.weight"});
  write_tensors(p, {{"language_model.model.layers.0.mlp.up_proj.weight", torch::ones({MLP, W})},
                    {"some.unknown.tensor", torch::zeros({1})}});
  const LoadReport r = load_pretrained(*m, p);
  EXPECT_EQ(r.loaded, (std::vector<std::string>{"joint_model.mixtures.vlm.layers.0.mlp.up_proj.weight"}));
  EXPECT_EQ(r.unexpected, (std::vector<std::string>{"some.unknown.tensor"}));  // the map does not know it
  EXPECT_TRUE(r.ignored.empty());
}

}  // namespace
}  // namespace dmoe::model
