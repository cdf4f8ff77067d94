# dmoe_shards: WebDataset shard writer/reader (tar, npy), the DriveMoE sample
# schema, `dmoe dataset build|verify|merge`, normalization stats, and the
# torch-free streaming/decoding core of the loader.
# dmoe_loader: the LibTorch batcher on top (its own target so that only it and
# its users pay torch's compile cost).
find_package(libjpeg-turbo REQUIRED)  # libjpeg-turbo::turbojpeg (cpp-stack.md "Other libraries")

file(GLOB DMOE_SHARDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_shards STATIC ${DMOE_SHARDS_SOURCES})
target_include_directories(dmoe_shards PUBLIC include PRIVATE src)
target_link_libraries(dmoe_shards
  PUBLIC dmoe_labels dmoe_dataset dmoe_core OpenCV::min Threads::Threads
  PRIVATE libjpeg-turbo::turbojpeg)
# GCC 12 at -O3 reports a false -Wrestrict inside libstdc++ for
# `"literal" + std::string(...)` (GCC bug 105651, fixed in GCC 13).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(dmoe_shards PRIVATE -Wno-restrict)
endif()

find_package(Torch REQUIRED)
# Torch's imported targets are directory-scoped; users of dmoe_loader elsewhere
# (tests/, bench/) need them too.
get_property(_dmoe_torch_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(t ${_dmoe_torch_targets})
  get_target_property(_global ${t} IMPORTED_GLOBAL)
  if(NOT _global)
    set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
  endif()
endforeach()
file(GLOB DMOE_LOADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/loader/*.cpp)
if(DMOE_LOADER_SOURCES)
  add_library(dmoe_loader STATIC ${DMOE_LOADER_SOURCES})
  target_include_directories(dmoe_loader PUBLIC include)
  target_link_libraries(dmoe_loader PUBLIC dmoe_shards ${TORCH_LIBRARIES})
endif()
