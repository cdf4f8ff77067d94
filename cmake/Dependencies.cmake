# Every dependency is a Debian package installed by scripts/setup.sh.
# Workarounds for packages without CMake configs: ../shared/reference/cpp-stack.md.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(pugixml REQUIRED)
find_package(nanoflann REQUIRED)

# libdeflate (Debian 1.14) ships a .pc file but no CMake config.
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

if(DMOE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(DMOE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
