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
//
// dmoe-train (DMOE_ALLOCATOR_KEEP_PAGES) also keeps freed pages instead of
// returning them after jemalloc's default 10 s decay: every training step
// frees and re-allocates the same activation buffers, and returned pages cost
// a page fault each on the next step (~3,000 per step of the small preset;
// step 0.30 -> 0.24 s in bench/model_bench). A training process's working set
// is steady, so the peak it keeps is the one it needs anyway.
extern "C" {
#ifdef DMOE_ALLOCATOR_KEEP_PAGES
// NOLINTNEXTLINE: the name and type are jemalloc's API
const char* malloc_conf = "thp:always,metadata_thp:auto,dirty_decay_ms:-1,muzzy_decay_ms:-1";
#else
// NOLINTNEXTLINE: the name and type are jemalloc's API
const char* malloc_conf = "thp:always,metadata_thp:auto";
#endif
}
