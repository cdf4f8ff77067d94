// The .npy reader (dataset/include/dmoe/dataset/npy.h): the header parser,
// the numeric reader from memory and from a stream, the shards' zero-copy
// view, and the converters.
#include "dmoe/dataset/npy.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dmoe::dataset;
  const std::string bytes = dmoe::fuzz::input(data, size);
  dmoe::fuzz::refuse_ok([&] {
    const NpyHeader h = parse_npy_header(bytes, "fuzz.npy");
    (void)h.element_count("fuzz.npy");
    (void)h.is_object();
  });
  dmoe::fuzz::refuse_ok([&] {
    MemorySource in(bytes);
    (void)read_npy_header(in, "fuzz.npy");
  });
  dmoe::fuzz::refuse_ok([&] {
    const NpyArray a = read_npy(std::string_view(bytes), "fuzz.npy");
    if (a.size() <= 4096) (void)a.to_doubles();
    for (std::size_t i = 0; i < a.size() && i < 64; ++i)
      (void)(a.as_double(i) + static_cast<double>(a.as_int(i)));
  });
  dmoe::fuzz::refuse_ok([&] {
    MemorySource in(bytes);
    (void)read_npy(in, "fuzz.npy");
  });
  dmoe::fuzz::refuse_ok([&] {
    const NpyView v = parse_npy(bytes, "fuzz.npy", "member");
    if (v.type == NpyType::kFloat32) (void)npy_floats(v);
    (void)v.count();
  });
  return 0;
}
