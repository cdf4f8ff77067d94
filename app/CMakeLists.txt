# The allocator setting (jemalloc + huge pages) as an object library, so that
# the benchmarks run with it too.
add_library(dmoe_allocator OBJECT allocator.cpp)
target_link_libraries(dmoe_allocator PUBLIC PkgConfig::JEMALLOC)

add_executable(dmoe main.cpp)
target_link_libraries(dmoe PRIVATE dmoe_allocator dmoe_synth dmoe_annotate dmoe_shards dmoe_eval dmoe_audit dmoe_dataset
                                   dmoe_core)
