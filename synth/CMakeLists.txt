# dmoe_synth: a small procedural driving world that writes clips in the exact
# Bench2Drive format (anno json.gz, six JPEG cameras, TownXX_HD_map.npz), plus a
# truth sidecar; and the `dmoe synth` subcommand.
file(GLOB DMOE_SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_synth STATIC ${DMOE_SYNTH_SOURCES})
target_include_directories(dmoe_synth PUBLIC include PRIVATE src)
target_link_libraries(dmoe_synth
  PUBLIC dmoe_labels dmoe_dataset dmoe_core OpenCV::min
  PRIVATE dmoe_image ZLIB::ZLIB PkgConfig::LIBDEFLATE)
