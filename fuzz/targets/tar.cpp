// The shards' tar reader (shards/include/dmoe/shards/tar_reader.h): every
// member read (even ones) or skipped (odd ones), once with the defaults and
// once hashing the file without requiring the end marker.
#include "dmoe/shards/tar_reader.h"
#include "fuzz_support.h"

namespace {

void read_all(const std::filesystem::path& path, dmoe::shards::TarReaderOptions opt) {
  opt.max_member_bytes = 1 << 20;
  opt.max_members = 4096;
  dmoe::fuzz::refuse_ok([&] {
    dmoe::shards::TarReader tar(path, opt);
    dmoe::shards::TarMember m;
    std::string buf;
    for (std::size_t i = 0; tar.next(m); ++i) {
      if (m.size > opt.max_member_bytes) std::abort();
      if (i % 2 == 0) {
        tar.read(buf);
        if (buf.size() != m.size) std::abort();
      } else {
        tar.skip();
      }
    }
    if (opt.hash) (void)tar.file_sha256();
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = dmoe::fuzz::write_file("shard.tar", dmoe::fuzz::input(data, size));
  read_all(path, {});
  read_all(path, {.require_end_marker = false, .hash = true});
  return 0;
}
