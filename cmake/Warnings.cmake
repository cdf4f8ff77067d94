# Project-wide compile flags. Every Debian include directory arrives as -isystem,
# so -Wall -Wextra only reports on our own code.
add_library(dmoe_flags INTERFACE)
target_compile_options(dmoe_flags INTERFACE -Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(dmoe_flags INTERFACE -Wshadow=local)
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # Clang's nearest to GCC's -Wshadow=local. Sized operator delete (big_buffer.cpp)
  # is on by default in GCC but not in Clang before 19.
  target_compile_options(dmoe_flags INTERFACE -Wshadow-uncaptured-local -fsized-deallocation)
endif()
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
if(DMOE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DMOE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh)")
  endif()
  # Every library gets coverage instrumentation and the sanitizers; the fuzz
  # executables link libFuzzer's main (fuzz/CMakeLists.txt).
  target_compile_options(dmoe_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                              -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(dmoe_flags INTERFACE -fsanitize=address,undefined)
endif()
