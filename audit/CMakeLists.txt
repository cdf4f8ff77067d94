# dmoe_audit: label-quality audits of `dmoe annotate` outputs (`dmoe audit`):
# integrity, class balance, rule coverage, temporal consistency, agreement with
# a second label set and the synthetic truth, charts, BEV drawings, contact
# sheets and an optional glTF scene, gated by the thresholds of
# config/audit_v1.yaml.
find_package(yaml-cpp REQUIRED)
find_package(assimp REQUIRED)
# The audit tests re-import the exported glTF with assimp (tests/CMakeLists.txt links it).
set_target_properties(assimp::assimp PROPERTIES IMPORTED_GLOBAL TRUE)
file(GLOB DMOE_AUDIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_audit STATIC ${DMOE_AUDIT_SOURCES})
target_include_directories(dmoe_audit PUBLIC include PRIVATE src)
target_link_libraries(dmoe_audit
  PUBLIC dmoe_rules dmoe_labels dmoe_dataset dmoe_core OpenCV::min
  PRIVATE dmoe_image yaml-cpp assimp::assimp Threads::Threads)
