# Benchmarks (never tests): run with scripts/bench.sh, figures go into closing notes.
file(GLOB DMOE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${DMOE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # dmoe_allocator: the benchmarks run with the dmoe binary's allocator (app/allocator.cpp).
  target_link_libraries(${name} PRIVATE dmoe_allocator dmoe_dataset dmoe_core benchmark::benchmark PkgConfig::LIBDEFLATE
                                        ZLIB::ZLIB)
  target_compile_definitions(${name} PRIVATE DMOE_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared")
endforeach()
# The camera renderer benchmark needs the synth library.
if(TARGET render_bench)
  target_link_libraries(render_bench PRIVATE dmoe_synth dmoe_image)
endif()
# The shard build/loader benchmark needs the loader (LibTorch) and the test clip generator.
if(TARGET shards_bench)
  target_link_libraries(shards_bench PRIVATE dmoe_loader dmoe_shards)
  target_include_directories(shards_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/shards)
endif()
# The model benchmarks (training step, inference, loader at the preset's size).
if(TARGET model_bench)
  target_link_libraries(model_bench PRIVATE dmoe_model dmoe_loader)
  target_include_directories(model_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/model)
  target_compile_definitions(model_bench PRIVATE DMOE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
