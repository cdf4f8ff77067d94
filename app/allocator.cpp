// The allocator of the `dmoe` binary and of the benchmarks (linked in as the
// object library dmoe_allocator, app/CMakeLists.txt), so that benchmarks
// measure what the tool runs.
//
// The allocator: jemalloc with transparent huge pages. On the VMs we run on a
// first-touch page fault costs about 3.7 ms per MB of fresh 4 KiB pages, and
// loading an HD map touches ~130 MB (inflated pickle, decoded arenas, typed
// map, lane index): with glibc malloc one 43 MB map took ~0.25 s, with
// huge pages ~0.13 s (`scripts/bench/annotate.sh`, 1 worker: map loading
// 1.03-1.12 -> 0.65-0.68 s for five towns). jemalloc reads this symbol at
// start-up; MALLOC_CONF in the environment still overrides it.
extern "C" {
// NOLINTNEXTLINE: the name and type are jemalloc's API
const char* malloc_conf = "thp:always,metadata_thp:auto";
}
