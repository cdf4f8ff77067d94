// The train recipe parser (train/include/dmoe/train/recipe.h): the input is
// the recipe file (beside a model/tiny.yaml preset so that a valid recipe
// loads through to the end), its "#set key=value" comment lines the --set
// options. A `base:` names another file of the temp folder (base.yaml holds
// the input too) or any other path.
#include "dmoe/train/recipe.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dmoe::fuzz::input(data, size);
  static const bool preset = [] {
    dmoe::fuzz::write_file("model/tiny.yaml", "# a model preset (only its presence is checked)\n");
    return true;
  }();
  (void)preset;
  const auto path = dmoe::fuzz::write_file("recipe.yaml", text);
  dmoe::fuzz::write_file("base.yaml", text);
  const std::vector<std::string> sets = dmoe::fuzz::prefixed_lines(text, "#set ");
  dmoe::fuzz::refuse_ok([&] {
    const dmoe::train::Recipe r = dmoe::train::load_recipe(path, sets);
    (void)dmoe::train::recipe_hash(r);
    for (const auto& s : r.stages)
      for (const auto& g : s.freeze) (void)dmoe::train::glob_match(g, "vlm.layers.0.attn.q_proj.weight");
  });
  return 0;
}
