// A whole TownXX_HD_map.npz through load_hd_map (dataset/include/dmoe/dataset/
// hd_map.h): zip, npy header, pickle and the map's field checks together, in
// memory and through the two-pass streaming path.
#include "dmoe/dataset/hd_map.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dmoe::dataset;
  const auto path = dmoe::fuzz::write_file("Town01_HD_map.npz", dmoe::fuzz::input(data, size));
  MapLoadOptions opt;
  opt.zip.max_member_size = 16 << 20;
  opt.zip.max_total_size = 64 << 20;
  opt.zip.ratio_min_size = 64 << 10;
  opt.pickle.max_stack = 1 << 16;
  dmoe::fuzz::refuse_ok([&] { (void)json_summary(load_hd_map(path, opt)); });
  opt.in_memory_max = 0;
  dmoe::fuzz::refuse_ok([&] { (void)load_hd_map(path, opt); });
  return 0;
}
