# dmoe_eval: Bench2Drive's official closed-loop metrics (Driving Score, Success
# Rate, multi-ability, efficiency, smoothness) recomputed from leaderboard result
# files with the official scripts' quirks, and the `dmoe eval` subcommand.
file(GLOB DMOE_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_eval STATIC ${DMOE_EVAL_SOURCES})
target_include_directories(dmoe_eval PUBLIC include PRIVATE src)
target_link_libraries(dmoe_eval PUBLIC dmoe_dataset dmoe_core)
# The closed loop drives the synthetic world (dmoe_synth): not part of the
# torch-free fuzz build (DMOE_FUZZ), which has no synth.
if(NOT DMOE_FUZZ)
  add_subdirectory(closed_loop)
endif()
