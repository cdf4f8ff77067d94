// One Bench2Drive anno frame (dataset/include/dmoe/dataset/anno_reader.h):
// the typed reader over the lenient JSON reader.
#include "dmoe/dataset/anno_reader.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dmoe::fuzz::refuse_ok(
      [&] { (void)dmoe::dataset::parse_anno_frame(dmoe::fuzz::input(data, size), "00000.json", 0); });
  return 0;
}
