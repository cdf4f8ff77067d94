// The safe pickle VM and the HD-map decoder (dataset/include/dmoe/dataset/
// pickle.h, hd_map.h): decode in memory (with the memo pre-scan) and in one
// streaming pass, walk the object graph through every accessor, then build
// the typed HD map from it and summarise it.
#include "dmoe/dataset/pickle.h"
#include "dmoe/dataset/hd_map.h"
#include "fuzz_support.h"

namespace {

using dmoe::dataset::PickleDoc;
using dmoe::dataset::PyType;
using dmoe::dataset::PyValue;

void walk(const PickleDoc& doc, PyValue v, std::size_t depth) {
  if (depth > 64) return;
  dmoe::fuzz::refuse_ok([&] {
    switch (v.type()) {
      case PyType::kBool:
        (void)doc.as_bool(v);
        break;
      case PyType::kInt:
        (void)doc.as_int(v);
        break;
      case PyType::kFloat:
        (void)doc.as_number(v);
        break;
      case PyType::kStr:
        (void)doc.as_str(v);
        break;
      case PyType::kBytes:
        (void)doc.as_bytes(v);
        break;
      case PyType::kGlobal:
        (void)doc.as_global(v);
        break;
      case PyType::kDtype:
        (void)doc.dtype_descr(v);
        break;
      case PyType::kNdArray: {
        const auto a = doc.ndarray(v);
        walk(doc, a.data, depth + 1);
        break;
      }
      case PyType::kTuple:
      case PyType::kList: {
        (void)doc.point(v);
        if (v.type() == PyType::kList) (void)doc.point_list(v);
        const std::size_t n = doc.size(v);
        for (std::size_t i = 0; i < n && i < 256; ++i) walk(doc, doc.at(v, i), depth + 1);
        break;
      }
      case PyType::kDict: {
        const std::size_t n = doc.size(v);
        for (std::size_t i = 0; i < n && i < 256; ++i) {
          const PyValue k = doc.key_at(v, i);
          (void)doc.equal(k, doc.value_at(v, i));
          walk(doc, k, depth + 1);
          walk(doc, doc.value_at(v, i), depth + 1);
        }
        (void)doc.get(v, "Points");
        (void)doc.get(v, std::int64_t{-1});
        break;
      }
      case PyType::kNone:
        break;
    }
    (void)doc.identity(v);
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dmoe::dataset;
  const std::string bytes = dmoe::fuzz::input(data, size);
  PickleLimits limits;
  limits.max_stack = 1 << 16;
  limits.max_mark_depth = 256;
  const PickleDecoder decoder("fuzz.pkl", limits);
  dmoe::fuzz::refuse_ok([&] {
    PickleDoc doc = decoder.decode(bytes);
    walk(doc, doc.root(), 0);
    (void)doc.memory_bytes();
    const HdMap map = hd_map_from_pickle(doc, "fuzz.pkl");
    (void)json_summary(map);
  });
  dmoe::fuzz::refuse_ok([&] {
    MemorySource in(bytes);
    PickleDoc doc = decoder.decode_single_pass(in);
    walk(doc, doc.root(), 0);
    MapLoadOptions opt;
    opt.dedupe_segments = false;
    opt.marking_points = false;
    (void)hd_map_from_pickle(doc, "fuzz.pkl", opt);
  });
  return 0;
}
