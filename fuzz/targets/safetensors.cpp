// The safetensors reader (train/model/include/dmoe/model/safetensors.h,
// torch-free): parse_header on the header bytes, then the whole file through
// SafetensorsFile::open and a read of every tensor. An input that starts with
// '{' is also read as a sharded checkpoint's model.safetensors.index.json.
#include <cstring>

#include "dmoe/model/safetensors.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = dmoe::fuzz::input(data, size);
  if (size >= 8) {
    std::uint64_t n = 0;
    std::memcpy(&n, data, 8);  // little-endian host (x86-64, aarch64)
    if (n <= size - 8)
      dmoe::fuzz::refuse_ok([&] {
        (void)dmoe::model::parse_header(std::string_view(bytes).substr(8, n), size, "fuzz.safetensors");
      });
  }
  const auto path = dmoe::fuzz::write_file("model.safetensors", bytes);
  dmoe::fuzz::refuse_ok([&] {
    const auto file = dmoe::model::SafetensorsFile::open(path);
    for (const auto& t : file.tensors()) {
      if (t.bytes() > size) std::abort();  // open() checked the offsets against the file
      (void)file.read(t);
      (void)t.numel();
      (void)dmoe::model::dtype_bits(t.dtype);
    }
    (void)file.find("x");
  });
  if (size > 0 && data[0] == '{') {
    const auto index = dmoe::fuzz::write_file("model.safetensors.index.json", bytes);
    dmoe::fuzz::refuse_ok([&] { (void)dmoe::model::read_safetensors_index(index); });
    dmoe::fuzz::refuse_ok([&] { (void)dmoe::model::SafetensorsCheckpoint::open(index); });
  }
  return 0;
}
