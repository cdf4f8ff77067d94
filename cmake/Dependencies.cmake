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
# jemalloc (Debian 5.3): the allocator of the `dmoe` binary, see app/main.cpp.
pkg_check_modules(JEMALLOC REQUIRED IMPORTED_TARGET jemalloc)

if(DMOE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(DMOE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# OpenCV: only the core/imgproc -dev packages are installed, which ship no
# CMake config (cpp-stack.md pitfall 6): build an INTERFACE target by hand.
# Not imgcodecs: Debian's build pulls GDAL, poppler, HDF5, NetCDF, PostgreSQL,
# ODBC and curl (~120 shared libraries) into every process; images are
# encoded and decoded by dmoe_image (image/) with libjpeg-turbo and libpng.
find_package(OpenCV 4 QUIET COMPONENTS core imgproc)
add_library(OpenCV::min INTERFACE IMPORTED)
if(OpenCV_FOUND)
  target_link_libraries(OpenCV::min INTERFACE opencv_core opencv_imgproc)
else()
  find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  target_include_directories(OpenCV::min SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
  foreach(m core imgproc)
    find_library(OPENCV_${m}_LIBRARY opencv_${m} REQUIRED)
    target_link_libraries(OpenCV::min INTERFACE ${OPENCV_${m}_LIBRARY})
  endforeach()
endif()
# libjpeg-turbo::turbojpeg (cpp-stack.md "Other libraries"). Its CMake config also
# references libjpeg.a, which libjpeg62-turbo-dev ships (setup.sh installs both).
find_package(libjpeg-turbo REQUIRED)
# libpng (libpng-dev): CMake's FindPNG module gives PNG::PNG.
find_package(PNG REQUIRED)
