# dmoe_labels: the label contract between the stages — camera labels and the
# candidate views, the skill schemes' class tables, the LABELS folder layout
# and its reader, label files, provenance and manifest records, and the truth
# sidecar of synthetic clips. Below synth, rules, annotate, shards and audit.
file(GLOB DMOE_LABELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_labels STATIC ${DMOE_LABELS_SOURCES})
target_include_directories(dmoe_labels PUBLIC include PRIVATE src)
target_link_libraries(dmoe_labels PUBLIC dmoe_dataset dmoe_core nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
