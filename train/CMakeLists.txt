# train/: the LibTorch side. dmoe_model (model/) is the model library (DriveMoE,
# Drive-pi0, flow matching, losses, safetensors weights); the trainer library
# and the dmoe-train executable come on top of it. Nothing here is linked into
# `dmoe` itself (a lean start: app/dispatch.h runs dmoe-train).
add_subdirectory(model)

# dmoe_train: recipes, schedules, the launch environment, metrics and the
# curves page (torch-free), and the two-stage trainer on top of dmoe_model.
file(GLOB DMOE_TRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_train STATIC ${DMOE_TRAIN_SOURCES})
target_include_directories(dmoe_train PUBLIC include PRIVATE src)
target_link_libraries(dmoe_train PUBLIC dmoe_model dmoe_loader dmoe_core)
# c10d's Gloo process group: its header is behind USE_C10D_GLOO and includes
# <gloo/...> (libgloo-dev); the code is in libtorch_cpu (training-reference.md §5).
find_library(GLOO_LIBRARY gloo REQUIRED)
target_compile_definitions(dmoe_train PRIVATE USE_C10D_GLOO)
target_link_libraries(dmoe_train PRIVATE ${GLOO_LIBRARY})
