# dmoe_core: errors with sysexits codes, file I/O (atomic writes), the lenient
# JSON reader, gzip inflate, SHA-256, progress and the work pool, CLI
# plumbing shared by every subcommand.
configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
file(GLOB DMOE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_core STATIC ${DMOE_CORE_SOURCES}
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
)
target_include_directories(dmoe_core PUBLIC include PRIVATE src)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 (libssl-dev, scripts/setup.sh)
target_link_libraries(dmoe_core
  PUBLIC dmoe_flags CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
  PRIVATE PkgConfig::LIBDEFLATE ZLIB::ZLIB OpenSSL::Crypto)
# The strict YAML config reader (yaml_reader.h exposes YAML::Node; libyaml-cpp-dev).
find_package(yaml-cpp REQUIRED)
target_link_libraries(dmoe_core PUBLIC yaml-cpp)
