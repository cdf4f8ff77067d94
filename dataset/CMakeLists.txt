# dmoe_dataset: the faithful Bench2Drive reader (clips, anno frames, geometry,
# HD-map npz with a safe pickle decoder, lane index, route XML, split files)
# and the `dmoe inspect` subcommand.
file(GLOB DMOE_DATASET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_dataset STATIC ${DMOE_DATASET_SOURCES})
target_include_directories(dmoe_dataset PUBLIC include PRIVATE src)
target_link_libraries(dmoe_dataset
  PUBLIC dmoe_core Eigen3::Eigen
  PRIVATE pugixml::pugixml nanoflann::nanoflann PkgConfig::LIBDEFLATE ZLIB::ZLIB)
