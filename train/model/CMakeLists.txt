# dmoe_model: DriveMoE / Drive-pi0 in LibTorch (spec: train/README.md).
# Torch's imported targets are made global in shards/loader/CMakeLists.txt.
file(GLOB DMOE_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_model STATIC ${DMOE_MODEL_SOURCES})
target_include_directories(dmoe_model PUBLIC include PRIVATE src)
# The imported target, not ${TORCH_LIBRARIES}: that variable is set in the
# loader's directory scope only (empty here, which left out torch's includes).
target_link_libraries(dmoe_model PUBLIC dmoe_core torch)
