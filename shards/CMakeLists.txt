# dmoe_shards: WebDataset shard writer/reader (tar, npy), the DriveMoE sample
# schema, `dmoe dataset build|verify|merge`, normalization stats, and the
# torch-free streaming/decoding core of the loader.
# dmoe_loader (loader/): the LibTorch batcher on top, its own target and
# header folder so that only it and its users see torch.
file(GLOB DMOE_SHARDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_shards STATIC ${DMOE_SHARDS_SOURCES})
target_include_directories(dmoe_shards PUBLIC include PRIVATE src)
target_link_libraries(dmoe_shards
  PUBLIC dmoe_labels dmoe_image dmoe_dataset dmoe_core OpenCV::min Threads::Threads)

if(NOT DMOE_FUZZ)  # the fuzz build is torch-free
  add_subdirectory(loader)
endif()
