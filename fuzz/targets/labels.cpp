// The label files of labels/ (labels/include/dmoe/labels/): per-clip label
// files (any shape, strings only with a frame count, lists only), the
// annotate manifest, provenance files (header + frame lines) and the
// synthetic truth sidecar, each parser on the same input.
#include "dmoe/labels/label_file.h"
#include "dmoe/labels/manifest.h"
#include "dmoe/labels/provenance.h"
#include "dmoe/labels/truth.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dmoe::labels;
  const std::string text = dmoe::fuzz::input(data, size);
  dmoe::fuzz::refuse_ok([&] {
    const LabelFile f = parse_label_file(text, "fuzz.json");
    for (std::size_t i = 0; i < f.size(); ++i) {
      (void)f.labels(i);
      if (!f.is_list(i)) (void)f.label(i);
    }
    (void)f.strings();
  });
  dmoe::fuzz::refuse_ok([&] {
    (void)parse_label_file(text, "fuzz.json", {.frames = size % 7, .values = LabelValues::kStrings});
  });
  dmoe::fuzz::refuse_ok([&] { (void)parse_label_file(text, "fuzz.json", {.values = LabelValues::kLists}); });
  dmoe::fuzz::refuse_ok([&] { (void)parse_manifest(text, "manifest.json"); });
  dmoe::fuzz::refuse_ok([&] {
    std::size_t frames = 0;
    parse_provenance(
        text, "fuzz.jsonl", [](const ProvenanceHeader& h) { (void)format_provenance_header(h); },
        [&](const ProvenanceFrame& f, std::size_t) {
          std::string line;
          append_provenance_frame(line, f);
          ++frames;
        });
  });
  dmoe::fuzz::refuse_ok([&] { (void)parse_truth(text, "truth.json"); });
  return 0;
}
