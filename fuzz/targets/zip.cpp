// The bounded zip reader (dataset/include/dmoe/dataset/zip_archive.h): the
// central directory, then every member read whole and streamed, and a
// member named *.npy read as an .npz object array (npy header + pickle).
#include "dmoe/dataset/npy.h"
#include "dmoe/dataset/zip_archive.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dmoe::dataset;
  const auto path = dmoe::fuzz::write_file("input.npz", dmoe::fuzz::input(data, size));
  ZipLimits limits;
  limits.max_member_size = 16 << 20;
  limits.max_total_size = 64 << 20;
  limits.ratio_min_size = 64 << 10;
  limits.max_entries = 1024;
  dmoe::fuzz::refuse_ok([&] {
    const ZipArchive zip(path, limits);
    for (const ZipEntry& e : zip.entries()) {
      (void)printable_name(e.name);
      dmoe::fuzz::refuse_ok([&] {
        if (zip.read(e.name).size() != e.uncompressed_size) std::abort();
      });
      dmoe::fuzz::refuse_ok([&] {
        auto in = zip.open(e.name);
        char buf[4096];
        std::uint64_t total = 0;
        while (const std::size_t n = in->read(buf, sizeof buf)) total += n;
        if (total != e.uncompressed_size) std::abort();
      });
      if (e.name.size() >= 4 && e.name.compare(e.name.size() - 4, 4, ".npy") == 0) {
        PickleLimits pl;
        pl.max_stack = 1 << 16;
        dmoe::fuzz::refuse_ok([&] { (void)read_npz_object_member(zip, e.name, pl); });
        // the streaming path (two passes) as well
        dmoe::fuzz::refuse_ok([&] { (void)read_npz_object_member(zip, e.name, pl, nullptr, 0); });
      }
    }
  });
  return 0;
}
