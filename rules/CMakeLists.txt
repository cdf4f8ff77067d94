# dmoe_rules: the router-label rule engines — camera-view rules (Vision
# router) and scenario -> skill schemes (Action router) — and their versioned
# YAML config (config/rules_v1.yaml).
find_package(yaml-cpp REQUIRED)
file(GLOB DMOE_RULES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_rules STATIC ${DMOE_RULES_SOURCES})
target_include_directories(dmoe_rules PUBLIC include PRIVATE src)
target_link_libraries(dmoe_rules PUBLIC dmoe_labels dmoe_dataset dmoe_core PRIVATE yaml-cpp)
