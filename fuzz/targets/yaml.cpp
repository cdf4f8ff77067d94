// The strict YAML config reader (core/yaml_reader.h): load, the `--set`
// assignments of the input's "#set path=value" comment lines (apply_assignment,
// then set_path with the split done here), and every typed getter on every node.
#include "dmoe/core/yaml_reader.h"
#include "fuzz_support.h"

namespace {

void walk(dmoe::yaml::Reader& rd, const YAML::Node& n, const std::string& path, int depth) {
  if (depth > 64) return;
  dmoe::fuzz::refuse_ok([&] { (void)rd.scalar(n, path); });
  dmoe::fuzz::refuse_ok([&] { (void)rd.number(n, path); });
  dmoe::fuzz::refuse_ok([&] { (void)rd.integer(n, path); });
  dmoe::fuzz::refuse_ok([&] { (void)rd.boolean(n, path); });
  dmoe::fuzz::refuse_ok([&] { (void)rd.list(n, path); });
  if (n.IsMap()) {
    dmoe::fuzz::refuse_ok([&] { rd.expect_map(n, path, {"version", "name", "stages", "lr", "a", "b"}); });
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) continue;
      const std::string key = kv.first.Scalar();
      dmoe::fuzz::refuse_ok([&] { (void)rd.child(n, path, key); });
      dmoe::fuzz::refuse_ok([&] {
        std::optional<double> d;
        rd.get(n, path, key, d);
      });
      dmoe::fuzz::refuse_ok([&] {
        std::vector<std::string> l;
        rd.get(n, path, key, l);
      });
      walk(rd, kv.second, dmoe::yaml::join(path, key), depth + 1);
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      walk(rd, n[i], path + "[" + std::to_string(i) + "]", depth + 1);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dmoe::fuzz::input(data, size);
  dmoe::fuzz::refuse_ok([&] {
    YAML::Node root = dmoe::yaml::load(text, "fuzz.yaml");
    for (const std::string& a : dmoe::fuzz::prefixed_lines(text, "#set ")) {
      dmoe::fuzz::refuse_ok([&] { dmoe::yaml::apply_assignment(root, a, "--set"); });
      const std::size_t eq = a.find('=');
      if (eq != std::string::npos)
        dmoe::fuzz::refuse_ok([&] {
          dmoe::yaml::set_path(root, std::string_view(a).substr(0, eq), std::string_view(a).substr(eq + 1),
                               "--set");
        });
    }
    dmoe::yaml::Reader rd("fuzz.yaml");
    walk(rd, root, "", 0);
  });
  return 0;
}
