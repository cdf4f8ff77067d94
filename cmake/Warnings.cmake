# Project-wide compile flags. Every Debian include directory arrives as -isystem,
# so -Wall -Wextra only reports on our own code.
add_library(dmoe_flags INTERFACE)
target_compile_options(dmoe_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local)
if(DMOE_WERROR)
  target_compile_options(dmoe_flags INTERFACE -Werror)
endif()
# GCC 12 at -O3 reports a false -Wrestrict inside libstdc++ for
# `"literal" + std::string(...)` (GCC bug 105651, fixed in GCC 13); whether it
# fires depends on what else a file includes, so it is off everywhere.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(dmoe_flags INTERFACE -Wno-restrict)
endif()
if(DMOE_SANITIZE)
  target_compile_options(dmoe_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                              -fno-sanitize-recover=undefined)
  target_link_options(dmoe_flags INTERFACE -fsanitize=address,undefined)
  # GCC 12's -Wmaybe-uninitialized gives false positives inside Eigen and
  # libstdc++ once ASan instruments the code (e.g. synth/src/render_style.cpp);
  # the Release build keeps the warning as an error.
  target_compile_options(dmoe_flags INTERFACE -Wno-maybe-uninitialized)
endif()
