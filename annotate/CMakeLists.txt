# dmoe_annotate: the batch labeller (`dmoe annotate`, `dmoe annotate merge`):
# rule engines over many clips, parallel, resumable, sharded.
file(GLOB DMOE_ANNOTATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_annotate STATIC ${DMOE_ANNOTATE_SOURCES})
target_include_directories(dmoe_annotate PUBLIC include PRIVATE src)
target_link_libraries(dmoe_annotate PUBLIC dmoe_rules dmoe_labels dmoe_dataset dmoe_core PRIVATE Threads::Threads)
