add_executable(dmoe main.cpp)
target_link_libraries(dmoe PRIVATE dmoe_synth dmoe_annotate dmoe_shards dmoe_eval dmoe_audit dmoe_dataset dmoe_core
  PkgConfig::JEMALLOC)
