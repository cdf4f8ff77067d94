# dmoe_closed_loop: PID / TCP controllers, the DriveMoE agent's clock, the
# agent seam and sanity agents, the closed-loop harness on the synthetic
# world, Bench2Drive infractions and leaderboard files, replays and contact
# sheets, and `dmoe eval-closed-loop`. No LibTorch: model agents register
# themselves (agent.h) from the executable that links them.
file(GLOB DMOE_CLOSED_LOOP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_closed_loop STATIC ${DMOE_CLOSED_LOOP_SOURCES})
target_include_directories(dmoe_closed_loop PUBLIC include PRIVATE src)
target_link_libraries(dmoe_closed_loop
  PUBLIC dmoe_synth dmoe_eval dmoe_dataset dmoe_core OpenCV::min
  PRIVATE dmoe_image)
