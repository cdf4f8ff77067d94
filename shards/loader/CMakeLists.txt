# dmoe_loader: the LibTorch batcher on top of dmoe_shards' SampleStream, with
# its own public headers (include/dmoe/loader/) so that nothing torch-free can
# include them by accident: only this target and its users see torch.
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
file(GLOB DMOE_LOADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_loader STATIC ${DMOE_LOADER_SOURCES})
target_include_directories(dmoe_loader PUBLIC include)
target_link_libraries(dmoe_loader PUBLIC dmoe_shards ${TORCH_LIBRARIES})
