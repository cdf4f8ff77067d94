# dmoe_image: image encode/decode with the libraries made for it — JPEG with
# libjpeg-turbo's TurboJPEG API (DCT-domain scaled decode), PNG with libpng —
# on OpenCV matrices. OpenCV's imgcodecs is not used: Debian's build pulls
# ~120 shared libraries (GDAL, poppler, HDF5, ...) into every process.
file(GLOB DMOE_IMAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dmoe_image STATIC ${DMOE_IMAGE_SOURCES})
target_include_directories(dmoe_image PUBLIC include PRIVATE src)
target_link_libraries(dmoe_image
  PUBLIC dmoe_core OpenCV::min
  PRIVATE libjpeg-turbo::turbojpeg PNG::PNG)
